"""Section: the same decision under a second scenario, side by side (issue 19: "the report
shows both answers for the thesis").

The thesis starts the navigator at truth; a real INS aligns first, which changes which terms
bind. ``linerr report`` builds the report with a second scenario by default
(:func:`default_second`): a truth-start scenario beside itself after the bundled
``thesis-aligned`` stationary alignment, an aligned one beside its truth start. This section
shows both answers for the same limits: the headline numbers at the end (CEP, CEP rate,
velocity sigma), each reading's verdict on every limit for the nominal set, the three largest
contributors to each limit, and what the scenario's allocation method would buy.

The second answer is linear work only: the second scenario's linear budget (on the report's
trajectory when the flight is the same), the readings' evaluators on its response table and one
convex solve; no nonlinear run and no Monte Carlo. The first answer reuses the report's own
budget and allocation. Without a second scenario the section is left out.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from linerr.report.context import Context, num_table
from linerr.report.document import Section
from linerr.report.sections.common import esc, margin_words
from linerr.report.sections.readings import (
    READING_TITLES,
    LimitVerdict,
    contributors,
    reading_verdicts,
)

__all__ = [
    "ALIGNED_REFERENCE",
    "Answer",
    "answer_label",
    "default_second",
    "second_answer_section",
    "second_answers",
    "summary_line",
    "wants_second_answer",
]

ALIGNED_REFERENCE = "thesis-aligned"
"""The bundled scenario whose ``[alignment]`` table a truth-start scenario's second answer
uses (a 10-min stationary levelling and gyrocompassing)."""


def default_second(scenario: Any) -> Any:
    """The scenario ``linerr report`` shows beside ``scenario`` by default.

    Parameters
    ----------
    scenario : linerr.scenario.Scenario

    Returns
    -------
    linerr.scenario.Scenario
        A navigator starting at truth (``alignment.mode = "truth"``, or ``given`` with every
        error 0): the same scenario with the ``[alignment]`` table of the bundled
        :data:`ALIGNED_REFERENCE` scenario (:meth:`~linerr.scenario.Scenario.with_alignment`);
        an aligned one (``stationary`` or ``given``): the same scenario starting at truth.
        Sensors, profile, limits and every other table are the scenario's own.
    """
    if scenario.alignment.is_truth:
        from linerr.scenario import bundled_scenario_text
        from linerr.tomlfile import parse_toml_text

        source = f"bundled:{ALIGNED_REFERENCE}"
        raw = parse_toml_text(bundled_scenario_text(ALIGNED_REFERENCE), source)
        return scenario.with_alignment(raw["alignment"])
    return scenario.with_alignment({"mode": "truth"})


def answer_label(scenario: Any) -> str:
    """A short name of one answer: the scenario's name and how its navigator starts
    (``"thesis, truth start"``, ``"thesis, 600-s stationary alignment"``)."""
    al = scenario.alignment
    if al.is_truth:
        start = "truth start"
    elif al.mode == "stationary":
        start = f"{al.duration / 60.0:g}-min stationary alignment"
    else:
        start = "given initial errors"
    return f"{scenario.name}, {start}"


def wants_second_answer(ctx: Context) -> bool:
    """Whether the report shows a second scenario's answer (one was given)."""
    return ctx.second is not None


