"""The command line: every subcommand's happy path on short flights, JSON schemas, exit codes."""

from __future__ import annotations

import json
import tomllib
from pathlib import Path
from typing import Any

import pytest
from click.testing import CliRunner

from linerr.cli import EXIT_BAD_INPUT, main
from linerr.scenario import bundled_scenario_text
from tests.command_probe import loaded_of, run_command

SHORT = ["--duration", "120 s"]  # a 2-minute thesis flight keeps each command under a few s


def run(*args: str) -> tuple[int, str]:
    result = CliRunner().invoke(main, list(args))
    return result.exit_code, result.output


def assert_bad_input(code: int, output: str, *fragments: str) -> None:
    assert code == EXIT_BAD_INPUT, output
    assert "Traceback" not in output
    assert output.startswith("linerr: error: ")
    for fragment in fragments:
        assert fragment in output


def no_leftovers(folder: Path) -> None:
    left = [p.name for p in folder.iterdir() if p.name.startswith(".") or p.suffix == ".tmp"]
    assert left == []


def test_scenario_show_prints_the_bundled_toml() -> None:
    code, out = run("scenario", "show", "thesis")
    assert code == 0
    assert out == bundled_scenario_text("thesis")
    assert tomllib.loads(out)["scenario"]["name"] == "thesis"


def test_scenario_list_and_check() -> None:
    code, out = run("scenario", "list")
    assert code == 0
    assert out.startswith("thesis")
    code, out = run("scenario", "check")
    assert code == 0
    assert out.rstrip().endswith("ok")
    assert "baro       none: the reference altitude is the true altitude" in out


def test_scenario_check_shows_the_baro_table(tmp_path: Path) -> None:
    path = tmp_path / "baro.toml"
    path.write_text(bundled_scenario_text("thesis") + '\n[baro]\nbias = "30 ft"\nlag = "0.5 s"\n')
    code, out = run("scenario", "check", str(path))
    assert code == 0
    assert "baro       bias 30 ft, scale_factor 0 ppm, reference_altitude 0 ft, lag 0.5 s" in out
    bad = tmp_path / "bad.toml"
    bad.write_text(bundled_scenario_text("thesis") + '\n[baro]\nlag = "-1 s"\n')
    code, out = run("scenario", "check", str(bad))
    assert_bad_input(code, out, "bad.toml", "baro.lag", ">= 0")


def test_bad_scenario_file_is_exit_2_naming_the_key(tmp_path: Path) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text(bundled_scenario_text("thesis").replace('nav_rate = "5 Hz"', 'nav_rate = "3 m"'))
    code, out = run("scenario", "check", str(bad))
    assert_bad_input(code, out, "bad.toml", "analysis.nav_rate", "expected frequency")


def test_missing_scenario_file_is_exit_2(tmp_path: Path) -> None:
    code, out = run("budget", str(tmp_path / "nope.toml"))
    assert_bad_input(code, out, "scenario file not found")


def test_profile_plot(tmp_path: Path) -> None:
    png = tmp_path / "profile.png"
    code, out = run("profile", "--plot", str(png), *SHORT)
    assert code == 0, out
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "cruise" in out
    no_leftovers(tmp_path)


def test_simulate_json_schema_in_report_units(tmp_path: Path) -> None:
    out_json = tmp_path / "run.json"
    code, out = run("simulate", "--only", "gyro.bias", "--json", str(out_json), *SHORT)
    assert code == 0, out
    data = json.loads(out_json.read_text())
    assert data["units"]["v_north"] == "ft/s"
    assert data["units"]["lat"] == "nmi"
    assert data["units"]["roll"] == "deg"
    assert data["time_s"][0] == 0.0
    assert data["time_s"][-1] == pytest.approx(120.0)
    assert set(data["errors"]) >= {
        "roll",
        "pitch",
        "yaw",
        "v_north",
        "v_east",
        "v_up",
        "lat",
        "lon",
        "alt",
        "horizontal_position",
    }
    assert all(len(v) == len(data["time_s"]) for v in data["errors"].values())
    assert data["sources"] == ["gyro.bias.x", "gyro.bias.y", "gyro.bias.z"]
    no_leftovers(tmp_path)


