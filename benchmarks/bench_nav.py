"""Benchmarks of the nonlinear reference simulator (linerr.nav).

``BENCHMARKS`` maps a name to a zero-argument callable that performs the measured work once (set-up
such as building the trajectory is done lazily, once, outside the timed call). Run this file to
print warm timings (median of repeats) and the one-off start-up cost (numba cache load / JIT).

The trajectory is the bundled thesis mission (30 min at 50 Hz, 90,000 samples).
"""

from __future__ import annotations

import functools
import statistics
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from linerr.earth import THESIS_EARTH


@functools.cache
def _trajectory() -> Any:
    from linerr.profile import generate_trajectory, load_profile

    return generate_trajectory(load_profile("thesis"), THESIS_EARTH, sensor_rate=50.0)


@functools.cache
def _sensor_set() -> Any:
    from linerr.sensors import load_sensor_set

    return load_sensor_set("thesis-laser")


def simulate_30min_thesis() -> None:
    """One 30-min run, thesis algorithm, every thesis-laser sensor term (deterministic)."""
    from linerr.nav import simulate

    simulate(_trajectory(), _sensor_set(), algorithm="thesis", rng=np.random.default_rng(1))


def simulate_30min_thesis_numba() -> None:
    """simulate_30min_thesis on numba's just-in-time kernels (linerr._native.numba_form)."""
    from linerr._native import numba_form
    from linerr.nav import simulate

    with numba_form():
        simulate(_trajectory(), _sensor_set(), algorithm="thesis", rng=np.random.default_rng(1))


def simulate_30min_thesis_mc_generator() -> None:
    """The same run with a Monte Carlo run's generator (SFC64, linerr.nav.run_generator), whose
    normals the compiled kernel draws (linerr.sensors.normals)."""
    from linerr.nav import run_generator, simulate

    simulate(_trajectory(), _sensor_set(), algorithm="thesis", rng=run_generator(1, 0))


def simulate_30min_thesis_ideal() -> None:
    """One 30-min run, thesis algorithm, ideal sensors (navigator alone)."""
    from linerr.nav import simulate

    simulate(_trajectory(), None, algorithm="thesis")


def simulate_30min_exact_ideal() -> None:
    """One 30-min run, exact algorithm (nav loop at every sample), ideal sensors."""
    from linerr.nav import simulate

    simulate(_trajectory(), None, algorithm="exact")


def corrupt_30min_all_terms() -> None:
    """The sensors' corruption of 90,000 increments alone (part of simulate_30min_thesis)."""
    from linerr.sensors import corrupt_increments, make_draw

    tr = _trajectory()
    s = _sensor_set()
    corrupt_increments(
        tr.delta_theta,
        tr.delta_v,
        1.0 / tr.sensor_rate,
        s,
        make_draw(s),
        np.random.default_rng(1),
    )


def monte_carlo_1000_thesis() -> None:
    """1,000 random runs of the 30-min mission with histories, on 2 worker processes."""
    from linerr.nav import monte_carlo

    monte_carlo(_trajectory(), _sensor_set(), 1000, seed=1, workers=2)


monte_carlo_1000_thesis.repeat = 2  # type: ignore[attr-defined]  # seconds per call
monte_carlo_1000_thesis.warmup = 1  # type: ignore[attr-defined]

_RUN_NORMALS = (90_000, 6)  # a thesis run's random walks: 3 gyro + 3 accelerometer axes at 50 Hz


def normals_of_a_run_sfc64() -> None:
    """A run's 540,000 standard normals from SFC64 (linerr.nav.run_generator)."""
    from linerr.nav import run_generator

    run_generator(1, 0).standard_normal(_RUN_NORMALS)


def normals_of_a_run_kernel() -> None:
    """The same normals, the same numbers, from linerr's compiled SFC64 kernel."""
    from linerr.nav import run_generator
    from linerr.sensors.normals import standard_normals

    standard_normals(run_generator(1, 0), _RUN_NORMALS)


def normals_of_a_run_pcg64() -> None:
    """The same normals from numpy's default PCG64, the generator runs used before."""
    from linerr.nav import run_seed

    np.random.default_rng(run_seed(1, 0)).standard_normal(_RUN_NORMALS)


def normals_of_a_run_pcg64_kernel() -> None:
    """The same PCG64 normals from the compiled kernel (linerr.sensors.normals): numpy's
    numbers bit for bit."""
    from linerr.nav import run_seed
    from linerr.sensors.normals import standard_normals

    standard_normals(np.random.default_rng(run_seed(1, 0)), _RUN_NORMALS)


def simulate_30min_thesis_serial_sensors() -> None:
    """simulate_30min_thesis with the accelerometer kernel after the gyros', on one thread
    (what simulate does: prepare_run, navigate, finish_run; parallel=False)."""
    import importlib

    sim = importlib.import_module("linerr.nav.simulate")
    tr = _trajectory()
    run = sim.prepare_run(
        tr,
        _sensor_set(),
        algorithm="thesis",
        rng=np.random.default_rng(1),
        out=sim._scratch_rows(tr),
        parallel=False,
    )
    sim.finish_run(run, sim.navigate([run.nav])[0])


