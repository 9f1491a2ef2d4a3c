"""Page faults and time of repeated error budgets, with and without linerr.allocator's setting.

Each case runs in a fresh process: the thesis trajectory (30 min, and 84 min), three budgets to
warm up, then seven timed ones; printed are the fastest and the median budget with the minor
page faults it took (``getrusage``). ``--rounds`` repeats the pair of processes, since which case
a process without the setting falls into depends on what it did before::

    python benchmarks/page_faults.py --rounds 2
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent

_CHILD = r"""
import json, resource, sys, time
sys.path.insert(0, sys.argv[1])
if sys.argv[2] == "retained":
    from linerr.allocator import retain_freed_memory
    assert retain_freed_memory()
from bench_linear import _sensors, _trajectory
from linerr.propagate import error_budget
out = {}
for label, duration in (("30 min", None), ("84 min", 5040.0)):
    tr, sensors = _trajectory(duration), _sensors()
    for _ in range(3):
        error_budget(tr, sensors)
    runs = []
    for _ in range(7):
        f0 = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
        t0 = time.perf_counter()
        error_budget(tr, sensors)
        t1 = time.perf_counter()
        runs.append((t1 - t0, resource.getrusage(resource.RUSAGE_SELF).ru_minflt - f0))
    runs.sort()
    out[label] = {"min_ms": runs[0][0] * 1e3, "median_ms": runs[3][0] * 1e3,
                  "faults_at_min": runs[0][1], "faults_at_median": runs[3][1]}
print(json.dumps(out))
"""


def main(argv: list[str] | None = None) -> int:
    """Print the table; return the exit code."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--rounds", type=int, default=1)
    args = parser.parse_args(argv)
    for rnd in range(1, args.rounds + 1):
        for case in ("default", "retained"):
            done = subprocess.run(
                [sys.executable, "-c", _CHILD, str(HERE), case],
                capture_output=True,
                text=True,
                check=True,
            )
            for label, r in json.loads(done.stdout).items():
                print(
                    f"round {rnd} {case:9s} {label}: min {r['min_ms']:6.1f} ms "
                    f"({r['faults_at_min']} faults), median {r['median_ms']:6.1f} ms "
                    f"({r['faults_at_median']} faults)",
                    flush=True,
                )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
