"""Section: linear versus nonlinear agreement, computational error, and the flags where the
two branches disagree on a random term."""

from __future__ import annotations

from typing import Any

import numpy as np

from linerr.report.context import (
    OUT9,
    Context,
    linear_to_report,
    num_table,
    report_unit,
    sim_to_report,
)
from linerr.report.document import Section
from linerr.report.sections.common import (
    BUDGET_OUTPUTS,
    deterministic_selection,
    nrms,
    peak,
    term_groups,
)

__all__ = ["FLAG_SIGMAS", "consistency_rows", "validation_section"]

_NRMS_OUTPUTS = ("roll", "pitch", "yaw", "v_north", "v_east", "lat", "lon", "alt")

FLAG_SIGMAS = 4.0
"""A random term alone is flagged when its one nonlinear realisation ends more than this many
linear one-sigma away from the ideal-sensor run (a Gaussian exceeds 4 sigma with probability
6e-5 per output, so with ten outputs and a few noise groups a false flag has odds below 1 in 300);
a linear sigma of exactly 0 under a nonzero nonlinear error is always flagged."""

_RESOLUTION = 1e-9  # report units: below this a nonlinear difference is rounding, not error


def _nrms_rows(
    ctx: Context, ideal: dict[str, Any]
) -> tuple[list[tuple[Any, ...]], tuple[float, str, str]]:
    b = ctx.budget
    t = np.asarray(b.time)
    rows = []
    worst: tuple[float, str, str] = (0.0, "", "")
    groups = [g for g, k in term_groups(ctx.sensor_set) if k in ("constant", "lag")]
    sensors = sorted({g.split(".")[0] for g in groups})
    for g in [*groups, *sensors, "all"]:
        combined = g in sensors or g == "all"
        if combined:
            sel = deterministic_selection(ctx.sensor_set, None if g == "all" else g)
            sim = sim_to_report(ctx.simulate(f"det:{g}", only=sel))
        else:
            sim = sim_to_report(ctx.simulate(f"only:{g}", only=g))
        lin = linear_to_report(b.responses.combine(g))
        n = min(len(t), len(sim["roll"]))
        cells: list[Any] = [g]
        for o in _NRMS_OUTPUTS:
            v = nrms(sim[o][:n] - ideal[o][:n], lin[o][:n])
            cells.append(v)
            if v is not None and combined and v > worst[0]:
                worst = (v, g, o)
        rows.append(tuple(cells))
    return rows, worst


def consistency_rows(ctx: Context, ideal: dict[str, Any]) -> list[tuple[Any, ...]]:
    """Random terms (no deterministic response) whose nonlinear realisation leaves the linear
    envelope: ``(group, output, nonlinear - ideal at the end, linear sigma, ratio, flag)``.

    Parameters
    ----------
    ctx : Context
    ideal : dict
        The ideal-sensor run in report units.

    Returns
    -------
    list of tuple
        Every random term's every output at the last time (flagged or not).
    """
    b = ctx.budget
    rows: list[tuple[Any, ...]] = []
    for g, kind in term_groups(ctx.sensor_set):
        if kind in ("constant", "lag"):
            continue
        sim = sim_to_report(ctx.simulate(f"only:{g}", only=g))
        sig = linear_to_report(b.covariance.sigma(g))
        for o in BUDGET_OUTPUTS:
            n = min(len(sim[o]), len(ideal[o]))
            d = float(sim[o][n - 1] - ideal[o][n - 1])
            if o == "horizontal_position":
                continue  # a radial distance of two runs is not their difference
            s = float(sig[o][-1])
            ratio = abs(d) / s if s > 0 else (None if abs(d) <= _RESOLUTION else np.inf)
            if ratio is None:
                verdict = "both zero"
            elif s == 0.0:
                verdict = "FLAG: the linear model gives exactly 0"
            elif ratio > FLAG_SIGMAS:
                verdict = f"FLAG: beyond {FLAG_SIGMAS:g} sigma"
            else:
                verdict = f"within {FLAG_SIGMAS:g} sigma"
            rows.append(
                (
                    g,
                    o,
                    report_unit(o),
                    d,
                    s,
                    None if ratio is None or not np.isfinite(ratio) else ratio,
                    verdict,
                )
            )
    return rows


def _computational(ctx: Context, ideal: dict[str, Any]) -> Any:
    exact = sim_to_report(ctx.simulate("ideal:exact", sensor_set=None, algorithm="exact"))
    alg = ctx.scenario.analysis.algorithm
    rows = [
        (o, report_unit(o), peak(ideal[o]), peak(exact[o])) for o in (*OUT9, "horizontal_position")
    ]
    return num_table(
        "computational_error",
        f"Computational error: largest |error| with ideal sensors, mechanization '{alg}' and "
        "'exact'",
        ("output", "unit", alg, "exact"),
        rows,
    )


def validation_section(ctx: Context) -> Section:
    """Linear versus nonlinear agreement per term group, the random terms' consistency check and
    the computational error.

    Parameters
    ----------
    ctx : Context

    Returns
    -------
    Section
    """
    sec = Section("Validation: linear model against the nonlinear simulator", "validation")
    ideal = sim_to_report(ctx.simulate("ideal", sensor_set=None))
    rows, worst = _nrms_rows(ctx, ideal)
    sec.add(
        "Normalised RMS difference over the flight, NRMS = rms(sim - ideal - lin) / "
        "rms(sim - ideal), in percent: sim is the nonlinear run with the group alone at tolerance "
        "(per sensor and 'all': every constant term at tolerance, random terms off), ideal the "
        "ideal-sensor run and lin the linear model. Terms whose effect is below the computational "
        "error (for example accelerometer nonlinearity in the attitude errors) show large NRMS "
        "without any model error."
    )
    sec.add(
        num_table(
            "validation_nrms",
            "Linear vs nonlinear NRMS difference [%]",
            ("term group", *_NRMS_OUTPUTS),
            rows,
            label="tab:nrms",
        )
    )
    ctx.data["validation"] = {
        "nrms_worst_combined": {"percent": worst[0], "case": worst[1], "output": worst[2]}
    }
    crows = consistency_rows(ctx, ideal)
    flagged = [r for r in crows if str(r[-1]).startswith("FLAG")]
    ctx.data["validation"]["consistency_flags"] = [
        {"group": r[0], "output": r[1], "nonlinear": r[3], "sigma": r[4], "verdict": r[6]}
        for r in flagged
    ]
    if crows:
        sec.add(
            f"Random terms have no deterministic response; their one nonlinear realisation (fixed "
            f"seed, ideal-sensor run subtracted) is compared with the linear one-sigma at the last "
            f"time. Tolerance: {FLAG_SIGMAS:g} sigma (a Gaussian is beyond it with probability "
            f"6e-5); a linear sigma of exactly 0 under a nonzero nonlinear error is flagged. "
            + (
                f"<b class='fail'>{len(flagged)} flagged</b>: the two branches do not model these "
                "terms alike."
                if flagged
                else "<span class='pass'>None flagged.</span>"
            )
        )
        sec.add(
            num_table(
                "validation_random_terms",
                "Random terms alone: nonlinear realisation against the linear one-sigma at the end",
                (
                    "term group",
                    "output",
                    "unit",
                    "nonlinear - ideal",
                    "linear sigma",
                    "ratio",
                    "verdict",
                ),
                crows,
                label="tab:random-terms",
            )
        )
    ctx.say("validation: computational error (scenario and exact algorithms)")
    sec.add(_computational(ctx, ideal))
    return sec
