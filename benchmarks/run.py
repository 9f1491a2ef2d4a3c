"""Benchmark harness: times named benchmarks against a baseline measured in the same process.

Each ``benchmarks/bench_*.py`` module exposes ``BENCHMARKS = {name: callable}``; a callable takes no
argument and does the work once. It may carry the attributes ``repeat`` / ``warmup`` (fewer
calls for long benchmarks). A module may also expose ``SKIPPED = {name: reason}`` for benchmarks
it cannot run here (an optional peer library missing); those are listed with the reason.

The harness pins BLAS / OpenMP to one thread (environment variables set before numpy is imported),
so the baseline and every in-process figure are single-threaded and do not move with the thread
count the machine happens to offer. For every benchmark it makes warm-up calls (JIT compilation,
caches), reported separately as the first call, then ``--repeat`` timed calls, and records the
median wall time, its spread, the median CPU time (this process plus the worker processes it waited
for), the median minor page faults of this process per call (``minor_faults`` in the JSON: first
touches of fresh memory) and the ratio to the baseline: a fixed numpy workload timed right before
and right after the benchmark (these 2-core machines are shared and noisy; the ratio is the figure
to compare across runs). Like every ``linerr`` command, the harness keeps freed heap memory mapped
(:mod:`linerr.allocator`), so a figure does not depend on what ran before it.

Usage::

    python benchmarks/run.py                       # every benchmark
    python benchmarks/run.py trajectory nav        # names containing either word
    python benchmarks/run.py --json results.json   # also write the figures as JSON
    python benchmarks/readme_table.py results.json # regenerate the README's table from it
"""

from __future__ import annotations

import os

THREAD_VARIABLES = (
    "OMP_NUM_THREADS",
    "OPENBLAS_NUM_THREADS",
    "MKL_NUM_THREADS",
    "NUMBA_NUM_THREADS",
)
for _var in THREAD_VARIABLES:  # before numpy is imported: single-threaded BLAS
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import importlib.util  # noqa: E402
import json  # noqa: E402
import platform  # noqa: E402
import resource  # noqa: E402
import statistics  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from collections.abc import Callable  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Any  # noqa: E402

import numpy as np  # noqa: E402

HERE = Path(__file__).resolve().parent
BASELINE_CALLS = 3  # baseline calls right before and right after every benchmark
COMPARE: dict[str, tuple[str, ...]] = {}  # peer row -> linerr rows of the same job (bench_*.py)


def baseline() -> None:
    """A fixed numpy workload (~10 ms single-threaded) that every figure is divided by."""
    rng = np.random.default_rng(0)
    a = rng.standard_normal((300, 300))
    for _ in range(10):
        a = np.tanh(a @ a.T / 300.0)


def discover() -> tuple[dict[str, Callable[[], object]], dict[str, str]]:
    """Collect ``BENCHMARKS`` and ``SKIPPED`` from every ``bench_*.py`` beside this file."""
    found: dict[str, Callable[[], object]] = {}
    skipped: dict[str, str] = {}
    for path in sorted(HERE.glob("bench_*.py")):
        spec = importlib.util.spec_from_file_location(path.stem, path)
        assert spec is not None
        assert spec.loader is not None
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        for name, fn in getattr(module, "BENCHMARKS", {}).items():
            if name in found:
                raise SystemExit(f"benchmark {name!r} is defined twice ({path.name})")
            found[name] = fn
        skipped.update(getattr(module, "SKIPPED", {}))
        COMPARE.update(getattr(module, "COMPARE", {}))
    return found, skipped


def _cpu() -> float:
    """CPU seconds of this process and of the children it has waited for (pool workers)."""
    children = resource.getrusage(resource.RUSAGE_CHILDREN)
    return time.process_time() + children.ru_utime + children.ru_stime