def test_simulate_all_terms_is_seeded_and_reproducible(tmp_path: Path) -> None:
    # every term, random walk included: the scenario's seed drives the noise
    first, second = tmp_path / "a.json", tmp_path / "b.json"
    assert run("simulate", "--json", str(first), *SHORT)[0] == 0
    assert run("simulate", "--json", str(second), *SHORT)[0] == 0
    assert json.loads(first.read_text())["errors"] == json.loads(second.read_text())["errors"]
    third = tmp_path / "c.json"
    assert run("simulate", "--seed", "11", "--json", str(third), *SHORT)[0] == 0
    assert json.loads(third.read_text())["errors"] != json.loads(first.read_text())["errors"]


def test_simulate_monte_carlo_json(tmp_path: Path) -> None:
    out_json = tmp_path / "mc.json"
    code, out = run(
        "simulate", "--monte-carlo", "8", "--seed", "3", "--json", str(out_json), *SHORT
    )
    assert code == 0, out
    data = json.loads(out_json.read_text())
    assert data["n_runs"] == 8
    assert data["seed"] == 3
    assert set(data["std"]) == set(data["mean"])


@pytest.mark.parametrize(
    ("args", "fragments"),
    [
        (["--scale", "gyro=-1"], ["--scale gyro=-1", "must not be negative"]),
        (["--scale", "gyro"], ["--scale", "SOURCE=FACTOR"]),
        (["--monte-carlo", "0"], ["--monte-carlo", ">= 1, got 0"]),
        (["--algorithm", "rk4"], ["rk4"]),
        (["--only", "gyro.nothing"], ["gyro.nothing"]),
        (["--duration", "-5 s"], ["--duration", "must be positive"]),
        (["--duration", "5 m"], ["--duration", "expected time"]),
        (["--ideal", "--only", "gyro"], ["--ideal cannot be combined"]),
        (["--resume"], ["apply to --monte-carlo"]),
        (["--monte-carlo", "4", "--resume"], ["--resume needs --store"]),
    ],
)
def test_simulate_bad_options_are_exit_2(args: list[str], fragments: list[str]) -> None:
    code, out = run("simulate", *args, *([] if "--duration" in args else SHORT))
    assert_bad_input(code, out, *fragments)


def test_budget_json_schema(tmp_path: Path) -> None:
    out_json = tmp_path / "budget.json"
    code, out = run("budget", "--json", str(out_json), "--duration", "300 s")
    assert code == 0, out
    data = json.loads(out_json.read_text())
    for key in ("time_s", "outputs", "sources", "final", "sigma_final", "sensitivity"):
        assert key in data
    assert data["outputs"]["v_east"] == "ft/s"
    assert "gyro.bias.x" in data["final"]
    assert set(data["final"]["gyro.bias.x"]) >= {"v_north", "lat", "horizontal_position"}
    assert data["sigma_final"]["horizontal_position"] > 0.0
    assert "gyro (combined)" in out
    assert "1-sigma (all)" in out


def test_budget_time_outside_span_is_exit_2() -> None:
    code, out = run("budget", "--time", "2 hr", "--duration", "300 s")
    assert_bad_input(code, out, '--time "2 hr": outside the flight, 0 to 300 s')


def test_allocate_json_schema(tmp_path: Path) -> None:
    out_json = tmp_path / "alloc.json"
    code, out = run(
        "allocate", "--method", "worst_case", "--json", str(out_json), "--duration", "600 s"
    )
    assert code == 0, out
    data = json.loads(out_json.read_text())
    for key in ("status", "cost", "tolerances", "binding", "verified"):
        assert key in data
    assert data["status"] == "optimal"
    some = data["tolerances"]["gyro.bias.x"]
    assert some["unit"] == "deg/hr"
    assert 0.0 < some["ratio"] <= 1.0
    assert data["verified"]["confirmed"] is True
    assert data["verified"]["linear_margin"] >= 0.0


