"""Section: the validation suite (``linerr.validate``): per-source NRMS against its bar, the
analytic cases with their tolerances, the thesis's claims."""

from __future__ import annotations

from typing import Any

from linerr.report.context import Context, num_table
from linerr.report.document import Section

__all__ = ["MONTE_CARLO_CASES", "suite_section"]

MONTE_CARLO_CASES = frozenset({"random_walk"})
"""Analytic cases whose nonlinear figure is a statistic, not a relative error: the Monte Carlo's
largest studentized log-variance ratio against the formula over its 99 % simultaneous critical
value (:mod:`linerr.validate.analytic`, :mod:`linerr.validate.montecarlo`), at most 1."""


def _nrms_table(vr: Any) -> Any:
    rows = []
    for cls, w in vr.worst_nrms().items():
        ok = w["nrms"] <= w["bar"]
        rows.append(
            (
                cls,
                100.0 * float(w["nrms"]),
                f"<= {100.0 * float(w['bar']):.3g}",
                str(w["case"]),
                str(w["output"]),
                "pass" if ok else "fail",
            )
        )
    return num_table(
        "validation_suite_nrms",
        "Worst per-source NRMS (linear vs nonlinear, computational error removed) by output "
        "class, against the acceptance bar",
        ("output class", "worst NRMS [%]", "bar [%]", "case", "output", "verdict"),
        rows,
    )


def _analytic_row(a: Any) -> tuple[Any, ...]:
    if a.name in MONTE_CARLO_CASES:
        nl_metric = "Monte Carlo max |z| over its 99 % simultaneous critical value"
        nl_tol = f"<= {a.nonlinear_tol:.3g}"
        nl_ok = a.nonlinear_error <= a.nonlinear_tol
    else:
        nl_metric = "largest relative error against the formula"
        nl_tol = f"<= {a.nonlinear_tol:.3g}"
        nl_ok = a.nonlinear_error <= a.nonlinear_tol
    lin_ok = a.linear_error <= a.linear_tol
    return (
        a.name,
        a.output,
        float(a.linear_error),
        f"<= {a.linear_tol:.3g}",
        "pass" if lin_ok else "fail",
        nl_metric,
        float(a.nonlinear_error),
        nl_tol,
        "pass" if nl_ok else "fail",
    )


def suite_section(ctx: Context) -> Section:
    """The validation suite's summary tables (no Monte Carlo: that is its own section).

    Parameters
    ----------
    ctx : Context

    Returns
    -------
    Section
    """
    from linerr.validate.runner import run_validation

    sec = Section("Validation suite", "validation-suite")
    ctx.say("validation suite: per-source cases, analytic cases, thesis claims")
    vr = run_validation(
        ctx.scenario,
        n_runs=0,
        seeds=(ctx.seed,),
        include_10x=False,
        analytic=ctx.analytic,
        structure=False,  # the structure section runs the structural-mode study itself
        workers=ctx.workers,
        trajectory=ctx.trajectory,
        budget=ctx.budget,
    )
    fails = vr.failures()
    ok = not fails and all(a.passed for a in vr.analytic)  # an empty list passes
    sec.add(
        "The validation suite (<code>linerr.validate</code>, here without its Monte Carlo, which "
        "is {ref:sec:monte-carlo}, and without the 10 x tolerance cases; full run: "
        f"<code>linerr validate</code>) <b class='{'pass' if ok else 'fail'}'>"
        f"{'passes' if ok else 'FAILS'}</b>: {len(vr.cases)} per-source linear-versus-nonlinear "
        f"comparisons, {len(fails)} above their bar; {sum(a.passed for a in vr.analytic)} of "
        f"{len(vr.analytic)} analytic (closed-form) cases pass, each against the tolerance in its "
        "row"
        + (
            ""
            if vr.analytic
            else " (not run here: they check the library whatever the scenario; "
            "<code>linerr validate</code> runs them)"
        )
        + "."
    )
    ctx.data.setdefault("validation", {})["suite_worst_nrms"] = vr.worst_nrms()
    sec.add(_nrms_table(vr))
    if vr.analytic:
        sec.add(
            num_table(
                "validation_analytic",
                "Analytic cases: the linear model and the simulator against closed-form solutions, "
                "each metric with its tolerance",
                (
                    "case",
                    "output",
                    "linear rel. error",
                    "tolerance",
                    "linear",
                    "nonlinear metric",
                    "value",
                    "tolerance",
                    "nonlinear",
                ),
                [_analytic_row(a) for a in vr.analytic],
            )
        )
    if vr.thesis:
        sec.add(
            num_table(
                "validation_thesis_claims",
                "The thesis's claims, checked against linerr's numbers",
                ("claim", "verdict", "what linerr finds"),
                [(c.id, c.verdict, c.sentence) for c in vr.thesis],
            )
        )
        ctx.data["validation"]["thesis_claims"] = [
            {"id": c.id, "verdict": c.verdict, "sentence": c.sentence, "numbers": c.numbers}
            for c in vr.thesis
        ]
    return sec
