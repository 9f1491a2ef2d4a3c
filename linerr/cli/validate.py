"""The ``linerr validate`` command: linear model against simulator and closed forms."""

from __future__ import annotations

import sys
from pathlib import Path

import click

from linerr.cli.app import (
    EXIT_FAILURE,
    echo,
    handle_errors,
    main,
    scenario_argument,
)
from linerr.cli.common import (
    check_outputs,
    force_option,
    parse_duration,
    print_table,
    progress_bar,
    scheduler_option,
)
from linerr.errors import LinerrError


@main.command()
@scenario_argument
@click.option(
    "--json",
    "json_path",
    type=click.Path(dir_okay=False, path_type=Path),
    help="Write the validation JSON here (cases, monte_carlo, computational_error).",
)
@click.option(
    "--out",
    type=click.Path(file_okay=False, path_type=Path),
    default=Path("linerr-validation"),
    show_default=True,
    help="Report folder.",
)
@click.option(
    "--runs",
    type=int,
    default=None,
    metavar="N",
    help="Monte Carlo runs per seed (default: the scenario's monte_carlo_runs; 0 skips).",
)
@click.option(
    "--seed",
    "seeds",
    type=click.IntRange(min=0),
    multiple=True,
    help="Monte Carlo seed, >= 0 (repeatable; default 1 2 3).",
)
@click.option(
    "--duration",
    "durations",
    multiple=True,
    metavar="TIME",
    help='Flight length of the cases, repeatable: --duration "30 min" --duration "84 min".',
)
@click.option("--no-10x", "no_10x", is_flag=True, help="Skip the 10 x tolerance cases.")
@click.option("--units", type=click.Choice(["report", "si"]), default="report", show_default=True)
@scheduler_option
@force_option
@handle_errors
def validate(
    scenario: str | None,
    json_path: Path | None,
    out: Path,
    runs: int | None,
    seeds: tuple[int, ...],
    durations: tuple[str, ...],
    no_10x: bool,
    units: str,
    scheduler: str | None,
    force: bool,
) -> None:
    """Prove the linear model against the nonlinear simulator, Monte Carlo and closed forms.

    Exit code 1 when a bar is missed (NRMS <= 1 % position/velocity, <= 2 % attitude; Monte
    Carlo sigma of every position and velocity output inside the 99 % simultaneous band at
    every time, each seed).

    \b
    Examples:
      linerr validate --json validation.json --out validation-report
      linerr validate my.toml --runs 200 --seed 7 --duration "30 min"
      linerr validate --scheduler local
    """
    from linerr.fileio import check_output_folder, write_json
    from linerr.scenario import load_scenario
    from linerr.validate import run_validation, write_validation_report

    check_outputs(json_path=json_path, scheduler=scheduler)
    check_output_folder(out, force=force)
    sc = load_scenario(scenario)
    if runs is not None and runs < 0:
        raise LinerrError(f"--runs: must be >= 0 (0 skips the Monte Carlo), got {runs}")
    durs = [d for d in (parse_duration(text) for text in durations) if d is not None] or None
    with progress_bar("Validation") as bar:
        result = run_validation(
            sc,
            n_runs=sc.analysis.monte_carlo_runs if runs is None else runs,
            seeds=seeds or (1, 2, 3),
            durations=durs,
            include_10x=not no_10x,
            scheduler=scheduler,
            progress=None if bar is None else (lambda done, total, _label: bar(done, total)),
        )
    report_path = write_validation_report(result, out, units=units, force=force)
    data = result.to_dict(units)
    rows = [
        [k, f"{w['nrms']:.2e}", f"{w['bar']:.0%}", str(w["case"]), str(w["output"])]
        for k, w in data["summary"]["worst_nrms"].items()
    ]
    print_table("worst NRMS over scored cases", ["class", "NRMS", "bar", "case", "output"], rows)
    data["scenario"] = {"name": sc.name, "source": sc.source, "sha256": sc.sha256}
    if json_path is not None:
        write_json(json_path, data, field="--json")
        echo(f"written: {json_path}")
    echo(f"report written: {report_path}  ({'PASS' if result.passed else 'FAIL'})")
    if not result.passed:
        sys.exit(EXIT_FAILURE)
