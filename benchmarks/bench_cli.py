"""Latency of the cheap commands, as a user meets it: each one a fresh process.

Targets (issue 17 item 1): ``linerr --help`` and ``linerr scenario check`` <= 0.5 s wall,
``linerr budget`` <= 1.5 s warm and <= 5 s on a fresh machine. Every figure here is a whole
subprocess (interpreter start, imports, work, exit). ``cli_baseline_process`` is the baseline
process beside them: an interpreter that imports numpy and exits, so ``figure - baseline`` is
what linerr itself adds. The harness (``benchmarks/run.py``) also prints every figure's ratio
to its in-process baseline.

``cli_budget_fresh_cache`` points ``NUMBA_CACHE_DIR`` at an empty folder for every call: the
first command on a machine where linerr was just installed. The budget's kernels were compiled
ahead of time by the installation (``linerr._aot``, :mod:`linerr._native`), so nothing is
compiled. The ``_jit`` rows set ``LINERR_NATIVE=0``: the same command on numba's just-in-time
kernels, the fallback where the compiled module is missing or stale, warm and with an empty
cache (every kernel compiled), for the ratio of the two forms in one run.

Run alone, ``python benchmarks/bench_cli.py [--repeat N]`` prints the median wall time of each
command beside the baseline process, and how much linerr adds to it.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable

COMMANDS: dict[str, tuple[str, ...]] = {
    "cli_help": ("--help",),
    "cli_scenario_check": ("scenario", "check"),
    "cli_budget": ("budget",),
}


def _run(args: tuple[str, ...], env: dict[str, str] | None = None) -> None:
    subprocess.run(
        [sys.executable, *args],
        check=True,
        capture_output=True,
        env=env,
    )


def baseline_process() -> None:
    """An interpreter that imports numpy and exits (what every command pays anyway)."""
    _run(("-c", "import numpy"))


def _command(args: tuple[str, ...]) -> Callable[[], None]:
    def run() -> None:
        _run(("-m", "linerr.cli", *args))

    return run


def budget_fresh_cache(native: bool = True) -> None:
    """``linerr budget`` with an empty numba cache (``native=False``: on numba's kernels)."""
    with tempfile.TemporaryDirectory() as tmp:
        env = {**os.environ, "NUMBA_CACHE_DIR": tmp, "LINERR_NATIVE": "1" if native else "0"}
        _run(("-m", "linerr.cli", "budget"), env=env)


def budget_jit() -> None:
    """``linerr budget`` on numba's kernels (``LINERR_NATIVE=0``), numba's cache warm."""
    _run(("-m", "linerr.cli", "budget"), env={**os.environ, "LINERR_NATIVE": "0"})


def _budget_jit_fresh() -> None:
    budget_fresh_cache(native=False)


_budget_jit_fresh.repeat = 1  # type: ignore[attr-defined]  # one fresh compile (~15-25 s)
_budget_jit_fresh.warmup = 0  # type: ignore[attr-defined]

BENCHMARKS: dict[str, Callable[[], None]] = {
    "cli_baseline_process": baseline_process,
    **{name: _command(args) for name, args in COMMANDS.items()},
    "cli_budget_fresh_cache": budget_fresh_cache,
    "cli_budget_jit": budget_jit,
    "cli_budget_jit_fresh_cache": _budget_jit_fresh,
}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    for fn in BENCHMARKS.values():  # warm the OS file cache and numba's on-disk cache
        fn()
    medians = {}
    for name, fn in BENCHMARKS.items():
        walls = []
        for _ in range(args.repeat):
            t0 = time.perf_counter()
            fn()
            walls.append(time.perf_counter() - t0)
        medians[name] = statistics.median(walls)
    base = medians["cli_baseline_process"]
    for name, med in medians.items():
        print(f"{name:26s} {med:7.3f} s   (+{med - base:6.3f} s over the baseline process)")


if __name__ == "__main__":
    main()
