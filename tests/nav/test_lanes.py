"""Runs through the navigator's lanes (linerr.nav.lanes): batches, padding, refusals."""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np
import pytest

from linerr.earth import THESIS_EARTH
from linerr.nav.lanes import NAV_LANES, LaneBlock, navigate
from linerr.nav.simulate import prepare_run
from tests.nav.synthetic import stationary_trajectory


@pytest.fixture(scope="module")
def trajectory() -> Any:
    return stationary_trajectory(THESIS_EARTH, lat=0.5, duration=60.0)


def _runs(trajectory: Any, block: LaneBlock | None, count: int) -> list[Any]:
    return [
        prepare_run(
            trajectory,
            "thesis-laser",
            mode="random",
            rng=np.random.default_rng(seed),
            out=None if block is None else block.row(seed),
        ).nav
        for seed in range(count)
    ]


def _same(a: Any, b: Any) -> bool:
    return all(
        np.array_equal(getattr(a, f.name), getattr(b, f.name)) for f in dataclasses.fields(a)
    )


@pytest.mark.parametrize("count", [NAV_LANES, 12, 3])
def test_a_block_navigates_each_run_as_alone(trajectory: Any, count: int) -> None:
    """A full block, a padded one (12 runs in 16 lanes) and one navigated run by run."""
    block = LaneBlock(int(np.shape(trajectory.delta_theta)[0]))
    together = navigate(_runs(trajectory, block, count), block)
    alone = navigate(_runs(trajectory, None, count))
    assert len(together) == count
    assert all(_same(a, b) for a, b in zip(together, alone, strict=True))


def test_refusals(trajectory: Any) -> None:
    block = LaneBlock(int(np.shape(trajectory.delta_theta)[0]))
    runs = _runs(trajectory, block, NAV_LANES)
    other = dataclasses.replace(runs[1], shared=(*runs[1].shared[:3], 2, *runs[1].shared[4:]))
    with pytest.raises(ValueError, match="must share"):
        navigate([runs[0], other], block)
    with pytest.raises(ValueError, match="17 runs for a block of 16"):
        navigate([*runs, runs[0]], block)
    with pytest.raises(ValueError, match="run 11's increments are not row 11"):
        navigate([*runs[:11], runs[0]], block)
    assert navigate([]) == []


def test_a_long_mission_navigates_one_run_at_a_time(
    trajectory: Any, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A block whose 16 rows would pass LANE_BLOCK_MAX_BYTES has one row; its runs navigate
    one by one, with the same numbers."""
    from linerr.nav import lanes

    n = int(np.shape(trajectory.delta_theta)[0])
    monkeypatch.setattr(lanes, "LANE_BLOCK_MAX_BYTES", 16 * 48 * n - 1)
    block = LaneBlock(n)
    assert block.lanes == 1
    assert block.dtheta.shape == (1, n, 3)
    run = _runs(trajectory, block, 1)
    assert _same(navigate(run, block)[0], navigate(_runs(trajectory, None, 1))[0])
