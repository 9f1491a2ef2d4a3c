"""Compare two checkouts of linerr on the same harness rows, in alternating processes.

On these shared 2-core machines a figure can move 20-50 % within minutes, so two runs of the
harness taken one after the other do not say whether a change made something faster. This
script runs ``benchmarks/run.py`` of a *base* and a *head* checkout in turn, several rounds,
each in a fresh process with that checkout first on ``PYTHONPATH``, and prints every round's
medians and the head / base ratio of each round: a change is real when every round agrees.

Each checkout must be importable as is, with its compiled kernels built in place (in a
``git worktree``, ``pip wheel --no-deps <tree>`` and the wheel's ``linerr/_aot*.so`` copied into
the tree; this checkout's own editable install already has it)::

    git worktree add /tmp/base <commit>
    python benchmarks/ab.py /tmp/base budget_30min budget_84min --rounds 3 --repeat 7
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent


def _run(tree: Path, rows: list[str], repeat: int) -> dict[str, float]:
    """Median seconds of each selected row, from one harness process on ``tree``."""
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "run.json"
        env = {**os.environ, "PYTHONPATH": str(tree)}
        cmd = [sys.executable, str(tree / "benchmarks" / "run.py"), *rows]
        cmd += ["--repeat", str(repeat), "--json", str(out)]
        done = subprocess.run(cmd, env=env, cwd=tree, capture_output=True, text=True)
        if done.returncode != 0:
            raise SystemExit(f"{tree}: the harness failed\n{done.stderr[-2000:]}")
        results = json.loads(out.read_text())["results"]
    return {name: float(r["median_s"]) for name, r in results.items()}


def main(argv: list[str] | None = None) -> int:
    """Command line: ``ab.py BASE ROW ... [--head TREE] [--rounds N] [--repeat N]``."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("base", type=Path, help="checkout to compare against")
    parser.add_argument("rows", nargs="+", help="harness rows (names containing these words)")
    parser.add_argument("--head", type=Path, default=HERE.parent, help="default: this checkout")
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--repeat", type=int, default=7)
    args = parser.parse_args(argv)
    trees = {"base": args.base.resolve(), "head": args.head.resolve()}
    seen: dict[str, dict[str, list[float]]] = {"base": {}, "head": {}}
    for rnd in range(1, args.rounds + 1):
        for label, tree in trees.items():
            for name, sec in _run(tree, args.rows, args.repeat).items():
                seen[label].setdefault(name, []).append(sec)
        line = []
        for name in sorted(set(seen["base"]) & set(seen["head"])):
            b, h = seen["base"][name][-1], seen["head"][name][-1]
            line.append(f"{name} {b * 1e3:.1f} -> {h * 1e3:.1f} ms ({h / b:.2f})")
        print(f"round {rnd}: " + "; ".join(line), flush=True)
    print("\nrow: base medians / head medians (ms), head / base per round")
    for name in sorted(set(seen["base"]) & set(seen["head"])):
        b, h = seen["base"][name], seen["head"][name]
        ratios = ", ".join(f"{y / x:.2f}" for x, y in zip(b, h, strict=True))
        print(
            f"  {name}: {statistics.median(b) * 1e3:.1f} / {statistics.median(h) * 1e3:.1f}; "
            f"{ratios}"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
