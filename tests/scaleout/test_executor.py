"""Backends: scheduler addresses checked before connecting; Ctrl-C stops everything at once."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from linerr.errors import LinerrError
from linerr.scaleout.executor import check_scheduler
from tests.environment import needs


@pytest.mark.parametrize(
    "good",
    [
        None,
        "inprocess",
        "processes",
        "local",
        "tcp://127.0.0.1:8786",
        "tls://scheduler.example.org:8786",
        "tcp://[::1]:8786",
        "tcp://node-7:1",
    ],
)
def test_good_schedulers(good: str | None) -> None:
    assert check_scheduler(good) == good


@pytest.mark.parametrize(
    ("bad", "pattern"),
    [
        ("tcp://", r"expected tcp://HOST:PORT"),
        ("tcp://h:abc", r"the port must be an integer 1-65535, got 'abc'"),
        ("tcp://h:0", r"the port must be an integer 1-65535, got '0'"),
        ("tcp://h:70000", r"the port must be an integer 1-65535"),
        ("tcp://:8786", r"expected tcp://HOST:PORT"),
        ("tcp://bad host:1", r"expected tcp://HOST:PORT"),
        ("ucx://h:1", r"protocol 'ucx' is not supported; use tcp://HOST:PORT or tls://HOST:PORT"),
        ("inproc://x", r"protocol 'inproc' is not supported"),
        ("ws://h:1", r"protocol 'ws' is not supported"),
        ("dask", r"is not known; use 'inprocess', 'processes'"),
    ],
)
def test_bad_schedulers_are_refused_before_connecting(bad: str, pattern: str) -> None:
    start = time.perf_counter()
    with pytest.raises(LinerrError, match=pattern):
        check_scheduler(bad)
    assert time.perf_counter() - start < 0.1  # no connection attempt (was a 60 s stall)


_SCENARIO = """
[scenario]
name = "interrupt"
[profile]
preset = "thesis"
[analysis]
duration = "600 s"
"""


def _children(pid: int) -> list[int]:
    try:
        text = Path(f"/proc/{pid}/task/{pid}/children").read_text()
    except OSError:
        return []
    return [int(c) for c in text.split()]


@pytest.mark.slow
@pytest.mark.parametrize("scheduler", [None, "processes", "local"])
def test_ctrl_c_one_line_exit_130_everything_stopped(tmp_path: Path, scheduler: str | None) -> None:
    """SIGINT to the whole process group, as a terminal sends it, in the middle of a study."""
    if scheduler == "local":
        pytest.importorskip("distributed")
    if scheduler is None:
        needs(Path("/proc/self/task").exists(), "/proc to see the pool's workers")
    scenario = tmp_path / "s.toml"
    scenario.write_text(_SCENARIO)
    store = tmp_path / "study"
    args = [sys.executable, "-m", "linerr.cli", "simulate", str(scenario), "--monte-carlo"]
    args.append("100000")
    if scheduler is not None:  # None: linerr.nav.monte_carlo's own pool, no store
        args += ["--scheduler", scheduler, "--workers", "2", "--store", str(store)]
    proc = subprocess.Popen(
        args,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    try:
        deadline = time.monotonic() + 240.0

        def busy() -> bool:
            if scheduler is None:
                return len(_children(proc.pid)) >= 2  # both pool workers started
            return bool(list(store.glob("chunk-*.parquet")))  # a chunk is done: workers busy

        while not busy():
            assert proc.poll() is None, proc.communicate()
            assert time.monotonic() < deadline
            time.sleep(0.05)
        time.sleep(0.5 if scheduler is None else 0.0)
        start = time.monotonic()
        os.killpg(proc.pid, signal.SIGINT)
        _, err = proc.communicate(timeout=30)
        stopped = time.monotonic() - start
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    assert proc.returncode == 130
    assert err.strip().splitlines() == ["linerr: interrupted"]
    assert stopped < 2.0 + 1.0  # 2 s target; 1 s of slack for a loaded CI machine
    deadline = time.monotonic() + 5.0  # killed workers may linger a moment as zombies
    while time.monotonic() < deadline:
        try:
            os.killpg(proc.pid, 0)
        except ProcessLookupError:
            break
        time.sleep(0.1)
    with pytest.raises(ProcessLookupError):
        os.killpg(proc.pid, 0)  # no worker outlives the command
