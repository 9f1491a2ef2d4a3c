"""The ``linerr scenario list / show / check`` commands."""

from __future__ import annotations

import json
from typing import Any

import click

from linerr.cli.app import (
    echo,
    handle_errors,
    main,
    scenario_argument,
)
from linerr.cli.common import (
    note_cut,
)


@main.group()
def scenario() -> None:
    """List, show and check scenario files."""


@scenario.command("list")
@handle_errors
def scenario_list() -> None:
    """List the bundled scenarios.

    \b
    Example:
      linerr scenario list
    """
    from linerr.scenario import bundled_scenario_names, load_scenario

    for name in bundled_scenario_names():
        sc = load_scenario(name)
        click.echo(f"{name:20s} {sc.description}")


@scenario.command("show")
@click.argument("name", default="thesis")
@click.option(
    "--expand",
    is_flag=True,
    help="Replace the [sensors] table by the full sensor spec: every term and axis in data-sheet "
    "units, with its reference and signs (and a [baro] table by every key with its unit).",
)
@handle_errors
def scenario_show(name: str, expand: bool) -> None:
    """Print a bundled scenario's TOML so it can be copied and edited.

    \b
    Examples:
      linerr scenario show thesis > my.toml
      linerr scenario show thesis --expand > my-sensors.toml
    """
    from linerr.scenario import bundled_scenario_text, load_scenario

    text = bundled_scenario_text(name)
    if expand:
        from linerr.scenario import replace_sensors_table
        from linerr.sensors import sensor_set_toml

        sc = load_scenario(name)
        text = replace_sensors_table(text, sensor_set_toml(sc.sensors()))
        baro = sc.baro()
        if baro is not None:
            from linerr.baro import baro_toml

            text = replace_sensors_table(text, baro_toml(baro), table="baro")
    click.echo(text, nl=False)


@scenario.command("check")
@scenario_argument
@handle_errors
def scenario_check(scenario: str | None) -> None:
    """Validate a scenario file and print every value the commands will use.

    Runs every check the commands run (profile built, sensors, limits, structure and the
    allocation table as the allocator reads them) and prints the effective values: each
    analysis option and limit as typed (or its default), the full sensor spec in data-sheet
    units, and the [structure] and [allocation] tables.

    \b
    Example:
      linerr scenario check my.toml
    """
    from linerr.scenario import load_scenario

    sc = load_scenario(scenario)
    if sc.allocation_raw:  # the allocator interprets its own table: every value checked here too
        from linerr.allocate import scenario_options

        scenario_options(sc).bounds(sc.sensors())
    raw = _raw_tables(sc)
    echo(f"scenario   {sc.name}: {sc.description}")
    echo(f"source     {sc.source} (sha256 {sc.sha256[:12]})")
    echo(f"earth      {sc.earth_model}")
    _echo_profile(sc)
    _echo_block("analysis", _analysis_lines(sc, raw.get("analysis", {})))
    echo(f"alignment  {sc.alignment.describe()}")
    from linerr.baro import describe_baro

    echo(f"baro       {describe_baro(sc.baro())}")
    _echo_block("limits", _limit_lines(raw.get("limits", [])) or ["none"])
    _echo_block("sensors", _sensor_lines(sc))
    gravity = sc.gravity()
    if gravity is not None:
        echo(f"gravity    {', '.join(gravity.active_sources)} (first-order Markov in distance)")
    for table in ("structure", "allocation"):
        if raw.get(table):
            _echo_block(table, _toml_lines(raw[table]))
    note_cut(sc, sc.analysis.duration)
    echo("ok")


def _raw_tables(sc: Any) -> dict[str, Any]:
    """The scenario's tables as typed (re-read from its source)."""
    from pathlib import Path

    from linerr.scenario import bundled_scenario_text
    from linerr.tomlfile import parse_toml_text, read_toml_file

    if sc.source.startswith("bundled:"):
        name = sc.source.removeprefix("bundled:")
        return dict(parse_toml_text(bundled_scenario_text(name), sc.source))
    return dict(read_toml_file(Path(sc.source))[0])


def _echo_block(label: str, lines: list[str]) -> None:
    for i, line in enumerate(lines):
        echo(f"{label if i == 0 else '':10s} {line}")


def _typed(value: Any) -> str:
    return json.dumps(value) if isinstance(value, str) else repr(value)


def _echo_profile(sc: Any) -> None:
    spec = sc.profile()
    typed = {k: v for k, v in sc.profile_raw.items() if k not in ("segment", "start")}
    shown = ", ".join(f"{k} = {_typed(v)}" for k, v in typed.items())
    start = sc.profile_raw.get("start")
    extra = f"; start {_toml_inline(start)}" if isinstance(start, dict) else ""
    echo(f"profile    {spec.name}: {len(spec.segments)} segments ({shown}{extra})")


def _toml_inline(table: dict[str, Any]) -> str:
    return "{" + ", ".join(f"{k} = {_typed(v)}" for k, v in table.items()) + "}"


def _analysis_lines(sc: Any, typed: dict[str, Any]) -> list[str]:
    """Every analysis option: as typed, or its default value in the unit the docs use."""
    from linerr.profile.controls import build_controls
    from linerr.units import format_quantity

    a = sc.analysis
    own = build_controls(sc.profile(), g_ref=9.80665).t_end  # the parse's build, remembered
    effective = {
        "duration": f"the profile's own length, {own:.6g} s"
        if a.duration is None
        else format_quantity(a.duration, "s", precision=12),
        "sensor_rate": format_quantity(a.sensor_rate, "Hz", precision=12),
        "nav_rate": format_quantity(a.nav_rate, "Hz", precision=12),
        "output_rate": format_quantity(a.output_rate, "Hz", precision=12),
        "algorithm": a.algorithm,
        "vertical_time_constant": format_quantity(a.vertical_time_constant, "s", precision=12),
        "monte_carlo_runs": a.monte_carlo_runs,
        "seed": a.seed,
    }
    lines = []
    for key, value in effective.items():
        if key in typed:
            lines.append(f"{key} = {_typed(typed[key])}")
        else:
            lines.append(f"{key} = {_typed(value) if key != 'duration' else value}  (default)")
    return lines


def _limit_lines(limits: Any) -> list[str]:
    out = []
    for i, entry in enumerate(limits if isinstance(limits, list) else []):
        body = ", ".join(f"{k} = {_typed(v)}" for k, v in entry.items() if k != "output")
        out.append(f"[{i}] {entry.get('output')}: {body}")
    return out


def _sensor_lines(sc: Any) -> list[str]:
    """The full sensor spec in data-sheet units (what ``scenario show --expand`` writes)."""
    from linerr.sensors import sensor_set_toml

    return [line for line in sensor_set_toml(sc.sensors()).splitlines() if line.strip()]


def _toml_lines(table: dict[str, Any], prefix: str = "") -> list[str]:
    out = []
    for key, value in table.items():
        name = f"{prefix}{key}"
        if isinstance(value, dict):
            out.extend(_toml_lines(value, name + "."))
        elif isinstance(value, list) and value and all(isinstance(v, dict) for v in value):
            out.extend(f"{name}[{i}] = {_toml_inline(v)}" for i, v in enumerate(value))
        else:
            out.append(f"{name} = {_typed(value)}")
    return out