@dataclass
class Answer:
    """One scenario's answer, linear only.

    Attributes
    ----------
    label : str
        :func:`answer_label`.
    scenario : linerr.scenario.Scenario
    budget : linerr.propagate.ErrorBudget
    verdicts : dict of str to list of LimitVerdict
        Reading (``statistical``, ``worst_case``, ``signed``) -> the nominal set's verdict on
        every limit, against the scenario's own limits.
    cep_nmi, cep_rate_nmi_hr : float
        CEP (nmi) and CEP rate (nmi/hr) at the last output instant, from the covariance.
    sigma_ft_s : dict of str to float
        ``v_north`` / ``v_east`` -> one sigma at the last instant, ft/s.
    top : dict of str to list of (str, float)
        Limit output -> its three largest term groups with their share of the variance (%),
        at the limit's tightest time in the statistical reading.
    method : str
        The scenario's allocation method.
    allocation : AllocationResult or None
        The minimum-cost set under ``method`` (linear; None when not solved).
    problem : AllocationProblem or None
        Its problem (group order, cost model).
    """

    label: str
    scenario: Any
    budget: Any
    verdicts: dict[str, list[LimitVerdict]]
    cep_nmi: float
    cep_rate_nmi_hr: float
    sigma_ft_s: dict[str, float]
    top: dict[str, list[tuple[str, float]]]
    method: str
    allocation: Any = None
    problem: Any = None


def _same_flight(a: Any, b: Any) -> bool:
    """Whether two scenarios fly the same trajectory (profile, earth, rate, length)."""
    return (
        a.profile_raw == b.profile_raw
        and a.earth_model == b.earth_model
        and a.analysis.sensor_rate == b.analysis.sensor_rate
        and a.analysis.duration == b.analysis.duration
    )


def _headline(budget: Any) -> tuple[float, float, dict[str, float]]:
    from linerr.units import to_unit

    cov = budget.covariance
    cep = float(to_unit(cov.cep()[-1], "nmi"))
    rate = float(to_unit(cov.cep_rate()[-1] * 3600.0, "nmi"))
    sig = cov.sigma()
    vel = {o: float(to_unit(sig[o][-1], "ft/s")) for o in ("v_north", "v_east")}
    return cep, rate, vel


def _answer(
    scenario: Any,
    budget: Any,
    sensor_set: Any,
    limits: list[Any],
    problems: dict[str, Any],
    allocation: Any,
) -> Answer:
    """An :class:`Answer` from a budget and, per reading, its allocation problem (built here
    when ``problems`` lacks it); ``allocation`` is solved here when None."""
    from linerr.allocate import scenario_options
    from linerr.allocate.adapter import build_problem, response_table_from_budget
    from linerr.report.sections.allocation import METHODS

    options = scenario_options(scenario)
    table = None
    for m in METHODS:
        if m not in problems and limits:
            if table is None:
                table = response_table_from_budget(budget, sensor_set)
            problems[m] = build_problem(table, sensor_set, limits, options, method=m)
    verdicts = {m: reading_verdicts(problems[m]) if limits else [] for m in METHODS}
    if allocation is None and limits:
        allocation = problems[options.method].solve(verify=False, compare=False)
    top = {v.output: contributors(budget, v.output, v.time_s) for v in verdicts["statistical"]}
    cep, rate, vel = _headline(budget)
    return Answer(
        answer_label(scenario),
        scenario,
        budget,
        verdicts,
        cep,
        rate,
        vel,
        top,
        options.method,
        allocation,
        problems.get(options.method),
    )


def second_answers(ctx: Context) -> tuple[Answer, Answer]:
    """This scenario's answer and ``ctx.second``'s (cached in ``ctx.cache["second"]``).

    The first reuses the report's budget and allocation (run_allocation's cache when the
    allocation section ran); the second costs its linear budget (on the report's trajectory
    when the flight is the same), the three readings' evaluators and one convex solve.

    Parameters
    ----------
    ctx : Context
        With :attr:`Context.second` a :class:`linerr.scenario.Scenario`.

    Returns
    -------
    (Answer, Answer)
    """
    if "second" in ctx.cache:
        first, second = ctx.cache["second"]
        return first, second
    from linerr.report.sections.allocation import limits_for

    other = ctx.second
    ctx.say(f"second answer: {answer_label(other)} (linear)")
    limits = limits_for(ctx.scenario.limits, ctx.budget)
    problems: dict[str, Any] = {}
    allocation = None
    alloc = ctx.cache.get("allocation")
    if alloc is not None:
        problems[alloc["method"]] = alloc["main"].problem
        problems.update({m: a.problem for m, a in alloc["others"].items()})
        allocation = alloc["main"].result
    first = _answer(ctx.scenario, ctx.budget, ctx.sensor_set, limits, problems, allocation)
    same = _same_flight(ctx.scenario, other)
    trajectory = ctx.trajectory if same else other.trajectory()
    sensor_set = ctx.sensor_set if other.sensors_raw == ctx.scenario.sensors_raw else None
    sensor_set = other.sensors() if sensor_set is None else sensor_set
    budget = other.budget(trajectory=trajectory)
    limits2 = limits if same else limits_for(ctx.scenario.limits, budget)
    second = _answer(other, budget, sensor_set, limits2, {}, None)
    ctx.cache["second"] = (first, second)
    return first, second


