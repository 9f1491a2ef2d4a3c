"""Section: the scenario (profile figure, timeline, sensors with units, limits, options)."""

from __future__ import annotations

from typing import Any

import numpy as np

from linerr.report.context import Context, num_table, report_unit
from linerr.report.document import Figure, Section
from linerr.report.sections.common import esc

__all__ = ["scenario_section"]


def _sensor_rows(sensor_set: Any) -> list[tuple[Any, ...]]:
    from linerr.units import to_unit

    rows = []
    for s in sensor_set.sources:
        unit = s.sheet_unit or s.si_unit
        value = float(to_unit(s.tolerance, unit)) if unit else float(s.tolerance)
        rows.append((s.name, s.kind, value, unit, s.sign, s.ref or ""))
    return rows


def limit_rows(limits: Any) -> list[tuple[Any, ...]]:
    """One row per limit: output, rule, value, unit, floor, window (report units, min)."""
    from linerr.units import to_unit

    rows = []
    for lim in limits:
        unit = report_unit("horizontal_position" if lim.output == "cep" else lim.output)
        if lim.rate is not None:
            rule, value, vunit = (
                "max(rate x t, floor)",
                float(to_unit(lim.rate * 3600.0, unit)),
                f"{unit}/hr",
            )
        else:
            rule, value, vunit = "constant", float(to_unit(float(lim.max or 0.0), unit)), unit
        rows.append(
            (
                lim.output,
                rule,
                value,
                vunit,
                float(to_unit(lim.floor, unit)),
                lim.start / 60.0,
                lim.end / 60.0 if np.isfinite(lim.end) else None,
            )
        )
    return rows


def scenario_section(ctx: Context) -> Section:
    """The scenario: profile figure, timeline, sensors with units, limits, analysis options.

    Parameters
    ----------
    ctx : Context
        The report's shared state (scenario, trajectory, budget, caches, output folders).

    Returns
    -------
    Section
    """
    from linerr.profile import TIMELINE_COLUMNS, plot_profile, timeline_rows

    sc, tr = ctx.scenario, ctx.trajectory
    sec = Section("Scenario", "scenario")
    a = sc.analysis
    sec.add(
        f"Scenario <b>{esc(sc.name)}</b>: {esc(sc.description)} (source {esc(sc.source)}, "
        f"sha256 <code>{sc.sha256[:16]}</code>). Earth model <b>{esc(sc.earth_model)}</b>; "
        f"sensors sampled at {a.sensor_rate:g} Hz, navigation loop {a.nav_rate:g} Hz, outputs "
        f"{a.output_rate:g} Hz, mechanization <b>{esc(a.algorithm)}</b>, third-order baro-damped "
        f"vertical channel with time constant {a.vertical_time_constant:g} s; flight length "
        f"{tr.time[-1] / 60:.1f} min."
    )
    ctx.say("scenario: profile figure")
    fig = plot_profile(tr)
    png = ctx.save(fig, "profile", colors=32)
    sec.add(
        Figure(
            png,
            "Flight profile (truth trajectory): altitude, speed, attitude (roll unwrapped), load "
            "factor, body rates and ground track, with the segment timeline as its own strip.",
            label="fig:profile",
        )
    )
    rows = [tuple(str(c) for c in r) for r in timeline_rows(tr)]
    sec.add(num_table("timeline", "Mission timeline (thesis units)", TIMELINE_COLUMNS, rows))
    sec.add(
        num_table(
            "sensors",
            f"Sensor error sources of set '{ctx.sensor_set.name}' (tolerance in its data-sheet "
            "unit, small angles in urad or arcsec; deterministic runs use sign x tolerance, "
            "random draws use it as one sigma)",
            ("source", "kind", "tolerance", "unit", "sign", "reference"),
            _sensor_rows(ctx.sensor_set),
            label="tab:sensors",
        )
    )
    lrows = limit_rows(sc.limits)
    if lrows:
        sec.add(
            num_table(
                "limits",
                "Accuracy limits (the specification)",
                ("output", "rule", "value", "unit", "floor", "from [min]", "to [min]"),
                lrows,
                label="tab:limits",
            )
        )
    else:
        sec.add("The scenario sets no accuracy limits.")
    return sec
