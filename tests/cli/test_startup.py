"""What a fresh ``linerr budget`` process loads: only what the budget needs."""

from __future__ import annotations

from tests.command_probe import loaded_of, run_command

# The budget needs numpy and scipy (and numba only where the compiled kernels are missing:
# tests/test_native.py); none of these. rich is only for a terminal: into a pipe the tables are
# drawn by linerr.cli.table.
NOT_NEEDED = ("cvxpy", "matplotlib", "dask", "pint", "pandas", "xarray", "control", "rich")


def test_budget_into_a_pipe_loads_no_package_it_does_not_need() -> None:
    code, modules, stdout = run_command(["budget"])
    assert code in (0, None), stdout
    assert "error budget at t = 1800 s" in stdout
    assert loaded_of(modules, NOT_NEEDED) == []
