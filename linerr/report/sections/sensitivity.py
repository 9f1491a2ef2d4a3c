"""Section: the thesis's Tables IV and V (percent change when a term is halved), linear and
nonlinear side by side."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from linerr.report.context import Context, num_table, sim_to_report
from linerr.report.document import Section
from linerr.report.sections.common import BUDGET_OUTPUTS, deterministic_selection

__all__ = ["sensitivity_section"]

#: Table IV as printed in the thesis (percent reduction, OCR-repaired).
_THESIS_IV = {
    "lon": (12.3, 41.3, 43.2, 0.0, 40.5),
    "lat": (56.4, 5.5, 4.5, 0.0, 24.5),
    "v_north": (51.1, 7.4, 7.4, 0.0, None),
    "v_east": (10.5, 42.0, 36.8, 0.0, None),
    "alt": (0.0, 0.0, 0.0, 0.0, 0.0),
    "v_up": (0.0, 0.0, 0.0, 0.0, 0.0),
}


def _nonlinear_sensitivity(
    ctx: Context, baseline: str, columns: Sequence[str]
) -> dict[str, dict[str, float | None]]:
    """Percent change of each output at the last time when each column is halved, from the
    nonlinear simulator (sensor-induced error: run minus the ideal-sensor run)."""
    ideal = sim_to_report(ctx.simulate("ideal", sensor_set=None))
    det = deterministic_selection(ctx.sensor_set, baseline)
    base_r = sim_to_report(ctx.simulate(f"det:{baseline}", only=det))
    base = {o: base_r[o][-1] - ideal[o][-1] for o in BUDGET_OUTPUTS}
    out: dict[str, dict[str, float | None]] = {}
    for c in columns:
        if c != baseline and not any(g == c or g.startswith(c + ".") for g in det):
            out[c] = dict.fromkeys(BUDGET_OUTPUTS)  # a random term: no deterministic run
            continue
        r = sim_to_report(ctx.simulate(f"half:{baseline}:{c}", only=det, scale={c: 0.5}))
        col: dict[str, float | None] = {}
        for o in BUDGET_OUTPUTS:
            y = r[o][-1] - ideal[o][-1]
            col[o] = None if base[o] == 0 else float(100.0 * (y - base[o]) / base[o])
        out[c] = col
    return out


def _table(ctx: Context, key: str, label: str, st: Any) -> Any:
    t_end = float(ctx.budget.time[-1])
    cols = list(st.columns)
    nl = _nonlinear_sensitivity(ctx, st.baseline, cols)
    header = ["output"]
    for c in cols:
        short = "all" if c == st.baseline else c.split(".", 1)[1]
        header += [f"{short} lin [%]", f"{short} sim [%]"]
    rows = []
    for i, o in enumerate(st.outputs):
        cells: list[Any] = [o]
        for j, c in enumerate(cols):
            p = float(st.percent[i, j])
            cells += [p if np.isfinite(p) else None, nl[c].get(o, None)]
        rows.append(tuple(cells))
    ctx.data["sensitivity"][key] = {"linear": st.to_dict(), "nonlinear": nl}
    return num_table(
        key,
        f"{label}, at {t_end / 60:.0f} min: linear model (lin) and nonlinear simulator (sim)",
        header,
        rows,
        label=f"tab:{key}",
    )


def sensitivity_section(ctx: Context) -> Section:
    """Tables IV and V from the linear model and from the nonlinear simulator, side by side.

    Parameters
    ----------
    ctx : Context

    Returns
    -------
    Section
    """
    sec = Section("Sensitivity: Tables IV and V", "sensitivity")
    tables = ctx.budget.thesis_tables()
    t_end = float(ctx.budget.time[-1])
    sec.add(
        f"Percent change of each error at t = {t_end / 60:.0f} min when one term group is halved "
        "(all other terms of the same sensor at tolerance); the last column halves every term of "
        "the sensor (-50 % by linearity). 'lin' is the linear model (no rerun: by superposition); "
        "'sim' is the nonlinear simulator, one run per column, with the ideal-sensor run "
        "subtracted so that only the sensor-induced error is compared; the baseline is every "
        "constant term of the sensor (noise terms have no deterministic response, so their 'lin' "
        "entry is 0 and their 'sim' entry n/a; their one-sigma share is in the error budget, "
        "{ref:sec:budget}). Negative = the error shrinks. Where a baseline error is near zero "
        "the percentage is large and meaningless (the thesis's -1000 % in Table V is such a "
        "case)."
    )
    ctx.data["sensitivity"] = {}
    for key, label in (
        ("table_iv_gyro", "Table IV (gyro terms halved)"),
        ("table_v_accel", "Table V (accelerometer terms halved)"),
    ):
        if key not in tables:
            sec.add(f"{label}: the sensor set has no such terms.")
            continue
        ctx.say(f"sensitivity: {label}, nonlinear runs")
        sec.add(_table(ctx, key, label, tables[key]))
    if "table_iv_gyro" in tables and abs(t_end - 1800.0) < 1.0:
        sec.add(
            num_table(
                "thesis_table_iv",
                "Table IV as printed in the thesis (percent reduction, OCR-repaired; the 'All' "
                "column is partly illegible), for comparison with {ref:tab:table_iv_gyro} with its "
                "signs reversed",
                ("output", "bias", "misalignment", "scale factor", "random walk", "all"),
                [(o, *v) for o, v in _THESIS_IV.items()],
            )
        )
    return sec
