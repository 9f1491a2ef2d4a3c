"""Conclusions computed from the numbers: dominant terms, spec compliance and margins.

Nothing here is canned: every sentence is assembled from the budget, the runs and the limits
of the scenario, so a different scenario gives different conclusions.
"""

from __future__ import annotations

import html
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from linerr.report.context import Context, linear_to_report, num_table, sim_to_report
from linerr.report.document import Section

__all__ = ["LimitCheck", "check_limits", "conclusions_section"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class LimitCheck:
    """One limit checked on one error history.

    Attributes
    ----------
    output : str
    worst_ratio : float
        Largest ``|error| / bound`` in the limit's window (<= 1 meets).
    worst_time_s : float
        Where it occurs, s.
    first_violation_s : float or None
        First instant with ``|error| > bound``, s.
    """

    output: str
    worst_ratio: float
    worst_time_s: float
    first_violation_s: float | None

    @property
    def meets(self) -> bool:
        """Whether the error stays within the bound."""
        return self.worst_ratio <= 1.0


def check_limits(
    time_s: FloatArray, errors_si: Mapping[str, FloatArray], limits: Sequence[Any]
) -> list[LimitCheck]:
    """Check SI error histories (``v_north``, ``v_east``, ``horizontal_position``, ...) against
    scenario limits; limits on outputs not given (``cep``) are skipped.

    Parameters
    ----------
    time_s : ndarray, shape (n,)
        Instants, s.
    errors_si : mapping of str to ndarray
        Output -> SI error history.
    limits : sequence of Limit

    Returns
    -------
    list of LimitCheck
        One per limit checked.
    """
    out = []
    t = np.asarray(time_s, dtype=float)
    for lim in limits:
        if lim.output not in errors_si:
            continue
        e = np.abs(np.asarray(errors_si[lim.output], dtype=float))[: len(t)]
        tt = t[: len(e)]
        win = (tt >= lim.start) & (tt <= lim.end)
        if not np.any(win):
            continue
        bound = np.array([lim.bound(float(x)) for x in tt[win]])
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = np.where(bound > 0, e[win] / bound, np.inf)
        k = int(np.argmax(ratio))
        bad = np.flatnonzero(ratio > 1.0)
        out.append(
            LimitCheck(
                lim.output,
                float(ratio[k]),
                float(tt[win][k]),
                None if bad.size == 0 else float(tt[win][bad[0]]),
            )
        )
    return out


def _si_from_report(rep: Mapping[str, FloatArray]) -> dict[str, FloatArray]:
    from linerr.units import from_unit

    return {
        o: np.asarray(from_unit(np.asarray(rep[o]), u), dtype=float)
        for o, u in (("v_north", "ft/s"), ("v_east", "ft/s"), ("horizontal_position", "nmi"))
    }


def _verdict(checks: Sequence[LimitCheck]) -> str:
    if not checks:
        return "no limit applies"
    worst = max(checks, key=lambda c: c.worst_ratio)
    if worst.meets:
        return (
            f"within every limit; the tightest is {worst.output} at "
            f"{worst.worst_time_s / 60:.1f} min, within by {100 * (1 - worst.worst_ratio):.0f} %"
        )
    fails = [c for c in checks if not c.meets]
    parts = [
        f"{c.output} exceeds by {100 * (c.worst_ratio - 1):.0f} % (peak {c.worst_ratio:.2f} x the "
        f"limit at {c.worst_time_s / 60:.1f} min, first exceeded at "
        f"{(c.first_violation_s or 0) / 60:.1f} min)"
        for c in fails
    ]
    return "; ".join(parts)


def _dominant(ctx: Context, items: list[str]) -> list[tuple[Any, ...]]:
    t_end = float(ctx.budget.time[-1])
    shares = ctx.data.get("budget_shares_percent", {}).get("shares", {})
    rows = []
    for o, groups in shares.items():
        if not groups:
            continue
        ranked = sorted(groups.items(), key=lambda kv: -kv[1][-1])
        top, second = ranked[0], ranked[1] if len(ranked) > 1 else (None, [0.0])
        rows.append((o, top[0], top[1][-1], second[0] or "", second[1][-1]))
        items.append(
            f"<b>{html.escape(o)}</b>: dominated by <b>{html.escape(top[0])}</b> "
            f"({top[1][-1]:.0f} % of the variance at {t_end / 60:.0f} min)"
            + (f", then {html.escape(second[0])} ({second[1][-1]:.0f} %)" if second[0] else "")
            + "."
        )
    return rows


def spec_cases(ctx: Context) -> list[tuple[str, str, list[LimitCheck]]]:
    """The deterministic and one-sigma cases checked against the limits: ``(label, key,
    checks)``; one case per sensor present, so a new sensor appears without a change."""
    from linerr.report.sections.common import deterministic_selection

    b = ctx.budget
    t = np.asarray(b.time)
    limits = ctx.scenario.limits
    allr = ctx.simulate("det:all", only=deterministic_selection(ctx.sensor_set))
    cases = [
        (
            "all constant terms at tolerance, nonlinear",
            "all_nonlinear",
            check_limits(np.asarray(allr.time_s), _si_from_report(sim_to_report(allr)), limits),
        )
    ]
    for case, label in (
        ("all", "all errors at tolerance, linear"),
        ("all_halved", "every term halved, linear"),
    ):
        cases.append(
            (label, case, check_limits(t, _si_from_report(linear_to_report(b.case(case))), limits))
        )
    sig = linear_to_report(b.covariance.sigma())
    cases.append(
        (
            "one sigma (covariance; radial RMS for the horizontal limit: a size, not a reading of "
            "the spec, whose statistical reading is in the summary)",
            "sigma",
            check_limits(t, _si_from_report(sig), limits),
        )
    )
    sensors = sorted({n.split(".")[0] for n in b.responses.names if not n.startswith("init.")})
    for sel in sensors:
        h = linear_to_report(b.case(sel))
        cases.append(
            (f"all {sel} errors alone, linear", sel, check_limits(t, _si_from_report(h), limits))
        )
    return cases


def _spec(ctx: Context, items: list[str]) -> list[tuple[Any, ...]]:
    rows = []
    for label, key, checks in spec_cases(ctx):
        items.append(f"Spec, {html.escape(label)}: {html.escape(_verdict(checks))}.")
        for c in checks:
            rows.append(
                (
                    label,
                    c.output,
                    c.worst_ratio,
                    c.worst_time_s / 60.0,
                    "within" if c.meets else "exceeds",
                )
            )
        ctx.data.setdefault("conclusions", {})[key] = [c.__dict__ for c in checks]
    return rows


def _sensor_ratio(ctx: Context, items: list[str]) -> None:
    cov = ctx.budget.covariance
    t_end = float(ctx.budget.time[-1])
    sensors = sorted({n.split(".")[0] for n in cov.names if not n.startswith("init.")})
    if len(sensors) < 2:
        return
    h = {s: float(cov.sigma(s)["horizontal_position"][-1]) for s in sensors}
    ranked = sorted(h.items(), key=lambda kv: -kv[1])
    text = ", ".join(f"{s} {v / 1852.0:.3g} nmi" for s, v in ranked)
    items.append(
        f"Horizontal position error (radial one sigma at {t_end / 60:.0f} min) by sensor: {text}: "
        f"the {html.escape(ranked[0][0])} terms matter most."
    )


def _checks(ctx: Context, items: list[str]) -> None:
    val = ctx.data.get("validation", {}).get("nrms_worst_combined")
    if val and val.get("case"):
        items.append(
            f"The linear model reproduces the nonlinear simulator's sensor-induced errors within "
            f"{val['percent']:.1f} % NRMS for the combined cases (worst: "
            f"{html.escape(val['case'])}, {html.escape(val['output'])}; {{ref:tab:nrms}})."
        )
    mc = ctx.data.get("validation", {}).get("monte_carlo")
    if mc:
        items.append(
            f"Monte Carlo ({mc['n_runs']} nonlinear runs): {mc['inside']} of {mc['tested']} sample "
            "standard deviations at the last time lie inside the 95 % chi-square band around the "
            "covariance's one sigma ({ref:tab:mc})."
        )
    flags = ctx.data.get("validation", {}).get("consistency_flags")
    if flags:
        names = sorted({f["group"] for f in flags})
        items.append(
            "The two branches disagree on "
            + ", ".join(html.escape(n) for n in names)
            + " ({ref:tab:random-terms}): read their budget lines with care."
        )


def conclusions_section(ctx: Context) -> Section:
    """Conclusions from the numbers of the other sections.

    Parameters
    ----------
    ctx : Context
        The report's shared state (scenario, trajectory, budget, caches, output folders).

    Returns
    -------
    Section
    """
    sec = Section("Conclusions", "conclusions")
    items: list[str] = []
    dom_rows = _dominant(ctx, items)
    spec_rows = _spec(ctx, items)
    _sensor_ratio(ctx, items)
    _checks(ctx, items)
    items.append(
        "The tolerances to buy, their cost and their verification are in {ref:sec:summary}."
    )
    sec.add("<ul>" + "".join(f"<li>{i}</li>" for i in items) + "</ul>")
    t_end = float(ctx.budget.time[-1])
    if dom_rows:
        sec.add(
            num_table(
                "dominant_terms",
                f"Dominant term groups at {t_end / 60:.0f} min (share of the variance, %)",
                ("output", "largest", "share [%]", "second", "share [%]"),
                dom_rows,
            )
        )
    if spec_rows:
        sec.add(
            num_table(
                "spec_compliance",
                "Spec compliance of fixed cases: worst |error| / limit over the flight "
                "(<= 1: within)",
                ("case", "output", "worst ratio", "at [min]", "verdict"),
                spec_rows,
            )
        )
    return sec
