"""The sensor noise's normals: numpy's numbers and numpy's generator state, from the kernel."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from linerr.sensors import normals
from linerr.sensors._normal_kernel import pcg64_normals, sfc64_normals

KERNEL_GENERATORS = [np.random.SFC64, np.random.PCG64]


def _same_state(a: np.random.Generator, b: np.random.Generator) -> bool:
    """The same bit generator state: the words the kernels use, and anything else numpy keeps
    (PCG64's buffered 32-bit half)."""
    sa, sb = a.bit_generator.state, b.bit_generator.state
    rest = {k: v for k, v in sa.items() if k != "state"} == {
        k: v for k, v in sb.items() if k != "state"
    }
    words_a, words_b = normals._words(a.bit_generator), normals._words(b.bit_generator)
    return rest and words_a.tolist() == words_b.tolist()


@pytest.mark.parametrize("kind", KERNEL_GENERATORS)
@pytest.mark.parametrize("shape", [(90_000, 3), (1, 3), (0, 3), (7,), (5, 4, 3)])
def test_standard_normals_are_numpys_and_leave_the_same_state(
    kind: type, shape: tuple[int, ...]
) -> None:
    for seed in range(12):
        ours = np.random.Generator(kind(seed))
        ref = np.random.Generator(kind(seed))
        a = normals.standard_normals(ours, shape)
        b = ref.standard_normal(shape)
        assert a.shape == b.shape
        assert np.array_equal(a, b)
        assert _same_state(ours, ref)
        assert np.array_equal(ours.random(3), ref.random(3))  # the stream goes on alike


def test_the_kernels_draw_for_sfc64_and_pcg64() -> None:
    """Both generators' normals come from their kernels (not numpy's fallback)."""
    for kind in KERNEL_GENERATORS:
        assert normals._kernel_is_numpy(kind), kind.__name__


def test_a_pcg64_stream_with_a_buffered_uint32_is_numpys() -> None:
    """A PCG64 that holds half a 64-bit draw (after ``integers`` of 32 bits) keeps it: the
    normals take whole 64-bit draws, as numpy's do."""
    ours = np.random.Generator(np.random.PCG64(17))
    ref = np.random.Generator(np.random.PCG64(17))
    ours.integers(0, 2**31, size=1, dtype=np.int32)
    ref.integers(0, 2**31, size=1, dtype=np.int32)
    assert ours.bit_generator.state["has_uint32"] == 1
    assert np.array_equal(normals.standard_normals(ours, (1000,)), ref.standard_normal(1000))
    assert _same_state(ours, ref)


@pytest.mark.parametrize(
    ("draw", "kind"), [(sfc64_normals, np.random.SFC64), (pcg64_normals, np.random.PCG64)]
)
def test_the_tail_and_wedge_paths_are_numpys(draw: Any, kind: type) -> None:
    # 4 million normals: about 0.1 % take the wedge test and 1 in 10^4 the tail beyond r
    ref = np.random.Generator(kind(99))
    words = normals._words(kind(99))
    out = np.empty(4_000_000)
    assert draw(words, out[:1000])  # two calls: the state carries over
    assert draw(words, out[1000:])
    expected = ref.standard_normal(4_000_000)
    assert np.array_equal(out, expected)
    assert np.abs(expected).max() > 3.654152885361009  # some came from the tail
    assert words.tolist() == normals._words(ref.bit_generator).tolist()


def test_other_generators_use_numpy() -> None:
    ours = np.random.Generator(np.random.PCG64DXSM(5))
    ref = np.random.Generator(np.random.PCG64DXSM(5))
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
    assert normals._state == {"SFC64": False}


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