def _nums_table(a: Answer, b: Answer) -> Any:
    rows: list[tuple[Any, ...]] = [
        ("CEP at the end", "nmi", a.cep_nmi, b.cep_nmi),
        ("CEP rate at the end", "nmi/hr", a.cep_rate_nmi_hr, b.cep_rate_nmi_hr),
        ("one sigma v_north at the end", "ft/s", a.sigma_ft_s["v_north"], b.sigma_ft_s["v_north"]),
        ("one sigma v_east at the end", "ft/s", a.sigma_ft_s["v_east"], b.sigma_ft_s["v_east"]),
    ]
    ra, rb = a.allocation, b.allocation
    rows.append(
        (
            f"allocated cost ({READING_TITLES[b.method]} reading)",
            "cost units",
            float(ra.cost) if ra is not None and ra.feasible else None,
            float(rb.cost) if rb is not None and rb.feasible else None,
        )
    )
    return num_table(
        "second_answer",
        "Headline numbers of both answers (linear budget, nominal set; the allocated cost under "
        "the scenario's allocation method)",
        ("quantity", "unit", a.label, b.label),
        rows,
        label="tab:second-answer",
    )


def _verdicts_table(a: Answer, b: Answer) -> Any:
    rows: list[tuple[Any, ...]] = []
    for m in a.verdicts:
        for va, vb in zip(a.verdicts[m], b.verdicts[m], strict=True):
            rows.append(
                (
                    READING_TITLES[m],
                    va.output,
                    va.unit,
                    va.limit,
                    va.value,
                    margin_words(va.margin),
                    vb.value,
                    margin_words(vb.margin),
                )
            )
    return num_table(
        "second_verdicts",
        "The nominal set against each limit under each reading of the spec, both answers "
        "(value at the limit's tightest time, margin against the scenario's own limits)",
        (
            "reading",
            "limit",
            "unit",
            "limit value",
            f"value, {a.label}",
            f"verdict, {a.label}",
            f"value, {b.label}",
            f"verdict, {b.label}",
        ),
        rows,
        label="tab:second-verdicts",
    )


def _top_text(top: list[tuple[str, float]]) -> str:
    return ", ".join(f"{g} ({p:.0f} %)" for g, p in top)


def _contributors_table(a: Answer, b: Answer) -> Any:
    rows = [(o, _top_text(a.top[o]), _top_text(b.top.get(o, []))) for o in a.top]
    return num_table(
        "second_contributors",
        "The three largest contributors to each limit (share of the variance at the limit's "
        "tightest time, statistical reading), both answers",
        ("limit", a.label, b.label),
        rows,
    )


