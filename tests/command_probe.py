"""Run a ``linerr`` command in a fresh interpreter and see which modules it loaded."""

from __future__ import annotations

import json
import subprocess
import sys
from collections.abc import Iterable
from typing import Any

_PROBE = """
import json, sys
from linerr.cli import main
sys.argv = ["linerr", *json.loads(sys.argv[1])]
code = 0
try:
    main()
except SystemExit as exc:
    code = exc.code
print(json.dumps({"code": code, "modules": sorted(sys.modules)}))
"""


def run_command(args: list[str]) -> tuple[Any, list[str], str]:
    """``(exit code, names of the loaded modules, stdout)`` of ``linerr ARGS`` in a new process."""
    proc = subprocess.run(
        [sys.executable, "-c", _PROBE, json.dumps(args)],
        capture_output=True,
        text=True,
        check=True,
    )
    result = json.loads(proc.stdout.strip().splitlines()[-1])
    return result["code"], result["modules"], proc.stdout


def loaded_of(modules: list[str], packages: Iterable[str]) -> list[str]:
    """The modules that are one of ``packages`` or inside one."""
    wanted = tuple(packages)
    return [m for m in modules if any(m == p or m.startswith(p + ".") for p in wanted)]
