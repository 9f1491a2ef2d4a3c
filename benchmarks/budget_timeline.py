"""Where a full error budget spends its time, thread by thread: a timeline of its phases.

Every compiled kernel call and the budget's main phases are wrapped with a timer that records
the thread, the start and the end. The budget (thesis mission, thesis-laser set) is warmed up,
then run ``--calls`` times; the fastest call's timeline is printed, so the critical path between
the budget's two threads can be read off::

    python benchmarks/budget_timeline.py            # 30 min
    python benchmarks/budget_timeline.py --duration 5040

Like every ``linerr`` command it keeps freed heap memory mapped (:mod:`linerr.allocator`). The
wrappers add about a microsecond per call, which the budget's few dozen calls do not notice.
"""

from __future__ import annotations

import argparse
import sys
import threading
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent
Record = tuple[str, str, float, float]


def _timed(fn: Callable[..., Any], label: str, log: list[Record]) -> Callable[..., Any]:
    def call(*args: Any, **kwargs: Any) -> Any:
        t0 = time.perf_counter()
        try:
            return fn(*args, **kwargs)
        finally:
            log.append((threading.current_thread().name, label, t0, time.perf_counter()))

    return call


def _instrument(log: list[Record]) -> None:
    """Wrap every module's ``kernel`` lookup and the budget's phases."""
    import linerr._native as native
    import linerr.errormodel.model as model
    import linerr.propagate.budget as budget
    import linerr.sensors as sensors

    real = native.kernel

    def kernel(name: str) -> Callable[..., Any]:
        return _timed(real(name), f"kernel {name}", log)

    for module in list(sys.modules.values()):
        if getattr(module, "kernel", None) is real and module is not native:
            module.kernel = kernel  # type: ignore[attr-defined]
    for mod, name in (
        (budget, "build_error_model"),
        (budget, "propagate"),
        (budget, "propagate_covariance_budget"),
        (budget, "quantization_contributions"),
        (budget, "assess_validity"),
        (model, "system_matrices"),
        (model, "output_matrices"),
        (sensors, "error_inputs"),
    ):
        setattr(mod, name, _timed(getattr(mod, name), name, log))


def main(argv: list[str] | None = None) -> int:
    """Print the fastest budget's timeline; return the exit code."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--duration", type=float, help="mission length, s (default 30 min)")
    parser.add_argument("--calls", type=int, default=10)
    args = parser.parse_args(argv)
    sys.path.insert(0, str(HERE))
    sys.path.insert(0, str(HERE.parent))
    from bench_linear import _sensors, _trajectory

    from linerr.allocator import retain_freed_memory
    from linerr.propagate import error_budget

    retain_freed_memory()
    trajectory, sensor_set = _trajectory(args.duration), _sensors()
    log: list[Record] = []
    _instrument(log)
    for _ in range(3):
        error_budget(trajectory, sensor_set)
    best: tuple[float, float, list[Record]] | None = None
    for _ in range(args.calls):
        log.clear()
        t0 = time.perf_counter()
        error_budget(trajectory, sensor_set)
        wall = time.perf_counter() - t0
        if best is None or wall < best[0]:
            best = (wall, t0, list(log))
    assert best is not None
    wall, t0, records = best
    print(f"fastest of {args.calls} budgets: {wall * 1e3:.1f} ms; start -> end (duration), ms")
    for thread, label, a, b in sorted(records, key=lambda r: r[2]):
        print(
            f"  {thread[:16]:16s} {label:34s} {1e3 * (a - t0):7.1f} -> {1e3 * (b - t0):7.1f}"
            f"  ({1e3 * (b - a):6.2f})"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
