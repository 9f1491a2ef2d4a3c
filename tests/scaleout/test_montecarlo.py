"""Chunked Monte Carlo (linerr.scaleout.montecarlo) without Dask: seeds, statistics, errors."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from linerr.errors import LinerrError
from linerr.scaleout import chunk_ranges, merge_moments, monte_carlo, run_seed
from linerr.scaleout.montecarlo import _merge_in_order

rtol_merged = 1e-12  # 1, merged (Chan) statistics against numpy's two-pass over all runs


def test_run_seed_is_the_spawned_child() -> None:
    children = np.random.SeedSequence(1979).spawn(12)
    for i in (0, 5, 11):
        assert np.array_equal(run_seed(1979, i).generate_state(8), children[i].generate_state(8))


def test_chunk_ranges_cover_the_runs() -> None:
    assert chunk_ranges(7, 3) == [(0, 3), (3, 6), (6, 7)]
    assert chunk_ranges(1, 5) == [(0, 1)]


def _max_rel(a: dict[str, Any], b: Any) -> float:
    return max(float(np.max(np.abs(a[k] - b[k])) / np.max(np.abs(b[k]))) for k in b)


@pytest.mark.parametrize("scheduler", ["inprocess", "processes"])
def test_histories_give_nav_statistics_bit_for_bit(
    short_trajectory: Any, nav_reference: Any, scheduler: str
) -> None:
    r = monte_carlo(
        short_trajectory,
        "thesis-laser",
        40,
        seed=7,
        scheduler=scheduler,
        workers=2,
        chunk_size=6,
        keep_histories=True,
    )
    assert r.statistics == "exact"
    for name in nav_reference.mean:
        assert np.array_equal(r.mean[name], nav_reference.mean[name])
        assert np.array_equal(r.std[name], nav_reference.std[name])
        assert r.histories is not None
        assert np.array_equal(r.histories[name], nav_reference.histories[name])
    assert r.as_nav_result().to_dict("report") == nav_reference.to_dict("report")


def test_merged_statistics_match_nav_closely(short_trajectory: Any, nav_reference: Any) -> None:
    r = monte_carlo(
        short_trajectory,
        "thesis-laser",
        40,
        seed=7,
        scheduler="inprocess",
        chunk_size=6,
        keep_histories=False,
    )
    assert r.statistics == "merged"
    assert r.histories is None
    for name in r.mean:  # the mean is near 0: compare its error with the spread
        err = np.max(np.abs(r.mean[name] - nav_reference.mean[name]))
        assert err <= rtol_merged * np.max(nav_reference.std[name])
    assert _max_rel(dict(r.std), nav_reference.std) < rtol_merged
    with pytest.raises(LinerrError, match="kept no per-run histories"):
        r.as_nav_result()


def test_merged_statistics_independent_of_backend(short_trajectory: Any) -> None:
    kw: dict[str, Any] = {"seed": 3, "chunk_size": 4, "keep_histories": False}
    a = monte_carlo(short_trajectory, "thesis-laser", 18, scheduler="inprocess", **kw)
    b = monte_carlo(short_trajectory, "thesis-laser", 18, scheduler="processes", workers=2, **kw)
    for name in a.mean:
        assert np.array_equal(a.mean[name], b.mean[name])
        assert np.array_equal(a.std[name], b.std[name])


@settings(max_examples=40, deadline=None)
@given(
    data=st.lists(st.floats(-1e3, 1e3, allow_nan=False), min_size=2, max_size=40),
    size=st.integers(1, 7),
)
def test_pairwise_merge_equals_two_pass(data: list[float], size: int) -> None:
    x = np.array(data)
    parts = [
        (
            len(x[i : i + size]),
            x[i : i + size].mean(),
            ((x[i : i + size] - x[i : i + size].mean()) ** 2).sum(),
        )
        for i in range(0, len(x), size)
    ]
    n, mean, m2 = _merge_in_order([(p[0], np.array(p[1]), np.array(p[2])) for p in parts])
    atol = 1e-9 * (1.0 + float(np.max(np.abs(x)))) ** 2  # squared data units
    assert n == len(x)
    assert abs(float(mean) - x.mean()) <= 1e-12 * (1.0 + float(np.max(np.abs(x))))
    assert abs(float(m2) - ((x - x.mean()) ** 2).sum()) <= atol * len(x)


def test_merge_moments_of_two_singletons() -> None:
    n, mean, m2 = merge_moments(
        (1, np.array(1.0), np.array(0.0)), (1, np.array(3.0), np.array(0.0))
    )
    assert (n, float(mean), float(m2)) == (2, 2.0, 2.0)


def test_bad_inputs(short_trajectory: Any, tmp_path: Any) -> None:
    with pytest.raises(LinerrError, match="n_runs = 0"):
        monte_carlo(short_trajectory, "thesis-laser", 0, seed=1)
    with pytest.raises(LinerrError, match="chunk_size = 0"):
        monte_carlo(short_trajectory, "thesis-laser", 4, seed=1, chunk_size=0)
    with pytest.raises(LinerrError, match="needs an explicit seed"):
        monte_carlo(short_trajectory, "thesis-laser", 4, seed=None, store=tmp_path / "s")
    with pytest.raises(LinerrError, match="'nowhere' is not known"):
        monte_carlo(short_trajectory, "thesis-laser", 4, seed=1, scheduler="nowhere")
    with pytest.raises(LinerrError, match="workers = 0"):
        monte_carlo(short_trajectory, "thesis-laser", 4, seed=1, workers=0)
    with pytest.raises(LinerrError, match="does not exist in this sensor set"):
        monte_carlo(short_trajectory, "thesis-laser", 4, seed=1, only="gyro.nothing")


def test_the_in_process_backend_frees_its_lane_block(short_trajectory) -> None:
    """The runs' lane block (linerr.nav.lanes) is released when the chunks are done."""
    from linerr.nav import montecarlo as nav_mc

    monte_carlo(short_trajectory, "thesis-laser", 18, seed=3, scheduler="inprocess")
    assert nav_mc._BLOCKS == {}
