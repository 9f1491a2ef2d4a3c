"""Section: the thesis's per-term figures, regenerated (each term alone, on its own scale)."""

from __future__ import annotations

from typing import Any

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

__all__ = [
    "REFERENCE_TITLES",
    "reference_term_groups",
    "reference_term_series",
    "term_series",
    "thesis_figures_section",
]


def _alone_series(ctx: Context, group: str, kind: str, title: str, alone: Any) -> list[Series]:
    """The term alone: its nonlinear run, then its linear response (a deterministic term), or
    first the linear one-sigma envelope (a random term)."""
    b = ctx.budget
    t = np.asarray(b.time)
    ts = np.asarray(alone.time_s)
    series = [Series(f"{title} alone (nonlinear)", sim_to_report(alone), ts, NONLIN)]
    if kind in ("constant", "lag"):
        lin = linear_to_report(b.responses.combine(group))
        series.append(Series(f"{title} alone (linear model)", lin, t, LIN))
    else:
        sig = linear_to_report(b.covariance.sigma(group))
        series.insert(0, Series(f"{title}, linear one-sigma envelope", sig, t, SIGMA, band=True))
    return series


def _ideal_reference(ctx: Context, ts: Any) -> Series:
    """Ideal sensors: the algorithm's computational error, drawn as an off-scale reference."""
    ideal = ctx.simulate("ideal", sensor_set=None)
    return Series(
        "ideal sensors: computational error (reference)",
        sim_to_report(ideal),
        ts,
        IDEAL,
        reference=True,
    )


def _grid_figure(
    ctx: Context, group: str, series: list[Series], title: str, caption: str
) -> Figure:
    """Render one term's nine-panel figure (``term_<group>``) and keep its histories."""
    name = "term_" + group.replace(".", "_")
    png = ctx.render(
        plot_error_grid,
        name,
        series,
        unit_map(),
        title=f"{title.capitalize()}: navigation errors",
        segments=ctx.trajectory.segments,
    )
    ctx.keep(name, series)
    return Figure(png, caption, label=f"fig:{name}")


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
    sensor = group.split(".")[0]
    title = group_title(group)
    alone = ctx.simulate(f"only:{group}", only=group)
    series = _alone_series(ctx, group, kind, title, alone)
    ts = np.asarray(alone.time_s)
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
    series.append(_ideal_reference(ctx, ts))
    return series


def reference_term_groups(ctx: Context) -> list[tuple[str, str]]:
    """``(group, kind)`` of the scenario's reference errors: its ``[baro]`` terms (constant,
    lag) and its ``[gravity]`` disturbance (Gauss-Markov), in source order.

    Parameters
    ----------
    ctx : Context

    Returns
    -------
    list of (str, str)
    """
    from linerr.baro import BARO_KINDS

    out: list[tuple[str, str]] = []
    baro = ctx.scenario.baro()
    for name in () if baro is None else baro.tolerances:
        out.append((name.rsplit(".", 1)[0], BARO_KINDS[name]))
    gravity = ctx.scenario.gravity()
    for name in () if gravity is None else gravity.active_sources:
        group = name.rsplit(".", 1)[0]
        if all(group != g for g, _ in out):
            out.append((group, "gauss_markov"))
    return out


def reference_term_series(ctx: Context, group: str, kind: str) -> list[Series]:
    """The lines of a baro or gravity term's figure: the term alone with ideal inertial sensors
    (nonlinear; its linear response, or the linear one-sigma envelope of the gravity
    disturbance with one realisation), and ideal sensors as the reference.

    Parameters
    ----------
    ctx : Context
    group : str
        ``baro.bias``, ``baro.scale_factor``, ``baro.lag``, ``gravity.anomaly`` or
        ``gravity.deflection``.
    kind : str
        ``constant``, ``lag`` or ``gauss_markov``.

    Returns
    -------
    list of Series
    """
    from dataclasses import replace

    title = REFERENCE_TITLES[group]
    if group.startswith("baro."):
        baro = ctx.scenario.baro()
        alone = ctx.simulate(
            f"only:{group}", sensor_set=None, baro=baro.subset([f"{group}.alt"], 1.0)
        )
    else:
        g = ctx.scenario.gravity()
        g = replace(g, deflection=0.0) if group == "gravity.anomaly" else replace(g, anomaly=0.0)
        alone = ctx.simulate(f"only:{group}", sensor_set=None, gravity=g)
    series = _alone_series(ctx, group, kind, title, alone)
    ts = np.asarray(alone.time_s)
    series.append(_ideal_reference(ctx, ts))
    return series


REFERENCE_TITLES = {
    "baro.bias": "baro altimeter bias",
    "baro.scale_factor": "baro altimeter scale factor",
    "baro.lag": "baro altimeter lag",
    "gravity.anomaly": "gravity anomaly",
    "gravity.deflection": "deflection of the vertical",
}
"""Human names of the reference-error groups (figure titles and legends)."""


def _reference_figure(ctx: Context, group: str, kind: str) -> Figure:
    ctx.say(f"thesis figures: {group}")
    title = REFERENCE_TITLES[group]
    random = (
        " The disturbance is random: one realisation (fixed seed) against the linear one-sigma "
        "envelope."
        if kind == "gauss_markov"
        else ""
    )
    return _grid_figure(
        ctx,
        group,
        reference_term_series(ctx, group, kind),
        title,
        f"{title.capitalize()} alone, with ideal inertial sensors, on its own scale; ideal "
        "sensors are drawn as the reference without setting the scale." + random,
    )


def _term_figure(ctx: Context, group: str, kind: str) -> Figure:
    ctx.say(f"thesis figures: {group}")
    sensor = group.split(".")[0]
    return _grid_figure(
        ctx,
        group,
        term_series(ctx, group, kind),
        group_title(group),
        f"{group_title(group).capitalize()} alone, on its own scale; all constant "
        f"{sensor_title(sensor)} terms and ideal sensors are drawn as references without "
        "setting the scale (their peak is printed in each panel when they leave it).",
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
        "and sign), and after them each term of the scenario's baro reference and gravity "
        "disturbance, with ideal inertial sensors; the navigator starts as the scenario says "
        "(after its alignment, if it has one), in both branches. Solid lines are the nonlinear "
        "simulator (navigation minus truth, so they include the algorithm's own computational "
        "error); dashed lines are the linear error "
        "model's deterministic response (which excludes it). Random terms are shown as one "
        "realisation (fixed seed) against the linear one-sigma envelope. Each panel is scaled to "
        "the term itself; the thesis's comparison curves (all constant terms of the sensor, "
        "ideal sensors) are drawn thin as references and do not set the scale. Latitude and "
        "longitude errors are ground distances (nmi); shaded bands mark the maneuvers."
    )
    for group, kind in term_groups(ctx.sensor_set):
        sec.add(_term_figure(ctx, group, kind))
    for group, kind in reference_term_groups(ctx):
        sec.add(_reference_figure(ctx, group, kind))
    return sec