def _faults() -> int:
    """Minor page faults of this process so far (first touches of fresh memory)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_minflt


def _call(fn: Callable[[], object]) -> tuple[float, float, int]:
    c0, f0 = _cpu(), _faults()
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0, _cpu() - c0, _faults() - f0


def measure(fn: Callable[[], object], *, warmup: int, repeat: int) -> dict[str, float]:
    """Time ``fn``: first call, further warm-up calls, then ``repeat`` timed calls.

    With ``warmup == 0`` the first call is one of the ``repeat`` timed calls (long benchmarks).
    """
    first, first_cpu, first_faults = _call(fn)
    for _ in range(max(warmup - 1, 0)):
        fn()
    calls = [(first, first_cpu, first_faults)] if warmup == 0 else []
    calls += [_call(fn) for _ in range(repeat - len(calls))]
    walls, cpus, faults = zip(*calls, strict=True)
    med = statistics.median(walls)
    return {
        "first_call_s": first,
        "median_s": med,
        "min_s": min(walls),
        "max_s": max(walls),
        "spread": (max(walls) - min(walls)) / med if med > 0 else 0.0,
        "cpu_s": statistics.median(cpus),
        "minor_faults": float(statistics.median(faults)),
        "repeat": float(repeat),
    }


def _baseline_samples(n: int) -> list[float]:
    return [_call(baseline)[0] for _ in range(n)]


def _meta() -> dict[str, Any]:
    load = os.getloadavg() if hasattr(os, "getloadavg") else (float("nan"),) * 3
    return {
        "python": platform.python_version(),
        "numpy": np.__version__,
        "machine": platform.machine(),
        "cpu_count": os.cpu_count(),
        "load_average_1min_at_start": load[0],
        "threads": {v: os.environ.get(v) for v in THREAD_VARIABLES},
        "date_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
    }


def main(argv: list[str] | None = None) -> int:
    """Run the selected benchmarks and print a table; return the exit code."""
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawTextHelpFormatter
    )
    parser.add_argument("select", nargs="*", help="run benchmarks whose name contains any of these")
    parser.add_argument(
        "--repeat", type=int, default=7, help="timed calls per benchmark (default 7)"
    )
    parser.add_argument("--warmup", type=int, default=2, help="untimed calls first (default 2)")
    parser.add_argument("--json", type=Path, help="write the figures to this JSON file")
    args = parser.parse_args(argv)
    if args.repeat < 1:
        parser.error(f"--repeat must be >= 1, got {args.repeat}")

    sys.path.insert(0, str(HERE.parent))
    from linerr.allocator import retain_freed_memory

    meta = _meta()
    # the process setting every linerr command makes (linerr.allocator): freed heap memory
    # stays mapped, so a figure does not depend on what ran before it in this process
    meta["freed_memory_retained"] = retain_freed_memory()
    benchmarks, skipped = discover()
    if args.select:
        benchmarks = {k: v for k, v in benchmarks.items() if any(s in k for s in args.select)}
        skipped = {k: v for k, v in skipped.items() if any(s in k for s in args.select)}
        if not benchmarks and not skipped:
            parser.error(f"no benchmark name contains any of {args.select}")

    for _ in range(2):
        baseline()
    all_base = _baseline_samples(max(args.repeat, 5))
    results: dict[str, dict[str, Any]] = {}
    failed: dict[str, str] = {}
    print(
        f"{'benchmark':42s} {'median':>10s} {'spread':>7s} {'cpu':>10s} {'first call':>11s} "
        f"{'ratio':>8s}"
    )
    for name, fn in benchmarks.items():
        before = _baseline_samples(BASELINE_CALLS)
        try:
            res: dict[str, Any] = measure(
                fn,
                warmup=int(getattr(fn, "warmup", args.warmup)),
                repeat=int(getattr(fn, "repeat", args.repeat)),
            )
        except Exception as exc:  # one broken benchmark must not lose the others' figures
            failed[name] = f"{type(exc).__name__}: {exc}"
            print(f"{name:42s} FAILED: {failed[name]}")
            continue
        local = before + _baseline_samples(BASELINE_CALLS)
        all_base += local
        res["baseline_s"] = statistics.median(local)
        res["ratio_to_baseline"] = res["median_s"] / res["baseline_s"]
        res["cpu_ratio_to_baseline"] = res["cpu_s"] / res["baseline_s"]
        doc = (fn.__doc__ or "").strip().splitlines()
        res["description"] = doc[0] if doc else name
        results[name] = res
        print(
            f"{name:42s} {res['median_s'] * 1e3:8.2f}ms {res['spread'] * 100:6.0f}% "
            f"{res['cpu_s'] * 1e3:8.2f}ms {res['first_call_s'] * 1e3:9.1f}ms "
            f"{res['ratio_to_baseline']:8.3f}"
        )
    for name, reason in skipped.items():
        print(f"{name:42s} skipped: {reason}")
    comparisons: dict[str, dict[str, float]] = {}
    for peer, ours in COMPARE.items():
        for name in ours:
            if peer in results and name in results:
                speedup = results[peer]["median_s"] / results[name]["median_s"]
                cpu_speedup = results[peer]["cpu_s"] / results[name]["cpu_s"]
                comparisons[f"{name} vs {peer}"] = {"speedup": speedup, "cpu_speedup": cpu_speedup}
                print(
                    f"{name} is {speedup:.3g}x faster than {peer} (CPU {cpu_speedup:.3g}x; ratios "
                    f"to baseline {results[name]['ratio_to_baseline']:.3g} vs "
                    f"{results[peer]['ratio_to_baseline']:.3g})"
                )
    base_med = statistics.median(all_base)
    base = {
        "median_s": base_med,
        "min_s": min(all_base),
        "max_s": max(all_base),
        "spread": (max(all_base) - min(all_base)) / base_med,
        "samples": len(all_base),
    }
    print(
        f"{'baseline (numpy 300x300 x10, 1 thread)':42s} {base_med * 1e3:8.2f}ms "
        f"{base['spread'] * 100:6.0f}%  (min {base['min_s'] * 1e3:.2f} ms, max "
        f"{base['max_s'] * 1e3:.2f} ms, {len(all_base)} calls)"
    )
    if args.json:
        out = {
            "meta": meta,
            "baseline": base,
            "results": results,
            "skipped": skipped,
            "failed": failed,
            "comparisons": comparisons,
        }
        tmp = args.json.with_name(args.json.name + ".tmp")
        tmp.write_text(json.dumps(out, indent=2) + "\n", encoding="utf-8")
        tmp.replace(args.json)
    return 1 if failed else 0


if __name__ == "__main__":
    raise SystemExit(main())
