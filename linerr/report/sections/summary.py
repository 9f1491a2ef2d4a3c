"""Section: the decision, first on the page. Does the nominal set meet the spec under each
reading, what must be bought instead, at what cost, how well it is verified, and which terms
drive each limit; every line links to its evidence below."""

from __future__ import annotations

from typing import Any

from linerr.report.context import Context, num_table
from linerr.report.document import Section
from linerr.report.sections.alignment import summary_line
from linerr.report.sections.allocation import allocation_rows, run_allocation
from linerr.report.sections.common import esc, margin_words
from linerr.report.sections.readings import (
    READING_TITLES,
    LimitVerdict,
    contributors,
    reading_verdicts,
)

__all__ = ["summary_section", "verdict_line"]


def _reading_name(method: str, problem: Any) -> str:
    if method == "statistical":
        return (
            f"statistical (radial error within the limit with probability "
            f"{problem.position_probability:g}, each velocity axis with "
            f"{problem.velocity_probability:.4g})"
        )
    if method == "worst_case":
        return (
            "guaranteed worst case (every sign of every term, noise at "
            f"{problem.noise_sigma:g} sigma)"
        )
    return (
        f"the thesis's deterministic run (the data set's signs, noise at {problem.noise_sigma:g} "
        "sigma)"
    )


def verdict_line(method: str, problem: Any, verdicts: list[LimitVerdict]) -> str:
    """One line: a reading's verdict on every limit (HTML)."""
    ok = all(v.meets for v in verdicts)
    parts = []
    for v in verdicts:
        text = (
            f"{esc(v.output)} {margin_words(v.margin)} at {v.time_s / 60:.1f} min "
            f"({v.value:.3g} against {v.limit:.3g} {esc(v.unit)}"
        )
        if v.achieved is not None and v.probability is not None:
            text += f"; probability {v.achieved:.3f}, {v.probability:.3g} required"
        parts.append(text + ")")
    word = "<span class='pass'>meets</span>" if ok else "<span class='fail'>does not meet</span>"
    return (
        f"<b>{esc(_reading_name(method, problem))}</b>: {word} the spec: " + "; ".join(parts) + "."
    )


def _readings(alloc: dict[str, Any]) -> tuple[str, dict[str, list[LimitVerdict]]]:
    pairs = [(alloc["method"], alloc["main"]), *alloc["others"].items()]
    order = {"statistical": 0, "worst_case": 1, "signed": 2}
    pairs.sort(key=lambda p: order.get(p[0], 9))
    verdicts = {m: reading_verdicts(a.problem) for m, a in pairs}
    lines = [verdict_line(m, a.problem, verdicts[m]) for m, a in pairs]
    return "<ul class='verdicts'>" + "".join(f"<li>{x}</li>" for x in lines) + "</ul>", verdicts


def _cost_line(main: Any) -> str:
    res = main.result
    nominal = res.comparisons.get("nominal")
    halved = res.comparisons.get("all_halved")
    text = f"<b>Cost</b> of the allocated set: <b>{res.cost:.3g}</b>"
    if nominal is not None:
        text += (
            f", against {nominal.cost:.3g} for the nominal set ({res.cost / nominal.cost:.2f} x)"
        )
    if halved is not None:
        text += (
            f" and {halved.cost:.3g} for 'halve everything' ({res.cost / halved.cost:.2f} x; "
            f"'halve everything' {margin_words(halved.margin)} in this reading)"
        )
    return text + " ({ref:tab:cost}; cost model in {ref:sec:allocation})."


