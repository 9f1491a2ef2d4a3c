"""The truth samples a run is compared with (linerr.nav.truth) and the comparison of many runs."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from linerr.earth import THESIS_EARTH
from linerr.errors import LinerrError
from linerr.frames import C_e_n
from linerr.nav import OUTPUT_NAMES, make_job, run_chunk, run_generator, simulate
from linerr.nav.simulate import prepare_draw
from linerr.nav.truth import truth_samples
from linerr.sensors import load_sensor_set
from tests.nav.synthetic import stationary_trajectory


@pytest.fixture(scope="module")
def trajectory() -> Any:
    return stationary_trajectory(THESIS_EARTH, lat=0.5, lon=0.3, alt=800.0, duration=60.0)


def test_samples_are_the_trajectory_at_the_epochs(trajectory: Any) -> None:
    t = truth_samples(trajectory, 10, 5)  # 50 Hz sensors, 5 Hz navigation, 1 Hz outputs
    n = trajectory.delta_theta.shape[0]
    assert (t.n_samples, t.steps_per_nav, t.navs_per_output) == (n, 10, 5)
    assert np.array_equal(t.index, np.arange(61) * 50)
    assert np.array_equal(t.alt_nav, np.asarray(trajectory.alt)[::10])
    for name in ("lat", "lon", "alt", "vel_n", "euler", "quat_nb"):
        assert np.array_equal(getattr(t, name), np.asarray(getattr(trajectory, name))[t.index])
    r = THESIS_EARTH.geodetic_to_ecef(t.lat, t.lon, t.alt)
    assert np.array_equal(t.r_ecef, r)
    assert np.array_equal(t.C_e_n, C_e_n(t.lat, t.lon))


def test_given_samples_change_nothing_and_must_match(trajectory: Any) -> None:
    rng_a, rng_b = np.random.default_rng(3), np.random.default_rng(3)
    plain = simulate(trajectory, "thesis-laser", mode="random", rng=rng_a)
    given = simulate(
        trajectory,
        "thesis-laser",
        mode="random",
        rng=rng_b,
        truth=truth_samples(trajectory, 10, 5),
    )
    for name in OUTPUT_NAMES:
        assert np.array_equal(plain.errors[name], given.errors[name], equal_nan=True)
    with pytest.raises(
        LinerrError, match=r"10 intervals per navigation cycle and 5 cycles.*10 and 10"
    ):
        simulate(trajectory, None, output_rate=0.5, truth=truth_samples(trajectory, 10, 5))
    with pytest.raises(LinerrError, match="shorter than one output interval"):
        truth_samples(trajectory, 10, 1000)
    with pytest.raises(LinerrError, match="steps_per_nav = 0"):
        truth_samples(trajectory, 0, 5)


def test_a_chunk_with_shared_samples_is_the_simulator_run_by_run(trajectory: Any) -> None:
    sset = load_sensor_set("thesis-laser")
    job = make_job(trajectory, sset, seed=9)
    chunk = run_chunk(job, 4, 41)
    assert chunk.runs is not None
    for j in (0, 15, 16, 31, 32, 36):
        rng = run_generator(9, 4 + j)
        draw, _ = prepare_draw(sset, mode="random", rng=rng)
        one = simulate(trajectory, sset, draw, rng=rng)
        for k, name in enumerate(OUTPUT_NAMES):
            assert np.array_equal(chunk.runs[j, k], one.errors[name], equal_nan=True), (j, name)


def test_samples_are_read_only_and_cached_for_an_immutable_trajectory(
    thesis_trajectory: Any,
) -> None:
    from linerr.nav import LightTrajectory
    from linerr.nav.truth import cached_truth_samples

    t = cached_truth_samples(thesis_trajectory, 10, 5)
    assert cached_truth_samples(thesis_trajectory, 10, 5) is t
    assert cached_truth_samples(thesis_trajectory, 10, 10) is not t
    with pytest.raises(ValueError, match="destination is read-only"):
        t.lat[0] = 0.0
    # a plain-array trajectory can change under a cache: sampled afresh every time
    light = LightTrajectory.of(thesis_trajectory)
    assert cached_truth_samples(light, 10, 5) is not cached_truth_samples(light, 10, 5)
    # a result may share the samples' memory: read-only on both sides
    res = simulate(thesis_trajectory, None)
    assert not res.truth_lat.flags.writeable
    with pytest.raises(ValueError, match="destination is read-only"):
        res.truth_lat[0] = 0.0
