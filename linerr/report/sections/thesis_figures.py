"""Section: the thesis's per-term figures, regenerated (each term alone, on its own scale)."""

from __future__ import annotations

import numpy as np

from linerr.report.context import Context, linear_to_report, sim_to_report
from linerr.report.document import Figure, Section
from linerr.report.figures import Series, plot_error_grid
from linerr.report.sections.common import (
    ALL,
    IDEAL,
    LIN,
    NONLIN,
    SIGMA,
    deterministic_selection,
    group_title,
    sensor_title,
    term_groups,
    unit_map,
)

__all__ = ["term_series", "thesis_figures_section"]


def term_series(ctx: Context, group: str, kind: str) -> list[Series]:
    """The lines of one term's figure: the term alone (nonlinear; linear response, or the
    linear one-sigma envelope of a random term), then the references drawn off-scale: all
    constant terms of its sensor and ideal sensors.

    Parameters
    ----------
    ctx : Context
    group : str
        Term group (``gyro.bias``).
    kind : str
        The group's source kind (``constant``, ``lag``, ``white_noise``, ...).

    Returns
    -------
    list of Series
    """
    b = ctx.budget
    t = np.asarray(b.time)
    sensor = group.split(".")[0]
    title = group_title(group)
    alone = ctx.simulate(f"only:{group}", only=group)
    ts = np.asarray(alone.time_s)
    series = [Series(f"{title} alone (nonlinear)", sim_to_report(alone), ts, NONLIN)]
    if kind in ("constant", "lag"):
        lin = linear_to_report(b.responses.combine(group))
        series.append(Series(f"{title} alone (linear model)", lin, t, LIN))
    else:
        sig = linear_to_report(b.covariance.sigma(group))
        series.insert(0, Series(f"{title}, linear one-sigma envelope", sig, t, SIGMA, band=True))
    det = deterministic_selection(ctx.sensor_set, sensor)
    if det:
        allr = ctx.simulate(f"det:{sensor}", only=det)
        series.append(
            Series(
                f"all constant {sensor_title(sensor)} terms (nonlinear, off-scale reference)",
                sim_to_report(allr),
                ts,
                ALL,
                reference=True,
            )
        )
    ideal = ctx.simulate("ideal", sensor_set=None)
    series.append(
        Series(
            "ideal sensors: computational error (reference)",
            sim_to_report(ideal),
            ts,
            IDEAL,
            reference=True,
        )
    )
    return series


def _term_figure(ctx: Context, group: str, kind: str) -> Figure:
    ctx.say(f"thesis figures: {group}")
    series = term_series(ctx, group, kind)
    name = "term_" + group.replace(".", "_")
    sensor = group.split(".")[0]
    png = ctx.render(
        plot_error_grid,
        name,
        series,
        unit_map(),
        title=f"{group_title(group).capitalize()}: navigation errors",
        segments=ctx.trajectory.segments,
    )
    ctx.keep(name, series)
    return Figure(
        png,
        f"{group_title(group).capitalize()} alone, on its own scale; all constant "
        f"{sensor_title(sensor)} terms and ideal sensors are drawn as references without "
        "setting the scale (their peak is printed in each panel when they leave it).",
        label=f"fig:{name}",
    )


def thesis_figures_section(ctx: Context) -> Section:
    """One figure per term group of the sensor set: the term alone against its linear model.

    Parameters
    ----------
    ctx : Context
        The report's shared state (scenario, trajectory, budget, caches, output folders).

    Returns
    -------
    Section
    """
    sec = Section("The thesis's figures, regenerated", "thesis-figures")
    sec.add(
        "Each figure switches one sensor term on alone (every axis of that term at its tolerance "
        "and sign). Solid lines are the nonlinear simulator (navigation minus truth, so they "
        "include the algorithm's own computational error); dashed lines are the linear error "
        "model's deterministic response (which excludes it). Random terms are shown as one "
        "realisation (fixed seed) against the linear one-sigma envelope. Each panel is scaled to "
        "the term itself; the thesis's comparison curves (all constant terms of the sensor, "
        "ideal sensors) are drawn thin as references and do not set the scale. Latitude and "
        "longitude errors are ground distances (nmi); shaded bands mark the maneuvers."
    )
    for group, kind in term_groups(ctx.sensor_set):
        sec.add(_term_figure(ctx, group, kind))
    return sec
