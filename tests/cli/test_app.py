"""linerr.cli.app: the process settings the command group makes before a command runs."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest
from click.testing import CliRunner

from linerr.cli import app
from tests.environment import needs


@pytest.fixture
def no_blas_variables(monkeypatch: pytest.MonkeyPatch) -> None:
    for name in app.BLAS_THREAD_VARIABLES:
        monkeypatch.delenv(name, raising=False)


def test_commands_pin_blas_to_one_thread_but_validate(no_blas_variables: None) -> None:
    app.pin_blas_threads("validate")
    assert not any(name in os.environ for name in app.BLAS_THREAD_VARIABLES)
    app.pin_blas_threads("report")
    assert all(os.environ[name] == "1" for name in app.BLAS_THREAD_VARIABLES)


def test_a_users_blas_setting_is_kept(
    no_blas_variables: None, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("OPENBLAS_NUM_THREADS", "2")
    app.pin_blas_threads("budget")
    assert os.environ["OPENBLAS_NUM_THREADS"] == "2"


def test_the_group_pins_blas_for_the_command_it_runs(no_blas_variables: None) -> None:
    result = CliRunner().invoke(app.main, ["scenario", "list"])
    assert result.exit_code == 0, result.output
    assert os.environ["OPENBLAS_NUM_THREADS"] == "1"


_BLAS_THREADS = r"""
import ctypes, glob, json, os, sys
from linerr.cli import app
try:
    app.main(sys.argv[1:], standalone_mode=False)
except SystemExit:
    pass
import numpy as np  # loaded after the group ran, as in a command
threads = None
libs = os.path.join(os.path.dirname(np.__file__), os.pardir, "numpy.libs", "*openblas*")
for path in glob.glob(libs):
    lib = ctypes.CDLL(path)
    for name in ("scipy_openblas_get_num_threads64_", "openblas_get_num_threads"):
        if hasattr(lib, name):
            threads = getattr(lib, name)()
print(json.dumps(threads))
"""


def test_numpy_loads_with_one_blas_thread_in_a_command_and_its_own_in_validate() -> None:
    """In a fresh process, as a command runs: numpy's bundled OpenBLAS asked for its thread
    count after the group made its settings."""
    # OpenBLAS also reads these when its own variable is unset
    fallbacks = ("GOTO_NUM_THREADS", "OMP_NUM_THREADS")
    env = {
        k: v
        for k, v in os.environ.items()
        if k not in app.BLAS_THREAD_VARIABLES and k not in fallbacks
    }

    def threads(*args: str) -> int | None:
        done = subprocess.run(
            [sys.executable, "-c", _BLAS_THREADS, *args],
            capture_output=True,
            text=True,
            check=True,
            env=env,
        )
        return json.loads(done.stdout.strip().splitlines()[-1])

    one = threads("scenario", "list")
    needs(one is not None, "numpy's bundled OpenBLAS (its thread count read through ctypes)")
    assert one == 1
    assert threads("validate", "--help") == os.cpu_count()
