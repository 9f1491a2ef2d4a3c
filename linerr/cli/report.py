"""The ``linerr report`` command: the HTML report."""

from __future__ import annotations

from pathlib import Path

import click

from linerr.cli.app import (
    State,
    echo,
    handle_errors,
    main,
    scenario_argument,
)
from linerr.cli.common import (
    force_option,
)
from linerr.errors import LinerrError


@main.command()
@scenario_argument
@click.option(
    "--out",
    type=click.Path(file_okay=False, path_type=Path),
    default=Path("linerr-report"),
    show_default=True,
    help="Output folder.",
)
@click.option("--svg", is_flag=True, help="Also write every figure as SVG.")
@click.option(
    "--runs",
    type=int,
    default=200,
    show_default=True,
    help="Monte Carlo runs of the validation section (0 skips it; the full N is linerr validate).",
)
@click.option(
    "--second",
    "second_spec",
    metavar="SCENARIO",
    default=None,
    help="Scenario (file or bundled name) whose answer is shown beside this one's. Default: "
    "the same scenario after the bundled thesis-aligned alignment when it starts at truth, "
    "starting at truth when it aligns.",
)
@click.option(
    "--no-second", is_flag=True, help="Leave the second answer (truth start / aligned) out."
)
@force_option
@handle_errors
def report(
    scenario: str | None,
    out: Path,
    svg: bool,
    runs: int,
    second_spec: str | None,
    no_second: bool,
    force: bool,
) -> None:
    """Write the analysis report of a scenario: HTML with figures, CSV and JSON data.

    \b
    Examples:
      linerr report
      linerr report my.toml --out my-report --svg
      linerr report thesis --second thesis-aligned
      linerr report --no-second

    The report shows two answers: the scenario's, and beside it (linear: budget, verdicts,
    contributors, allocation) the same scenario with the other start, aligned when it starts at
    truth and at truth when it aligns; --second picks another scenario, --no-second leaves it
    out. The folder is published whole when the report is complete. An earlier linerr report
    there is replaced; a folder holding anything linerr did not write is refused unless --force.
    """
    from linerr.fileio import check_output_folder
    from linerr.report import default_second, write_report
    from linerr.scenario import load_scenario

    if runs < 0 or runs == 1:
        raise LinerrError(f"--runs: use 0 (skip) or at least 2 Monte Carlo runs, got {runs}")
    if no_second and second_spec is not None:
        raise LinerrError(
            f"--second {second_spec} and --no-second: give one of them (--no-second leaves the "
            "second answer out)"
        )
    check_output_folder(out, force=force)
    sc = load_scenario(scenario)
    second = None
    if not no_second:
        second = default_second(sc) if second_spec is None else load_scenario(second_spec)
    index = write_report(
        sc,
        out,
        progress=None if State.quiet else echo,
        svg=svg,
        mc_runs=runs,
        force=force,
        second=second,
    )
    echo(f"report written: {index}")
