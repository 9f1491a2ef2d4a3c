"""The Monte Carlo engine (linerr.nav.montecarlo): jobs, chunks, seeds."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from linerr.earth import THESIS_EARTH
from linerr.errors import LinerrError
from linerr.nav import (
    OUTPUT_NAMES,
    make_job,
    monte_carlo,
    run_chunk,
    run_generator,
    run_seed,
    simulate,
)
from linerr.nav.simulate import prepare_draw
from linerr.sensors import load_sensor_set
from tests.nav.synthetic import stationary_trajectory


@pytest.fixture(scope="module")
def trajectory() -> Any:
    return stationary_trajectory(THESIS_EARTH, lat=0.5, duration=120.0)


def test_run_seed_is_the_spawned_child() -> None:
    children = np.random.SeedSequence(42).spawn(6)
    for i, child in enumerate(children):
        assert np.array_equal(run_seed(42, i).generate_state(4), child.generate_state(4))


def test_chunks_reassemble_the_monte_carlo_bit_for_bit(trajectory: Any) -> None:
    mc = monte_carlo(trajectory, "thesis-laser", 7, seed=11, workers=2, chunk_size=2)
    job = make_job(trajectory, "thesis-laser", seed=11)
    parts = [run_chunk(job, 0, 3), run_chunk(job, 3, 7)]
    runs = np.concatenate([p.runs for p in parts])
    for k, name in enumerate(OUTPUT_NAMES):
        assert np.array_equal(runs[:, k], mc.histories[name], equal_nan=True)
    # the chunk moments are the two-pass moments of its runs
    p = parts[1]
    assert p.count == 4
    assert p.runs is not None
    assert np.array_equal(p.mean, p.runs.mean(axis=0), equal_nan=True)
    assert np.array_equal(p.m2, ((p.runs - p.mean) ** 2).sum(axis=0), equal_nan=True)
    assert run_chunk(job, 3, 7, keep_runs=False).runs is None


def test_shared_and_piped_histories_are_the_same(
    trajectory: Any, monkeypatch: pytest.MonkeyPatch
) -> None:
    """With fork the pool's workers write their runs into one shared block; without it (spawn
    platforms) the chunks come back by pipe. Both give the same histories, bit for bit, as
    read-only arrays that no array can write into."""
    import linerr.nav.montecarlo as mc_mod

    shared = monte_carlo(trajectory, "thesis-laser", 5, seed=4, workers=2, chunk_size=2)
    monkeypatch.setattr(mc_mod, "pool_start_method", lambda: "spawn")
    piped = monte_carlo(trajectory, "thesis-laser", 5, seed=4, workers=2, chunk_size=2)
    for name in OUTPUT_NAMES:
        h = shared.histories[name]
        base = h
        while isinstance(base, np.ndarray):
            assert not base.flags.writeable
            base = base.base
        assert np.array_equal(h, piped.histories[name], equal_nan=True)


def test_run_generator_is_sfc64_from_the_run_seed() -> None:
    """A run's generator is numpy's SFC64 seeded with the run's seed sequence (the documented
    stream: the same numbers in every process and backend)."""
    g = run_generator(42, 3)
    assert isinstance(g.bit_generator, np.random.SFC64)
    ref = np.random.Generator(np.random.SFC64(np.random.SeedSequence(42).spawn(4)[3]))
    assert np.array_equal(g.standard_normal(8), ref.standard_normal(8))


def test_a_run_is_the_simulator_with_its_own_generator(trajectory: Any) -> None:
    sset = load_sensor_set("thesis-laser")
    job = make_job(trajectory, sset, seed=5, only="accel", scale={"accel.bias": 2.0})
    assert job.sources == tuple(n for n in sset.names if n.startswith("accel"))
    chunk = run_chunk(job, 2, 3)
    rng = run_generator(5, 2)
    draw, _ = prepare_draw(sset, mode="random", rng=rng, only="accel", scale={"accel.bias": 2.0})
    one = simulate(trajectory, sset, draw, rng=rng)
    assert chunk.runs is not None
    assert np.array_equal(chunk.runs[0, OUTPUT_NAMES.index("v_north")], one.errors["v_north"])


def test_runs_navigating_together_are_each_run_alone(trajectory: Any) -> None:
    """29 runs in one chunk: 16 navigate in one pass of the kernel's lanes, the other 13 in a
    padded pass (linerr.nav.lanes); every output of every run is the simulator's with the run's
    own generator, bit for bit."""
    sset = load_sensor_set("thesis-laser")
    job = make_job(trajectory, sset, seed=9)
    chunk = run_chunk(job, 0, 29)
    assert chunk.runs is not None
    for i in (0, 7, 15, 16, 22, 28):
        rng = run_generator(9, i)
        draw, _ = prepare_draw(sset, mode="random", rng=rng)
        one = simulate(trajectory, sset, draw, rng=rng)
        for k, name in enumerate(OUTPUT_NAMES):
            assert np.array_equal(chunk.runs[i, k], one.errors[name], equal_nan=True), (i, name)


def test_bad_jobs_and_ranges(trajectory: Any) -> None:
    with pytest.raises(LinerrError, match="seed = -1"):
        make_job(trajectory, None, seed=-1)
    with pytest.raises(LinerrError, match="output_rate = 3"):
        make_job(trajectory, None, seed=1, output_rate=3.0)
    with pytest.raises(LinerrError, match="need a sensor set"):
        make_job(trajectory, None, seed=1, only="gyro")
    with pytest.raises(LinerrError, match="does not exist"):
        make_job(trajectory, "thesis-laser", seed=1, only="magnetometer")
    job = make_job(trajectory, None, seed=1)
    with pytest.raises(LinerrError, match=r"range \[3, 3\)"):
        run_chunk(job, 3, 3)
    with pytest.raises(LinerrError, match="workers = 0"):
        monte_carlo(trajectory, None, 2, seed=1, workers=0)


def test_histories_are_handed_over_read_only_and_unshared(trajectory: Any) -> None:
    mc = monte_carlo(trajectory, "thesis-laser", 5, seed=3, workers=1)
    first = mc.histories["v_north"]
    assert first.flags.c_contiguous
    assert not first.flags.writeable
    with pytest.raises(ValueError, match="read-only"):
        first[0, 0] = 0.0
    # every output its own memory
    for a in mc.histories.values():
        for b in mc.histories.values():
            assert a is b or not np.shares_memory(a, b)


def test_an_in_process_monte_carlo_frees_its_lane_block(trajectory: Any) -> None:
    import linerr.nav.montecarlo as mc_mod

    monte_carlo(trajectory, "thesis-laser", 3, seed=2, workers=1)
    assert mc_mod._BLOCKS == {}
    run_chunk(make_job(trajectory, "thesis-laser", seed=2), 0, 2)
    assert len(mc_mod._BLOCKS) == 1  # a chunk alone keeps it for the next chunk
    mc_mod.release_lane_block()
    assert mc_mod._BLOCKS == {}
