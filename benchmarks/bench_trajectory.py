"""Benchmark: the 30-min thesis trajectory with exact 50 Hz increments.

``BENCHMARKS`` maps a name to a zero-argument callable doing the measured work once (the harness
``benchmarks/run.py`` times it). Run alone with ``python benchmarks/bench_trajectory.py`` to print
the best of five wall times.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from functools import lru_cache
from typing import Any

from linerr.earth import THESIS_EARTH
from linerr.profile import ProfileSpec, generate_trajectory, load_profile
from linerr.profile.controls import _BUILT

__all__ = ["BENCHMARKS", "bench_trajectory_30min", "bench_trajectory_30min_controls_known"]


@lru_cache(maxsize=1)
def _profile() -> ProfileSpec:
    return load_profile("thesis")


def bench_trajectory_30min() -> Any:
    """Generate the thesis mission once: 30 min, 90,000 exact 50 Hz increments, spherical earth.

    The bundled profile is parsed once and cached (parsing is not part of the figure). The
    control channels are built on every call, as in a fresh command: ``build_controls``
    remembers its recent results, and that memory is cleared first.
    """
    _BUILT.clear()
    return generate_trajectory(_profile(), THESIS_EARTH, sensor_rate=50.0)


def bench_trajectory_30min_controls_known() -> Any:
    """The same with the control channels already built (a second trajectory of the same
    profile in one process: budget, simulate and the report share them)."""
    return generate_trajectory(_profile(), THESIS_EARTH, sensor_rate=50.0)


BENCHMARKS: dict[str, Callable[[], Any]] = {
    "trajectory_30min_50hz": bench_trajectory_30min,
    "trajectory_30min_50hz_controls_known": bench_trajectory_30min_controls_known,
}


if __name__ == "__main__":
    t0 = time.perf_counter()
    _profile()
    print(f"load_profile('thesis'): {time.perf_counter() - t0:.3f} s")
    for name, fn in BENCHMARKS.items():
        times = []
        for _ in range(5):
            t0 = time.perf_counter()
            fn()
            times.append(time.perf_counter() - t0)
        print(f"{name}: best {min(times):.3f} s, median {sorted(times)[2]:.3f} s (5 runs)")