def test_allocate_bad_runs_is_exit_2() -> None:
    code, out = run("allocate", "--runs", "1", *SHORT)
    assert_bad_input(code, out, "--runs")


def test_validate_reduced(tmp_path: Path) -> None:
    out_json = tmp_path / "val.json"
    code, out = run(
        "validate",
        "--runs",
        "0",
        "--no-10x",
        "--duration",
        "300 s",
        "--json",
        str(out_json),
        "--out",
        str(tmp_path / "rep"),
    )
    assert code == 0, out
    data = json.loads(out_json.read_text())
    assert {"cases", "monte_carlo", "computational_error"} <= set(data)
    case = data["cases"][0]
    assert {"source", "output", "nrms", "peak_diff", "final_diff", "scored"} <= set(case)
    assert (tmp_path / "rep" / "validation.md").is_file()
    assert "PASS" in out


def test_sweep_table(tmp_path: Path) -> None:
    out_json = tmp_path / "sweep.json"
    code, out = run(
        "sweep",
        "--sensors",
        "thesis-laser",
        "--sensors",
        "navigation",
        "--scheduler",
        "inprocess",
        "--json",
        str(out_json),
        *SHORT,
    )
    assert code == 0, out
    data = json.loads(out_json.read_text())
    rows = [dict(zip(data["columns"], row, strict=True)) for row in data["rows"]]
    assert [r["sensor_set"] for r in rows] == ["thesis-laser", "navigation"]
    assert all(r["method"] == "linear" for r in rows)


def test_help_of_every_command_has_examples() -> None:
    for command in ("report", "budget", "simulate", "validate", "allocate", "profile", "sweep"):
        code, out = run(command, "--help")
        assert code == 0
        assert "Examples:" in out, command


def test_json_into_a_fifo_keeps_the_fifo(tmp_path: Path) -> None:
    import os
    import stat
    import threading

    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    received: list[bytes] = []
    reader = threading.Thread(target=lambda: received.append(fifo.read_bytes()))
    reader.start()
    code, output = run("budget", *SHORT, "--json", str(fifo))
    reader.join(timeout=30)
    assert code == 0, output
    assert stat.S_ISFIFO(fifo.stat().st_mode)  # was replaced by a regular 0600 file
    assert json.loads(received[0])["time_s"][-1] == 120.0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["pipe"]


@pytest.mark.parametrize(
    ("args", "fragments"),
    [
        (["profile", "--plot", "p.txt"], ["--plot", "unknown figure format '.txt'"]),
        (["budget", "--json", "{tmp}/file.txt/x.json"], ["--json", "is a file, not a folder"]),
        (["budget", "--json", "/proc/x.json"], ["--json", "cannot create files under /proc"]),
        (["simulate", "--monte-carlo", "4", "--scheduler", "tcp://"], ["--scheduler", "HOST:PORT"]),
        (["simulate", "--monte-carlo", "4", "--scheduler", "tcp://h:abc"], ["port must be"]),
        (["validate", "--out", "{tmp}"], ["--out", "did not write", "file.txt", "--force"]),
    ],
)
def test_bad_outputs_refused_before_any_computation(
    tmp_path: Path, args: list[str], fragments: list[str]
) -> None:
    import time

    (tmp_path / "file.txt").write_text("mine")
    start = time.perf_counter()
    code, output = run(*[a.replace("{tmp}", str(tmp_path)) for a in args])
    assert time.perf_counter() - start < 5.0  # before the trajectory is built
    assert_bad_input(code, output, *fragments)
    assert (tmp_path / "file.txt").read_text() == "mine"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file.txt"]


