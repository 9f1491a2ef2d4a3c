"""Section (hook): the same decision under a second scenario, side by side.

The thesis starts the navigator at truth; a real INS aligns first, which changes which terms
bind. When a report is built with a second scenario (``write_report(..., second=...)``, for
example the bundled aligned variant of a scenario whose alignment mode is truth), this section
shows both answers: each reading's verdict on the nominal set, the allocated cost, and the
terms that drive each limit, for both scenarios. Without a second scenario it is left out.
"""

from __future__ import annotations

from typing import Any

from linerr.report.context import Context, num_table
from linerr.report.document import Section
from linerr.report.sections.common import esc, margin_words
from linerr.report.sections.readings import READING_TITLES, contributors, reading_verdicts

__all__ = ["second_answer_section", "wants_second_answer"]


def wants_second_answer(ctx: Context) -> bool:
    """Whether the report shows a second scenario's answer (one was given)."""
    return ctx.second is not None


def _answers(ctx: Context, scenario: Any, budget: Any, trajectory: Any) -> dict[str, Any]:
    """Allocation of one scenario under each reading (no nonlinear check), with the nominal
    verdicts."""
    from linerr.allocate import allocate_scenario, scenario_options
    from linerr.report.sections.allocation import METHODS, usable_limits

    options = scenario_options(scenario)
    sim = scenario.simulator_options()
    out = {}
    limits = usable_limits(ctx)
    for m in METHODS:
        a = allocate_scenario(
            trajectory,
            scenario.sensors(),
            budget,
            limits,
            options=options,
            method=m,
            nonlinear=False,
            **sim,
        )
        out[m] = (a, reading_verdicts(a.problem))
    return out


def second_answer_section(ctx: Context) -> Section:
    """Both answers: this scenario and ``ctx.second`` (same limits), reading by reading.

    Parameters
    ----------
    ctx : Context
        With :attr:`Context.second` a loaded :class:`linerr.scenario.Scenario`.

    Returns
    -------
    Section
    """
    sec = Section("Both answers: a second scenario", "second-answer")
    other = ctx.second
    ctx.say(f"second answer: scenario {other.name}")
    tr2 = other.trajectory()
    b2 = other.budget(trajectory=tr2)
    mine = _answers(ctx, ctx.scenario, ctx.budget, ctx.trajectory)
    theirs = _answers(ctx, other, b2, tr2)
    sec.add(
        f"The same limits read three ways, for this scenario (<b>{esc(ctx.scenario.name)}</b>) and "
        f"for <b>{esc(other.name)}</b> ({esc(other.description)}). Margins against the scenario's "
        "own limits."
    )
    rows: list[tuple[Any, ...]] = []
    for m in mine:
        (a1, v1), (a2, v2) = mine[m], theirs[m]
        w1 = min(v1, key=lambda v: v.margin)
        w2 = min(v2, key=lambda v: v.margin)
        rows.append(
            (
                READING_TITLES[m],
                f"{w1.output}: {margin_words(w1.margin)}",
                f"{w2.output}: {margin_words(w2.margin)}",
                float(a1.result.cost) if a1.result.feasible else None,
                float(a2.result.cost) if a2.result.feasible else None,
            )
        )
    sec.add(
        num_table(
            "second_answer",
            "Nominal set's tightest limit and the allocated cost, this scenario against the second",
            (
                "reading",
                f"nominal, {ctx.scenario.name}",
                f"nominal, {other.name}",
                f"cost, {ctx.scenario.name}",
                f"cost, {other.name}",
            ),
            rows,
            label="tab:second-answer",
        )
    )
    crow = []
    for v in theirs["statistical"][1]:
        top = contributors(b2, v.output, v.time_s)
        crow.append((v.output, v.time_s / 60.0, *[f"{g} ({p:.0f} %)" for g, p in top]))
    sec.add(
        num_table(
            "second_contributors",
            f"Largest contributors to each limit under {other.name} (statistical reading)",
            ("limit", "at [min]", "first", "second", "third")[
                : 2 + max((len(r) - 2 for r in crow), default=0)
            ],
            crow,
        )
    )
    return sec
