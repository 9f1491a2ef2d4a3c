"""The garbage-collector settings of a command (linerr.cli.collector): set while it runs, restored
after it, and every object frozen when the process exits."""

from __future__ import annotations

import gc
import subprocess
import sys

from click.testing import CliRunner

from linerr.cli import main
from linerr.cli.collector import GC_THRESHOLD0, collector_paused

_PROBE = """
import atexit, gc, sys
# Registered before the command: atexit runs it after the command's own exit handler.
atexit.register(lambda: print("frozen at exit:", gc.get_freeze_count() > 0))
from linerr.cli import main
sys.argv = ["linerr", "scenario", "list"]
main()
"""


def test_a_command_runs_with_the_raised_threshold_and_restores_it() -> None:
    seen: list[tuple[int, int, int]] = []
    before = gc.get_threshold()
    gc.set_threshold(700, before[1], before[2])
    try:

        @main.command("_probe_gc", hidden=True)
        def probe() -> None:
            seen.append(gc.get_threshold())

        try:
            result = CliRunner().invoke(main, ["_probe_gc"])
        finally:
            main.commands.pop("_probe_gc")
        assert result.exit_code == 0, result.output
        assert seen == [(GC_THRESHOLD0, before[1], before[2])]
        assert gc.get_threshold() == (700, before[1], before[2])
    finally:
        gc.set_threshold(*before)


def test_a_higher_threshold_is_left_alone() -> None:
    before = gc.get_threshold()
    gc.set_threshold(GC_THRESHOLD0 * 5, before[1], before[2])
    try:
        assert CliRunner().invoke(main, ["scenario", "list"]).exit_code == 0
        assert gc.get_threshold() == (GC_THRESHOLD0 * 5, before[1], before[2])
    finally:
        gc.set_threshold(*before)


def test_the_process_freezes_its_objects_at_exit() -> None:
    proc = subprocess.run(
        [sys.executable, "-c", _PROBE], capture_output=True, text=True, check=True
    )
    assert "thesis" in proc.stdout
    assert proc.stdout.strip().splitlines()[-1] == "frozen at exit: True"


def test_collector_paused_pauses_and_leaves_no_object_frozen() -> None:
    assert gc.isenabled()
    with collector_paused():
        assert not gc.isenabled()
        made = [[i] for i in range(5000)]  # young objects, more than one generation's worth
    assert gc.isenabled()
    assert gc.get_freeze_count() == 0
    assert gc.get_count()[0] < 100  # moved on to the oldest generation, not left to walk
    assert gc.is_tracked(made[0])


def test_collector_paused_restores_a_disabled_collector_and_others_frozen_objects() -> None:
    gc.disable()
    gc.freeze()
    try:
        frozen = gc.get_freeze_count()
        with collector_paused():
            pass
        assert not gc.isenabled()
        # not unfrozen by the block: an unfreeze empties the permanent generation, while frozen
        # objects that reference counting frees meanwhile (another thread runs under xdist)
        # only lower the count by a few
        assert gc.get_freeze_count() > frozen // 2
    finally:
        gc.unfreeze()
        gc.enable()
