"""The ``linerr budget`` command: the linear error budget."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import click

from linerr.cli.app import (
    echo,
    handle_errors,
    main,
    scenario_argument,
)
from linerr.cli.collector import collector_paused
from linerr.cli.common import (
    check_outputs,
    duration_option,
    parse_duration,
    print_table,
)
from linerr.errors import LinerrError


@main.command()
@scenario_argument
@click.option(
    "--time", "at_time", metavar="TIME", help='Budget at this time ("20 min"); default: the end.'
)
@click.option("--units", type=click.Choice(["report", "si"]), default="report", show_default=True)
@click.option("--histories", is_flag=True, help="Also write one-sigma and case histories.")
@click.option(
    "--json",
    "json_path",
    type=click.Path(dir_okay=False, path_type=Path),
    help="Write the budget (time_s, outputs, sources, final, sigma_final, sensitivity).",
)
@duration_option
@handle_errors
def budget(
    scenario: str | None,
    at_time: str | None,
    units: str,
    histories: bool,
    json_path: Path | None,
    duration: str | None,
) -> None:
    """Linear error budget: every source's response, covariance, CEP, sensitivity tables.

    \b
    Examples:
      linerr budget
      linerr budget --time "20 min" --json budget.json
      linerr budget my.toml --duration "84 min"
    """
    # The budget makes next to no cyclic garbage; the collector would only walk the objects of
    # the imports again and again (collector_paused).
    with collector_paused():
        _budget(scenario, at_time, units, histories, json_path, duration)


def _budget(
    scenario: str | None,
    at_time: str | None,
    units: str,
    histories: bool,
    json_path: Path | None,
    duration: str | None,
) -> None:
    """The work of :func:`budget` (its options, as click parsed them)."""
    from linerr.propagate import group_rows
    from linerr.scenario import load_scenario
    from linerr.units import parse_quantity

    check_outputs(json_path=json_path)
    when = None if at_time is None else parse_quantity(at_time, "time", field="--time")
    dur = parse_duration(duration)
    sc = load_scenario(scenario)
    traj = sc.trajectory(duration=dur)
    end = float(traj.time[-1])
    if when is not None and not 0.0 <= when <= end + 1e-9:
        raise LinerrError(f'--time "{at_time}": outside the flight, 0 to {end:g} s')
    result = sc.budget(trajectory=traj)
    outputs, rows = group_rows(result, time=when, units=units)
    data = result.to_dict(units, histories=histories, time=when)
    unit_map = data["outputs"]
    shown = data["at_time_s"]
    print_table(
        f"{sc.name}: error budget at t = {shown:.0f} s (each group at its tolerance)",
        ["group", *[f"{o} [{unit_map[o]}]" for o in outputs]],
        [[label, *[f"{vals[o]:.4g}" for o in outputs]] for label, vals in rows],
    )
    _print_random_groups(data, outputs, unit_map, shown)
    echo(
        f"CEP {data['cep_final']:.4g} {data['cep_unit']}, CEP rate "
        f"{data['cep_rate_final']:.4g} {data['cep_rate_unit']} (exact elliptical, at t = "
        f"{shown:.0f} s)"
    )
    for table in data["sensitivity"]:
        columns = table["columns"]
        print_table(
            f"sensitivity at t = {table['time_s']:.0f} s: percent change of each error when "
            f"each {table['baseline']} group is scaled by {table['factor']:g} "
            "(thesis Tables IV/V report the reduction, i.e. the negative of these)",
            ["output", *columns],
            [
                [o, *["-" if vals[c] is None else f"{vals[c]:+.1f}" for c in columns]]
                for o, vals in table["rows"].items()
            ],
        )
    data["scenario"] = {"name": sc.name, "source": sc.source, "sha256": sc.sha256}
    if json_path is not None:
        from linerr.fileio import write_json

        write_json(json_path, data, field="--json")
        echo(f"written: {json_path}")


_RANDOM_KINDS = ("white_noise", "gauss_markov", "quantization")


def _print_random_groups(
    data: dict[str, Any], outputs: tuple[str, ...], unit_map: dict[str, str], shown: float
) -> None:
    """One-sigma contribution of each random term group (random walk, Gauss-Markov bias
    instability and gravity, quantization): the budget rows that have no deterministic value."""
    import math

    groups: dict[str, list[str]] = {}
    for src in data["sources"]:
        if src["kind"] in _RANDOM_KINDS and src["tolerance_si"] > 0.0:
            groups.setdefault(src["name"].rsplit(".", 1)[0], []).append(src["name"])
    if not groups:
        return
    budget = data["budget_final"]

    def rss(names: list[str], o: str) -> float:
        return math.sqrt(sum((budget[n][o] or 0.0) ** 2 for n in names))

    print_table(
        f"random terms at t = {shown:.0f} s: one-sigma contribution of each group",
        ["group", *[f"{o} [{unit_map[o]}]" for o in outputs]],
        [[g, *[f"{rss(names, o):.4g}" for o in outputs]] for g, names in groups.items()],
    )
