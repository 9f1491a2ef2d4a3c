"""linerr.pool: the one process pool; here, what happens to its workers when the parent dies."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

_PARENT = r"""
import os, sys, time
from pathlib import Path
from linerr.pool import pool_map

def task(folder, i):
    Path(folder, f"worker-{os.getpid()}").write_text("")
    time.sleep(120.0)
    return i

if __name__ == "__main__":
    for _ in pool_map(task, sys.argv[1], [0, 1], 2):
        pass
"""


def _ended(pid: int) -> bool:
    """No such process, or a zombie nobody has reaped yet (it runs no more code)."""
    try:
        status = Path(f"/proc/{pid}/status").read_text()
    except OSError:
        return True
    return "\nState:\tZ" in status or "\nState:\tX" in status


@pytest.mark.skipif(not Path("/proc/self/status").exists(), reason="reads /proc")
def test_workers_end_when_their_parent_is_killed(tmp_path: Path) -> None:
    """SIGKILL leaves no one to stop the workers: each must notice and end by itself (within
    its half-second watch, 3 s allowed for a loaded machine)."""
    parent = subprocess.Popen([sys.executable, "-c", _PARENT, str(tmp_path)])
    try:
        deadline = time.monotonic() + 60.0
        while len(list(tmp_path.glob("worker-*"))) < 2:
            assert parent.poll() is None
            assert time.monotonic() < deadline
            time.sleep(0.05)
        workers = [int(p.name.split("-")[1]) for p in tmp_path.glob("worker-*")]
        assert not any(_ended(pid) for pid in workers)
        parent.send_signal(signal.SIGKILL)
        parent.wait()
        deadline = time.monotonic() + 3.0
        while not all(_ended(pid) for pid in workers) and time.monotonic() < deadline:
            time.sleep(0.05)
        alive = [pid for pid in workers if not _ended(pid)]
    finally:
        if parent.poll() is None:
            parent.kill()
    for pid in alive:  # do not leave them behind even when the test fails
        os.kill(pid, signal.SIGKILL)
    assert alive == []
