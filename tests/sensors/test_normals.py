"""The sensor noise's normals: numpy's numbers and numpy's generator state, from the kernel."""

from __future__ import annotations

import numpy as np
import pytest

from linerr.sensors import normals
from linerr.sensors._normal_kernel import sfc64_normals


@pytest.mark.parametrize("shape", [(90_000, 3), (1, 3), (0, 3), (7,), (5, 4, 3)])
def test_standard_normals_are_numpys_and_leave_the_same_state(shape: tuple[int, ...]) -> None:
    for seed in range(12):
        ours = np.random.Generator(np.random.SFC64(seed))
        ref = np.random.Generator(np.random.SFC64(seed))
        a = normals.standard_normals(ours, shape)
        b = ref.standard_normal(shape)
        assert a.shape == b.shape
        assert np.array_equal(a, b)
        assert normals._words(ours) == normals._words(ref)
        assert np.array_equal(ours.random(3), ref.random(3))  # the stream goes on alike


def test_the_tail_and_wedge_paths_are_numpys() -> None:
    # 4 million normals: about 0.1 % take the wedge test and 1 in 10^4 the tail beyond r
    rng = np.random.Generator(np.random.SFC64(99))
    ref = np.random.Generator(np.random.SFC64(99))
    words = np.array(rng.bit_generator.state["state"]["state"], dtype=np.uint64)
    out = np.empty(4_000_000)
    assert sfc64_normals(words, out[:1000])  # two calls: the state carries over
    assert sfc64_normals(words, out[1000:])
    expected = ref.standard_normal(4_000_000)
    assert np.array_equal(out, expected)
    assert np.abs(expected).max() > 3.654152885361009  # some came from the tail
    assert words.tolist() == normals._words(ref)


def test_other_generators_use_numpy() -> None:
    ours = np.random.default_rng(5)  # PCG64
    ref = np.random.default_rng(5)
    assert np.array_equal(normals.standard_normals(ours, (10, 3)), ref.standard_normal((10, 3)))


def test_a_kernel_that_disagrees_with_numpy_is_not_used(monkeypatch: pytest.MonkeyPatch) -> None:
    def wrong(words: np.ndarray, out: np.ndarray) -> bool:
        out[:] = 0.0
        return True

    monkeypatch.setattr(normals, "kernel", lambda name: wrong)
    monkeypatch.setattr(normals, "_state", {})
    ours = np.random.Generator(np.random.SFC64(3))
    ref = np.random.Generator(np.random.SFC64(3))
    assert np.array_equal(normals.standard_normals(ours, (4, 3)), ref.standard_normal((4, 3)))
    assert normals._state == {"ok": False}


@pytest.mark.parametrize("bit_generator", [np.random.SFC64, np.random.PCG64])
def test_filling_a_given_array_is_the_same_numbers(bit_generator: type) -> None:
    ours = np.random.Generator(bit_generator(3))
    ref = np.random.Generator(bit_generator(3))
    out = np.full((1000, 3), np.nan)
    got = normals.standard_normals(ours, (1000, 3), out)
    assert got is out
    assert np.array_equal(out, ref.standard_normal((1000, 3)))
    assert np.array_equal(ours.random(3), ref.random(3))
    with pytest.raises(ValueError, match=r"C-contiguous float64 of shape \(1000, 3\)"):
        normals.standard_normals(ours, (1000, 3), np.empty((3, 1000)).T)
