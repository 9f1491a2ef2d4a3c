"""The ``linerr simulate`` command: the nonlinear reference simulator."""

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
from linerr.cli.common import (
    check_outputs,
    duration_option,
    parse_duration,
    print_table,
    progress_bar,
    resume_option,
    scheduler_option,
    store_option,
    workers_option,
)
from linerr.errors import LinerrError


def _parse_scales(items: tuple[str, ...]) -> dict[str, float] | None:
    if not items:
        return None
    scales: dict[str, float] = {}
    for item in items:
        name, sep, value = item.partition("=")
        try:
            factor = float(value)
        except ValueError:
            factor = float("nan")
        if not sep or not name or not factor == factor:
            raise LinerrError(
                f'--scale: expected SOURCE=FACTOR such as "gyro.bias=0.5", got "{item}"'
            )
        if factor < 0.0:
            raise LinerrError(f"--scale {item}: the factor must not be negative, got {factor:g}")
        scales[name] = factor
    return scales


@main.command()
@scenario_argument
@click.option(
    "--only",
    multiple=True,
    metavar="SOURCE",
    help="Switch on only this source or group (repeatable), e.g. gyro.bias.",
)
@click.option("--ideal", is_flag=True, help="Ideal sensors: the algorithm's computational error.")
@click.option(
    "--structure",
    "with_structure",
    is_flag=True,
    help="Fly with the structural modes of the scenario's [structure] table (defaults if absent) "
    "sensed by the instruments.",
)
@click.option(
    "--scale",
    multiple=True,
    metavar="SOURCE=FACTOR",
    help='Scale a source or group, e.g. "gyro=0.5" (repeatable).',
)
@click.option("--algorithm", default=None, help="thesis (default), thesis-literal or exact.")
@click.option(
    "--monte-carlo",
    "n_runs",
    type=int,
    default=None,
    metavar="N",
    help="Run N random draws instead of one deterministic run.",
)
@click.option(
    "--seed",
    type=click.IntRange(min=0),
    default=None,
    help="Seed of the random terms and draws, >= 0 (default: the scenario's).",
)
@click.option(
    "--units",
    type=click.Choice(["report", "si"]),
    default="report",
    show_default=True,
    help="Units of the JSON errors: ft, ft/s, nmi, deg or SI.",
)
@click.option(
    "--json",
    "json_path",
    type=click.Path(dir_okay=False, path_type=Path),
    help="Write time_s, errors and units as JSON.",
)
@scheduler_option
@workers_option
@store_option
@resume_option
@duration_option
@handle_errors
def simulate(
    scenario: str | None,
    only: tuple[str, ...],
    ideal: bool,
    with_structure: bool,
    scale: tuple[str, ...],
    algorithm: str | None,
    n_runs: int | None,
    seed: int | None,
    units: str,
    json_path: Path | None,
    scheduler: str | None,
    workers: int | None,
    store: Path | None,
    resume: bool,
    duration: str | None,
) -> None:
    """Run the nonlinear reference simulator and print the final errors.

    \b
    Examples:
      linerr simulate --json run.json
      linerr simulate --only gyro.bias --json bias.json
      linerr simulate --ideal --algorithm exact
      linerr simulate --ideal --structure
      linerr simulate --scale all=0.5
      linerr simulate --monte-carlo 200 --seed 7 --json mc.json
      linerr simulate --monte-carlo 20000 --scheduler local --store mc-study
      linerr simulate --monte-carlo 20000 --scheduler local --store mc-study --resume
    """
    from linerr.fileio import write_json
    from linerr.nav import monte_carlo
    from linerr.nav import simulate as run_simulation
    from linerr.scenario import load_scenario

    check_outputs(json_path=json_path, scheduler=scheduler)
    sc = load_scenario(scenario)
    if n_runs is not None and n_runs < 1:
        raise LinerrError(f"--monte-carlo: the number of runs must be >= 1, got {n_runs}")
    if ideal and (only or scale or n_runs):
        raise LinerrError("--ideal cannot be combined with --only, --scale or --monte-carlo")
    scales = _parse_scales(scale)
    scale_arg: Any = scales
    if scales is not None and set(scales) == {"all"}:
        scale_arg = scales["all"]
    algo = algorithm or sc.analysis.algorithm
    if not ideal:  # names checked against the set now, not after the trajectory is built
        from linerr.sensors import match_sources

        sset = sc.sensors()
        if only:
            match_sources(sset, list(only), where="--only")
        for name in scales or {}:
            if name != "all":
                match_sources(sset, name, where="--scale")
    traj = sc.trajectory(duration=parse_duration(duration))
    common: dict[str, Any] = {
        **sc.simulator_options(),
        "algorithm": algo,
        "only": list(only) or None,
        "scale": scale_arg,
    }
    if algo == "exact":
        common.pop("nav_rate", None)
    else:
        common["nav_rate"] = sc.analysis.nav_rate
    sensors = "ideal" if ideal else sc.sensors()
    if with_structure and n_runs is not None:
        raise LinerrError("--structure applies to single runs, not to --monte-carlo")
    if with_structure:
        from linerr.structure import StructuralModel

        cfg = sc.structure()
        common["structure"] = StructuralModel(
            spec=cfg["spec"],
            station=cfg["station"],
            coupling=cfg["coupling"],
            lever_arm=cfg["lever_arm"],
        )
    if (scheduler or store or resume or workers) and n_runs is None:
        raise LinerrError("--scheduler, --workers, --store and --resume apply to --monte-carlo")
    if resume and store is None:
        raise LinerrError("--resume needs --store DIR (the study folder to complete)")
    if n_runs is not None:
        mc_seed = sc.analysis.seed if seed is None else seed
        with progress_bar("Monte Carlo") as callback:
            if scheduler is None and store is None and workers is None:
                mc: Any = monte_carlo(
                    traj, sensors, n_runs, seed=mc_seed, progress=callback, **common
                )
            else:
                from linerr.scaleout import monte_carlo as chunked_monte_carlo

                mc = chunked_monte_carlo(
                    traj,
                    sensors,
                    n_runs,
                    seed=mc_seed,
                    scheduler=scheduler,
                    workers=workers,
                    store=store,
                    resume=resume,
                    progress=callback,
                    **common,
                )
        data = mc.to_dict(units)
        _print_final(data["time_s"], data["std"], data["units"], f"{n_runs}-run sample sigma")
    else:
        # random terms (random walk) of a single run come from the scenario's seed; a given
        # alignment starts the run with every initial error at +1 sigma (as Scenario.simulate)
        if sc.alignment.mode == "given" and not only:
            common["initial"] = sc.alignment.init_tolerances()
        result = run_simulation(
            traj, sensors, rng=sc.analysis.seed if seed is None else seed, **common
        )
        data = result.to_dict(units)
        _print_final(data["time_s"], data["errors"], data["units"], "error")
    data["scenario"] = {"name": sc.name, "source": sc.source, "sha256": sc.sha256}
    data["alignment"] = sc.alignment.to_dict()
    if json_path is not None:
        write_json(json_path, data, field="--json")
        echo(f"written: {json_path}")


def _print_final(
    time_s: list[float], series: dict[str, list[float]], units: dict[str, str], what: str
) -> None:
    rows = [[name, f"{values[-1]:.6g}", units.get(name, "")] for name, values in series.items()]
    print_table(f"final {what} at t = {time_s[-1]:.0f} s", ["output", "value", "unit"], rows)


# ----------------------------------------------------------------------------------------- budget