def _allocation_table(a: Answer, b: Answer) -> Any | None:
    from linerr.report.sections.allocation import allocation_rows

    if b.allocation is None or not b.allocation.feasible or b.problem is None:
        return None
    rb = {r[0]: r for r in allocation_rows(b.problem, b.allocation)}
    ra: dict[str, tuple[Any, ...]] = {}
    if a.allocation is not None and a.allocation.feasible and a.problem is not None:
        ra = {r[0]: r for r in allocation_rows(a.problem, a.allocation)}
    rows = []
    for g, r in rb.items():
        here = ra.get(g)
        rows.append((g, r[3], r[1], None if here is None else here[2], r[2]))
    return num_table(
        "second_allocation",
        f"What to buy under each answer ({READING_TITLES[b.method]} reading, linear): nominal and "
        "allocated tolerance per term group, data-sheet units",
        ("term group", "unit", "now", f"allocated, {a.label}", f"allocated, {b.label}"),
        rows,
    )


def second_answer_section(ctx: Context) -> Section:
    """Both answers: this scenario and ``ctx.second`` (same limits), side by side.

    Parameters
    ----------
    ctx : Context
        With :attr:`Context.second` a loaded :class:`linerr.scenario.Scenario`.

    Returns
    -------
    Section
    """
    a, b = second_answers(ctx)
    sec = Section(f"Both answers: {a.label} and {b.label}", "second-answer")
    sec.add(
        f"The same limits, read three ways, for <b>{esc(a.label)}</b> "
        f"({esc(a.scenario.alignment.describe())}) and for <b>{esc(b.label)}</b> "
        f"({esc(b.scenario.alignment.describe())}). The thesis starts the navigator at truth; a "
        "real INS aligns first, and the initial tilts and heading error of the alignment cancel "
        "part of the accelerometer bias and tie the heading to the east gyro bias, which changes "
        "which terms bind. The second answer is linear: its own linear budget, the three "
        "readings and one convex allocation; no nonlinear run and no Monte Carlo here "
        f"(<code>linerr validate {esc(ALIGNED_REFERENCE)}</code> checks the aligned model in "
        "both branches). Margins are against the scenario's own limits."
    )
    sec.add(_nums_table(a, b))
    sec.add(_verdicts_table(a, b))
    sec.add(_contributors_table(a, b))
    table = _allocation_table(a, b)
    if table is not None:
        sec.add(table)
    ctx.data["second_answer"] = {
        ans.label: {
            "alignment": ans.scenario.alignment.to_dict(),
            "cep_nmi": ans.cep_nmi,
            "cep_rate_nmi_hr": ans.cep_rate_nmi_hr,
            "sigma_ft_s": ans.sigma_ft_s,
            "verdicts": {m: [v.__dict__ for v in vs] for m, vs in ans.verdicts.items()},
            "top": ans.top,
            "allocated_cost": (
                float(ans.allocation.cost)
                if ans.allocation is not None and ans.allocation.feasible
                else None
            ),
        }
        for ans in (a, b)
    }
    return sec


def summary_line(ctx: Context) -> str | None:
    """The summary's one line on the second answer (HTML, linking to its section), or None
    when the report has none."""
    if "second" not in ctx.cache:
        return None
    a, b = ctx.cache["second"]
    text = f"<b>Second answer, {esc(b.label)}</b>: "
    stat = b.verdicts["statistical"]
    if stat:
        ok = all(v.meets for v in stat)
        worst = min(stat, key=lambda v: v.margin)
        cls, verb = ("pass", "meets") if ok else ("fail", "does not meet")
        word = f"<span class='{cls}'>{verb}</span>"
        text += (
            f"the nominal set {word} the spec read statistically (tightest: "
            f"{esc(worst.output)} {margin_words(worst.margin)}); "
        )
    text += (
        f"CEP rate at the end {b.cep_rate_nmi_hr:.3g} nmi/hr against {a.cep_rate_nmi_hr:.3g} "
        f"for {esc(a.label)}"
    )
    ra, rb = a.allocation, b.allocation
    if rb is not None and rb.feasible:
        text += f"; allocated cost {rb.cost:.3g}"
        if ra is not None and ra.feasible:
            text += f" against {ra.cost:.3g}"
    return text + " ({ref:sec:second-answer})."
