"""Section: the thesis's one-Schuler-period (84 min) runs, and its two gyro types compared."""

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
from linerr.report.document import Figure, Section
from linerr.report.figures import Series, plot_error_grid
from linerr.report.sections.common import (
    IDEAL,
    NONLIN,
    SCHULER_PERIOD_S,
    deterministic_selection,
    esc,
    limit_bounds,
    peak,
    sensor_title,
    unit_map,
)

__all__ = ["gyro_types_section", "schuler_section"]


def _schuler_series(ctx: Context, tr84: Any, b84: Any) -> list[Series]:
    series = []
    palette = ("#1f4e79", "#2a9d8f", "#8f5a1f", "#6a3d9a")
    sensors = sorted({g.split(".")[0] for g in deterministic_selection(ctx.sensor_set)})
    for sensor, color in zip(sensors, palette, strict=False):
        label = f"all constant {sensor_title(sensor)} terms"
        r = ctx.simulate(
            f"84:{sensor}", trajectory=tr84, only=deterministic_selection(ctx.sensor_set, sensor)
        )
        series.append(
            Series(
                f"{label} (nonlinear)",
                sim_to_report(r),
                np.asarray(r.time_s),
                {"color": color, "lw": 1.7},
            )
        )
        series.append(
            Series(
                f"{label} (linear)",
                linear_to_report(b84.responses.combine(sensor)),
                np.asarray(b84.time),
                {"color": color, "lw": 1.3, "ls": "--"},
            )
        )
    ideal = ctx.simulate("84:ideal", trajectory=tr84, sensor_set=None)
    series.append(
        Series(
            "ideal sensors", sim_to_report(ideal), np.asarray(ideal.time_s), IDEAL, reference=True
        )
    )
    return series


def _schuler_rows(ctx: Context) -> list[tuple[Any, ...]]:
    """Peaks and finals of the 84-min runs, one block of rows per sensor."""
    rows: list[tuple[Any, ...]] = []
    summary: dict[str, Any] = {}
    for key, res in ctx.cache.items():
        if not (isinstance(key, str) and key.startswith("84:")) or key == "84:ideal":
            continue
        sensor = key[3:]
        h = sim_to_report(res)
        k = int(np.nanargmax(np.abs(h["v_north"])))
        name = f"constant {sensor_title(sensor)} terms"
        vals = {
            "peak north velocity error": (float(h["v_north"][k]), "ft/s"),
            "time of that peak": (float(res.time_s[k] / 60.0), "min"),
            "largest east velocity error": (float(np.nanmax(np.abs(h["v_east"]))), "ft/s"),
            "latitude error at 84 min": (float(h["lat"][-1]), "nmi"),
            "longitude error at 84 min": (float(h["lon"][-1]), "nmi"),
            "horizontal error at 84 min": (float(h["horizontal_position"][-1]), "nmi"),
        }
        summary[sensor] = {q: v for q, (v, _) in vals.items()}
        rows += [(f"{name}: {q}", v, u) for q, (v, u) in vals.items()]
    ctx.data["schuler"] = summary
    return rows


def schuler_section(ctx: Context) -> Section:
    """All constant terms of each sensor over one Schuler period (84 min), linear and nonlinear.

    Parameters
    ----------
    ctx : Context

    Returns
    -------
    Section
    """
    sec = Section("One Schuler period (84 min)", "schuler")
    if not ctx.schuler:
        sec.add("The one-Schuler-period (84 min) runs were skipped for this report.")
        return sec
    ctx.say("schuler: 84-min trajectory and linear model")
    tr84 = ctx.scenario.trajectory(duration=SCHULER_PERIOD_S)
    b84 = ctx.scenario.budget(trajectory=tr84)
    ctx.cache["budget84"] = b84
    ctx.say("schuler: nonlinear runs")
    series = _schuler_series(ctx, tr84, b84)
    outs = ("yaw", "v_north", "v_east", "lat", "lon", "horizontal_position")
    png = ctx.render(
        plot_error_grid,
        "schuler_84min",
        series,
        unit_map(),
        title="Constant terms of each sensor over one Schuler period (84 min)",
        segments=tr84.segments,
        outputs=outs,
        bounds=limit_bounds(ctx.scenario.limits, np.asarray(b84.time)),
    )
    ctx.keep("schuler_84min", series)
    sec.add(
        Figure(
            png,
            "Every constant term of each sensor at tolerance, 84 min (the mission extended by "
            "straight and level flight); linear dashed, nonlinear solid, spec limits dotted red.",
            label="fig:schuler",
        )
    )
    sec.add(
        num_table(
            "schuler_summary",
            "One Schuler period (84 min), nonlinear runs (the thesis read about -4 ft/s near "
            "1 hr for the gyros and 'meets spec' for the accelerometers)",
            ("quantity", "value", "unit"),
            _schuler_rows(ctx),
        )
    )
    return sec


def gyro_types_section(ctx: Context) -> Section:
    """The thesis's ring-laser gyro against its two-degree-of-freedom gyro (all gyro errors).

    Parameters
    ----------
    ctx : Context

    Returns
    -------
    Section
    """
    from linerr.sensors import load_sensor_set

    sec = Section("Ring-laser versus two-degree-of-freedom gyro", "gyro-types")
    ctx.say("gyro types: laser versus two-degree-of-freedom gyro")
    tdof = load_sensor_set("thesis-2dof")
    r2 = ctx.simulate("2dof:gyro", sensor_set=tdof, only="gyro")
    rl = ctx.simulate("only:gyro", only="gyro")  # with the random terms, like the 2-DOF run
    ideal = ctx.simulate("ideal", sensor_set=None)
    series = [
        Series(
            f"set '{esc(ctx.sensor_set.name)}', all gyro errors",
            sim_to_report(rl),
            np.asarray(rl.time_s),
            NONLIN,
        ),
        Series(
            "two-degree-of-freedom gyro, all gyro errors",
            sim_to_report(r2),
            np.asarray(r2.time_s),
            {"color": "#c1121f", "lw": 1.6},
        ),
        Series(
            "ideal sensors", sim_to_report(ideal), np.asarray(ideal.time_s), IDEAL, reference=True
        ),
    ]
    png = ctx.render(
        plot_error_grid,
        "laser_vs_2dof",
        series,
        unit_map(),
        title="Scenario gyro versus two-degree-of-freedom gyro (all gyro errors, nonlinear)",
        segments=ctx.trajectory.segments,
    )
    ctx.keep("laser_vs_2dof", series)
    sec.add(
        Figure(
            png,
            "All gyro errors of the scenario's gyro and of the thesis's two-degree-of-freedom gyro "
            "(Table III, with its g- and rate-dependent terms).",
            label="fig:gyro-types",
        )
    )
    a, c = sim_to_report(rl), sim_to_report(r2)
    rows = [(o, report_unit(o), peak(a[o]), peak(c[o])) for o in (*OUT9, "horizontal_position")]
    sec.add(
        num_table(
            "laser_vs_2dof",
            "Largest absolute error over the flight, all gyro errors (nonlinear)",
            ("output", "unit", "scenario gyro", "two-DOF gyro"),
            rows,
        )
    )
    return sec
