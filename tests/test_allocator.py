"""linerr.allocator: the process setting that keeps freed heap memory mapped."""

from __future__ import annotations

import json
import platform
import subprocess
import sys

import pytest

from linerr.allocator import retain_freed_memory

_REPEATED_BUDGET = r"""
import json, resource, sys
from linerr.allocator import retain_freed_memory
applied = retain_freed_memory() if sys.argv[1] == "1" else False
from linerr.propagate import error_budget
from linerr.scenario import load_scenario
trajectory = load_scenario("thesis").trajectory(duration=600.0)
faults = []
for _ in range(4):
    f0 = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
    error_budget(trajectory, "thesis-laser")
    faults.append(resource.getrusage(resource.RUSAGE_SELF).ru_minflt - f0)
print(json.dumps({"applied": applied, "faults": faults}))
"""


def _faults(retain: bool) -> dict:
    done = subprocess.run(
        [sys.executable, "-c", _REPEATED_BUDGET, "1" if retain else "0"],
        capture_output=True,
        text=True,
        check=True,
    )
    return json.loads(done.stdout)


@pytest.mark.skipif(platform.libc_ver()[0] != "glibc", reason="a glibc setting")
def test_a_repeated_budget_faults_in_next_to_no_fresh_memory() -> None:
    """The fourth 10-min budget of a process with the setting takes fewer than 100 page faults
    (1-4 on the benchmark machine; a process without it faulted 5,300 pages in again on every
    call there, and the first call, which maps them, 6,800-8,200)."""
    got = _faults(retain=True)
    assert got["applied"] is True
    assert got["faults"][-1] < 100, got


def test_the_setting_refuses_what_is_not_a_byte_count() -> None:
    for bad in (-1, 1.5, "256", True):
        with pytest.raises(ValueError, match="nbytes"):
            retain_freed_memory(bad)  # type: ignore[arg-type]


def test_every_command_makes_the_setting(monkeypatch: pytest.MonkeyPatch) -> None:
    from click.testing import CliRunner

    import linerr.cli.app as app

    calls: list[int] = []
    monkeypatch.setattr(app, "retain_freed_memory", lambda: calls.append(1) or True)
    result = CliRunner().invoke(app.main, ["scenario", "list"])
    assert result.exit_code == 0, result.output
    assert calls == [1]