@functools.cache
def _lane_runs() -> tuple[Any, list[Any]]:
    """16 Monte Carlo runs of the thesis mission prepared into one lane block."""
    from linerr.nav import make_job
    from linerr.nav.lanes import NAV_LANES, LaneBlock
    from linerr.nav.montecarlo import _prepare, loop_steps, truth_samples

    tr = _trajectory()
    job = make_job(tr, _sensor_set(), seed=1)
    spn, npo, _ = loop_steps(tr.sensor_rate, "thesis", None, 1.0)
    truth = truth_samples(job.trajectory, spn, npo)
    block = LaneBlock(int(np.shape(tr.delta_theta)[0]))
    return block, [_prepare(job, i, truth, block, i).nav for i in range(NAV_LANES)]


def navigate_16_runs_in_lanes() -> None:
    """The navigation kernel on 16 prepared Monte Carlo runs at once (linerr.nav.lanes): per run,
    divide by 16."""
    from linerr.nav.lanes import navigate

    block, runs = _lane_runs()
    navigate(runs, block)


def navigate_16_runs_one_by_one() -> None:
    """The same 16 runs navigated one at a time (one lane each): the numbers are the same."""
    from linerr.nav.lanes import navigate

    _, runs = _lane_runs()
    navigate(runs)


def navigate_8_runs_in_lanes() -> None:
    """8 of the same runs in one call of the navigation kernel (8 lanes): below 16 lanes the
    compiler leaves the lane loop scalar, so per run this costs about what one run alone does
    (why linerr.nav.lanes uses 16)."""
    from linerr._native import kernel

    block, runs = _lane_runs()
    dt, spn, npo, code, ep, gains = runs[0].shared
    lanes = runs[:8]
    kernel("run_navigation")(
        block.dtheta[:8], block.dv[:8], dt, spn, npo, code,
        np.stack([r.q0 for r in lanes]), np.stack([r.v0 for r in lanes]),
        np.stack([r.C0 for r in lanes]), np.array([r.alt0 for r in lanes]), ep, gains,
        np.stack([r.h_ref for r in lanes]),
    )  # fmt: skip


def fresh_64mb_first_touch() -> None:
    """Fill a fresh 64 MB array: the first-touch cost (page faults and zeroing) that made
    linerr.scratch reuse a run's large temporaries (8 ms warm, 19 ms on a process's first call
    on the benchmark machine)."""
    a = np.empty(8 * 2**20)
    a[:] = 1.0


BENCHMARKS: dict[str, Callable[[], None]] = {
    "simulate_30min_thesis": simulate_30min_thesis,
    "simulate_30min_thesis_numba": simulate_30min_thesis_numba,
    "simulate_30min_thesis_serial_sensors": simulate_30min_thesis_serial_sensors,
    "simulate_30min_thesis_mc_generator": simulate_30min_thesis_mc_generator,
    "simulate_30min_thesis_ideal": simulate_30min_thesis_ideal,
    "simulate_30min_exact_ideal": simulate_30min_exact_ideal,
    "corrupt_30min_all_terms": corrupt_30min_all_terms,
    "monte_carlo_1000_thesis": monte_carlo_1000_thesis,
    "navigate_16_runs_in_lanes": navigate_16_runs_in_lanes,
    "navigate_16_runs_one_by_one": navigate_16_runs_one_by_one,
    "navigate_8_runs_in_lanes": navigate_8_runs_in_lanes,
    "fresh_64mb_first_touch": fresh_64mb_first_touch,
    "normals_of_a_run_sfc64": normals_of_a_run_sfc64,
    "normals_of_a_run_kernel": normals_of_a_run_kernel,
    "normals_of_a_run_pcg64": normals_of_a_run_pcg64,
    "normals_of_a_run_pcg64_kernel": normals_of_a_run_pcg64_kernel,
}


def main() -> None:
    """Print start-up cost and warm timings of every benchmark."""
    t0 = time.perf_counter()
    _trajectory()
    _sensor_set()
    print(f"set-up (trajectory + sensor set): {time.perf_counter() - t0:.3f} s")
    for name, fn in BENCHMARKS.items():
        t0 = time.perf_counter()
        fn()
        first = time.perf_counter() - t0
        repeats = 1 if name.startswith("monte_carlo") else 15
        times = []
        for _ in range(repeats):
            t0 = time.perf_counter()
            fn()
            times.append(time.perf_counter() - t0)
        warm = statistics.median(times)
        print(f"{name}: warm {warm * 1e3:.1f} ms (first call {first * 1e3:.1f} ms, incl. start-up)")


if __name__ == "__main__":
    main()
