"""The ``linerr scenario list / show / check`` commands."""

from __future__ import annotations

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
    """Validate a scenario file and print a summary.

    \b
    Example:
      linerr scenario check my.toml
    """
    from linerr.scenario import load_scenario

    sc = load_scenario(scenario)
    if sc.allocation_raw:  # the allocator interprets its own table: every value checked here too
        from linerr.allocate import scenario_options

        scenario_options(sc).bounds(sc.sensors())
    a = sc.analysis
    echo(f"scenario   {sc.name}: {sc.description}")
    echo(f"source     {sc.source} (sha256 {sc.sha256[:12]})")
    echo(f"earth      {sc.earth_model}")
    echo(
        f"analysis   sensors {a.sensor_rate:g} Hz, navigation {a.nav_rate:g} Hz, output "
        f"{a.output_rate:g} Hz, algorithm {a.algorithm}, duration "
        + ("profile" if a.duration is None else f"{a.duration:g} s")
    )
    echo(f"alignment  {sc.alignment.describe()}")
    from linerr.baro import describe_baro

    echo(f"baro       {describe_baro(sc.baro())}")
    echo(f"limits     {len(sc.limits)}")
    gravity = sc.gravity()
    if gravity is not None:
        echo(f"gravity    {', '.join(gravity.active_sources)} (first-order Markov in distance)")
    note_cut(sc, a.duration)
    echo("ok")
