"""What a fresh ``linerr budget`` process loads: only what the budget needs."""

from __future__ import annotations

import json
import subprocess
import sys

# The budget needs numba, numpy and (through numba) scipy.linalg; none of these. rich is only
# for a terminal: into a pipe the tables are drawn by linerr.cli.table.
NOT_NEEDED = ("cvxpy", "matplotlib", "dask", "pint", "pandas", "xarray", "control", "rich")
_PROBE = """
import json, sys
from linerr.cli import main
sys.argv = ["linerr", *json.loads(sys.argv[1])]
try:
    main()
except SystemExit as exc:
    code = exc.code
print(json.dumps({"code": code, "modules": sorted(sys.modules)}))
"""


def test_budget_into_a_pipe_loads_no_package_it_does_not_need() -> None:
    proc = subprocess.run(
        [sys.executable, "-c", _PROBE, json.dumps(["budget"])],
        capture_output=True,
        text=True,
        check=True,
    )
    result = json.loads(proc.stdout.strip().splitlines()[-1])
    assert result["code"] in (0, None), proc.stdout
    assert "error budget at t = 1800 s" in proc.stdout
    loaded = [
        m for m in result["modules"] if any(m == p or m.startswith(p + ".") for p in NOT_NEEDED)
    ]
    assert loaded == []