def _verification_line(main: Any) -> str:
    ver = main.verification
    parts = [f"linear re-evaluation from the raw table {margin_words(ver.linear_margin)}"]
    if ver.nonlinear_margin is not None:
        h = main.sampling_tolerance
        m = ver.nonlinear_margin
        text = f"nonlinear check ({esc(main.nonlinear_check)}) {margin_words(m)}"
        if h > 0:
            inside = m >= -h
            text += f", sampling uncertainty +-{100 * h:.1f} % (99 %): " + (
                "consistent with the spec being met" if inside else "the spec is not met"
            )
        parts.append(text)
    mc = main.monte_carlo or {}
    if mc.get("runs_needed") and not mc.get("resolves"):
        parts.append(
            f"{mc.get('runs', 0)} runs cannot resolve the linear margin; {mc['runs_needed']} "
            "would (<code>linerr allocate --runs auto</code>)"
        )
    return (
        "<b>Verification</b> of the allocated set: "
        + "; ".join(parts)
        + " ({ref:tab:verification})."
    )


def _contributors_table(ctx: Context, verdicts: list[LimitVerdict]) -> Any:
    rows = []
    for v in verdicts:
        top = contributors(ctx.budget, v.output, v.time_s)
        cells: list[Any] = [v.output, v.time_s / 60.0]
        for k in range(3):
            g, pct = top[k] if k < len(top) else ("", None)
            cells += [g, pct]
        rows.append(tuple(cells))
    return num_table(
        "summary_contributors",
        "Largest contributors to each limit, nominal set, at the limit's tightest time in the "
        "statistical reading (share of the variance)",
        ("limit", "at [min]", "first", "[%]", "second", "[%]", "third", "[%]"),
        rows,
        label="tab:contributors",
    )


def _evidence() -> str:
    links = [
        ("sec:allocation", "the allocation"),
        ("sec:budget", "the error budget"),
        ("sec:validation", "linear against nonlinear"),
        ("sec:monte-carlo", "Monte Carlo"),
        ("sec:thesis-figures", "the thesis's figures"),
        ("sec:scenario", "the scenario and its limits"),
    ]
    return "Evidence: " + ", ".join(f"{what} ({{ref:{lab}}})" for lab, what in links) + "."


def summary_section(ctx: Context) -> Section:
    """The decision: verdicts, allocation, cost, verification, contributors (lead section).

    Parameters
    ----------
    ctx : Context

    Returns
    -------
    Section
    """
    sec = Section("Decision summary", "summary", lead=True)
    alloc = run_allocation(ctx)
    if alloc is None:
        sec.add(
            "The scenario sets no velocity or horizontal-position limit: there is nothing to "
            "decide."
        )
        return sec
    main = alloc["main"]
    html_lines, verdicts = _readings(alloc)
    sec.add(
        f"<b>Does the nominal sensor set '{esc(ctx.sensor_set.name)}' meet the spec?</b>"
        + html_lines
    )
    second = summary_line(ctx)
    if second is not None:
        sec.add(second)
    res = main.result
    if not res.feasible:
        sec.add(
            "<b class='fail'>No tolerance set meets the spec</b> within the technology floors: "
            f"{esc(res.explain())}"
        )
        return sec
    at_ceiling = all(abs(r - 1.0) < 1e-6 for r in res.ratios.values())
    sec.add(
        f"<b>What to buy</b> ({esc(READING_TITLES[alloc['method']])} reading, the scenario's "
        "[allocation] method): the cheapest tolerances that meet every limit"
        + (
            ": <b class='pass'>the nominal set itself</b>, every group at its ceiling (nothing "
            "needs tightening in this reading)."
            if at_ceiling
            else "."
        )
    )
    sec.add(_cost_line(main))
    sec.add(_verification_line(main))
    sec.add(
        num_table(
            "summary_allocation",
            "Tolerances to buy: now -> allocated (data-sheet units), cost share, what holds each",
            ("term group", "now", "allocated", "unit", "ratio", "cost share [%]", "held by"),
            allocation_rows(main.problem, res),
        )
    )
    stat = verdicts.get("statistical") or next(iter(verdicts.values()))
    sec.add(_contributors_table(ctx, stat))
    sec.add(_evidence())
    ctx.data["summary"] = {m: [v.__dict__ for v in vs] for m, vs in verdicts.items()}
    return sec