@pytest.mark.parametrize(
    ("table", "key"),
    [
        ('[sensors]\nset = "thesis-laser"\n[sensors.gyro]\nbias = 0.005\n', "sensors.gyro.bias"),
        ('[analysis]\nduration = "20"\n', "analysis.duration"),
    ],
)
def test_dimensional_value_without_unit_exits_2(tmp_path: Path, table: str, key: str) -> None:
    """`bias = 0.005` was silently 0.005 rad/s (1,031 deg/hr) and `scenario check` said ok."""
    path = tmp_path / "s.toml"
    path.write_text('[profile]\npreset = "thesis"\n' + table)
    code, output = run("scenario", "check", str(path))
    assert_bad_input(code, output, key, "has no unit", "e.g.")


def test_budget_time_is_honoured_in_the_json_and_the_headers_keep_units(tmp_path: Path) -> None:
    out = tmp_path / "b.json"
    code, output = run("budget", *SHORT, "--time", "1 min", "--json", str(out))
    assert code == 0, output
    data = json.loads(out.read_text())
    assert data["at_time_s"] == 60.0  # was the end of the flight (120 s) whatever --time said
    assert {table["time_s"] for table in data["sensitivity"]} == {60.0}
    assert data["time_s"][-1] == 120.0  # the histories still cover the flight
    assert "roll [deg]" in output  # rich read "[deg]" as markup and dropped it
    assert "horizontal_position [nmi]" in output  # never cut
    assert "at t = 60 s" in output
    whole = json.loads((tmp_path / "b.json").read_text())
    code, _ = run("budget", *SHORT, "--json", str(tmp_path / "end.json"))
    end = json.loads((tmp_path / "end.json").read_text())
    assert whole["cep_final"] < end["cep_final"]


def test_budget_time_outside_the_flight_is_refused_before_the_budget() -> None:
    code, output = run("budget", *SHORT, "--time", "40 min")
    assert_bad_input(code, output, '--time "40 min": outside the flight, 0 to 120 s')


@pytest.mark.parametrize(
    ("table", "fragment"),
    [
        ("exponent = 1e6", "allocation.exponent: must be > 0 and <= 8"),
        ('[allocation.weights]\n"gyro" = 1e308', "allocation.weights.gyro: must be a number"),
    ],
)
def test_scenario_check_runs_the_allocation_checks(
    tmp_path: Path, table: str, fragment: str
) -> None:
    """These passed `scenario check` and ended in a raw exception in `allocate` (exit 1)."""
    path = tmp_path / "a.toml"
    path.write_text('[profile]\npreset = "thesis"\n[allocation]\n' + table + "\n")
    code, output = run("scenario", "check", str(path))
    assert_bad_input(code, output, fragment)


@pytest.mark.parametrize(
    ("args", "fragment"),
    [
        (["--only", "gyro.bais"], '--only: "gyro.bais" matches no source of set'),
        (["--scale", "gyro.bais=0.5"], '--scale: "gyro.bais" matches no source'),
        (["--scale", "gyro=abc"], 'expected SOURCE=FACTOR such as "gyro.bias=0.5"'),
    ],
)
def test_simulate_options_checked_before_the_trajectory(args: list[str], fragment: str) -> None:
    """These were refused 17-22 s into the run; now before anything is computed."""
    import time

    start = time.perf_counter()
    code, output = run("simulate", *args)
    assert time.perf_counter() - start < 5.0  # the trajectory alone takes about 0.5 s warm
    assert_bad_input(code, output, fragment)


# Packages the cheap commands must not import (each costs 0.3-1 s at start-up). pint is on the
# list too: the bundled scenarios' units come from linerr._unit_table (tests/test_unit_table.py).
HEAVY = ("cvxpy", "matplotlib", "dask", "scipy.optimize", "scipy.spatial", "pint", "numba")


@pytest.mark.parametrize(
    "args",
    [
        ["--help"],
        ["scenario", "check"],
        ["scenario", "check", "transport"],
        ["scenario", "check", "thesis-84min"],
        ["scenario", "list"],
        ["scenario", "show", "thesis"],
    ],
)
def test_cheap_commands_do_not_import_heavy_packages(args: list[str]) -> None:
    """Deterministic stand-in for the latency target (scenario check <= 0.5 s): the modules a
    fresh process has loaded after the command, not a timing."""
    code, modules, stdout = run_command(args)
    assert code in (0, None), stdout
    assert loaded_of(modules, HEAVY) == []


def test_scenario_check_prints_every_effective_value(tmp_path: Path) -> None:
    """Typed values as typed, defaults marked, the sensor set expanded in data-sheet units."""
    path = tmp_path / "s.toml"
    path.write_text(
        '[profile]\npreset = "thesis"\n[sensors]\nset = "thesis-laser"\n'
        '[sensors.gyro.bias]\nx = "0.02 deg/hr"\n'
        '[analysis]\nduration = "20 min"\nnav_rate = "10 Hz"\n'
        '[[limits]]\noutput = "v_north"\nmax = "3 ft/s"\nstart = "1 min"\n'
    )
    code, out = run("scenario", "check", str(path))
    assert code == 0, out
    lines = out.splitlines()
    assert 'analysis   duration = "20 min"' in lines
    assert '           nav_rate = "10 Hz"' in lines
    assert '           sensor_rate = "50 Hz"  (default)' in lines
    assert "           seed = 1979  (default)" in lines
    assert 'limits     [0] v_north: max = "3 ft/s", start = "1 min"' in lines
    assert '           x = "0.02 deg/hr"' in lines  # the override, in its own unit
    assert '           z = "0.01 deg/hr"' in lines  # the set's value for the other axes
    assert '           x = "1.57 arcsec"' in lines  # every term of the set, expanded
    assert lines[-1] == "ok"
    code, out = run("scenario", "check")
    assert "analysis   duration = the profile's own length, 1800 s  (default)" in out


def test_report_shows_the_other_start_unless_told_not_to(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """`linerr report` passes the second answer: by default the other start of the same
    scenario; --second picks a scenario, --no-second leaves it out, both at once is refused."""
    import linerr.report as report

    seen: list[tuple[Any, Any]] = []

    def fake(sc: Any, out: Path, **kw: Any) -> Path:
        seen.append((sc, kw["second"]))
        return Path(out) / "index.html"

    monkeypatch.setattr(report, "write_report", fake)
    out = str(tmp_path / "rep")
    assert run("report", "--out", out)[0] == 0
    sc, second = seen[-1]
    assert sc.alignment.mode == "truth"
    assert second.alignment.mode == "stationary"
    assert second.name == "thesis"
    assert run("report", "thesis-aligned", "--out", out)[0] == 0
    assert seen[-1][1].alignment.mode == "truth"
    assert run("report", "--out", out, "--second", "transport")[0] == 0
    assert seen[-1][1].name == "transport"
    assert run("report", "--out", out, "--no-second")[0] == 0
    assert seen[-1][1] is None
    n = len(seen)
    code, output = run("report", "--out", out, "--no-second", "--second", "thesis-aligned")
    assert_bad_input(code, output, "--second thesis-aligned and --no-second")
    assert len(seen) == n


def test_version_names_the_kernels_form(monkeypatch: pytest.MonkeyPatch) -> None:
    from linerr import __version__, _native

    code, out = run("--version")
    assert code == 0
    status = _native.status()
    expected = (
        "compiled ahead of time (linerr._aot)"
        if status["compiled"]
        else f"numba, just in time: {status['reason']}"
    )
    assert out.splitlines() == [f"linerr, version {__version__}", f"kernels: {expected}"]
    monkeypatch.setenv("LINERR_NATIVE", "0")
    _native._reset()
    try:
        code, out = run("--version")
        assert out.splitlines()[1] == "kernels: numba, just in time: disabled by LINERR_NATIVE=0"
    finally:
        monkeypatch.delenv("LINERR_NATIVE")
        _native._reset()
