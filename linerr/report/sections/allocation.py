"""Section: tolerance allocation (what to buy), its cost, what binds, and its verification.

The allocation is computed once per report (:func:`run_allocation`, cached) and shared with the
summary; the other two readings of the spec are solved without a nonlinear check for the
comparison of methods.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace
from typing import Any

import numpy as np

from linerr.report.context import Context, num_table
from linerr.report.document import Figure, Section
from linerr.report.sections.common import esc, margin_words
from linerr.report.sections.readings import READING_TITLES, reading_verdicts

__all__ = [
    "METHODS",
    "allocation_rows",
    "allocation_section",
    "group_costs",
    "limits_for",
    "run_allocation",
    "usable_limits",
    "verification_rows",
]

METHODS = ("statistical", "worst_case", "signed")


def usable_limits(ctx: Context) -> list[Any]:
    """The scenario's limits the allocator uses (velocity, horizontal, CEP), starting after
    t = 0 where a rate limit without floor would be 0."""
    return limits_for(ctx.scenario.limits, ctx.budget)


def limits_for(limits: Any, budget: Any) -> list[Any]:
    """The limits of ``limits`` the allocator uses on ``budget``'s output times (velocity,
    horizontal, CEP), starting after t = 0 where a rate limit without floor would be 0.

    Parameters
    ----------
    limits : sequence of linerr.limits.Limit
    budget : linerr.propagate.ErrorBudget

    Returns
    -------
    list of linerr.limits.Limit
    """
    from linerr.allocate.adapter import USABLE_OUTPUTS

    limits = [lim for lim in limits if lim.output in USABLE_OUTPUTS]
    t = np.asarray(budget.responses.time)
    # the response table starts at t = 0, where a rate limit without floor is 0: skip t = 0
    if limits and t[0] == 0.0 and any(lim.rate is not None and lim.floor == 0.0 for lim in limits):
        limits = [replace(lim, start=max(lim.start, float(t[1]))) for lim in limits]
    return limits


def run_allocation(ctx: Context) -> dict[str, Any] | None:
    """Allocate under the scenario's method (Monte Carlo check of ``ctx.mc_runs`` runs for the
    statistical reading), and solve the other readings without a nonlinear check; cached.

    Returns
    -------
    dict or None
        ``{"main": ScenarioAllocation, "method": str, "others": {method: ScenarioAllocation},
        "options": AllocationOptions}``; None when the scenario has no usable limit.
    """
    if "allocation" in ctx.cache:
        return dict(ctx.cache["allocation"])
    from linerr.allocate import allocate_scenario, scenario_options

    limits = usable_limits(ctx)
    if not limits:
        return None
    options = scenario_options(ctx.scenario)
    sim = ctx.scenario.simulator_options()
    ctx.say(f"allocation: solving and verifying ({options.method})")
    statistical_mc = options.method == "statistical" and ctx.mc_runs >= 2
    main = allocate_scenario(
        ctx.trajectory,
        ctx.sensor_set,
        ctx.budget,
        limits,
        options=options,
        seed=ctx.seed,
        nonlinear=not statistical_mc,
        **sim,
    )
    if statistical_mc and main.result.feasible:
        main = _monte_carlo_check(ctx, main)
    ctx.say("allocation: the other readings of the spec, for comparison")
    others = {
        m: allocate_scenario(
            ctx.trajectory,
            ctx.sensor_set,
            ctx.budget,
            limits,
            options=options,
            method=m,
            nonlinear=False,
            **sim,
        )
        for m in METHODS
        if m != options.method
    }
    out = {"main": main, "method": options.method, "others": others, "options": options}
    ctx.cache["allocation"] = out
    return dict(out)


def _draw_scales(main: Any, sensor_set: Any) -> dict[str, float]:
    """Per source, the factor on its nominal one-sigma that the statistical check draws with
    (its allocated tolerance over the nominal, over its declared sigma multiple)."""
    ksig = dict(zip(main.table.sources, main.problem.sigma_multiple, strict=True))
    out = {}
    for name, tol in main.result.tolerances.items():
        nominal = sensor_set.source(name).tolerance
        out[name] = tol.value / nominal / float(ksig.get(name, 1.0)) if nominal > 0 else 1.0
    return out


def _monte_carlo_check(ctx: Context, main: Any) -> Any:
    """The statistical answer checked by a Monte Carlo of ``ctx.mc_runs`` runs, at the
    allocated tolerances. When they draw every source at its nominal sigma (every scale 1 to
    1e-6: an answer at its ceilings, as on the thesis), the report's own nominal Monte Carlo
    (same seed, runs and options) is that batch, and is reused instead of run again; the
    statistics differ from a fresh batch by at most that 1e-6 relative, far inside the
    sampling tolerance stated beside them."""
    import math

    from linerr.allocate.adapter import (
        MC_CONFIDENCE_Z,
        ScenarioAllocation,
        monte_carlo_runs_needed,
        monte_carlo_statistics,
        monte_carlo_verifier,
    )
    from linerr.report.sections.monte_carlo import run_monte_carlo

    problem, result, ver = main.problem, main.result, main.verification
    n = int(ctx.mc_runs)
    scales = _draw_scales(main, ctx.sensor_set)
    probs = {
        "position_probability": problem.position_probability,
        "velocity_probability": problem.velocity_probability,
    }
    run: Callable[[Any], Any]
    if all(abs(k - 1.0) <= 1e-6 for k in scales.values()):
        mc = run_monte_carlo(ctx)
        check = (
            f"{n}-run Monte Carlo, seed {ctx.seed} (the report's nominal batch: the allocated "
            "set is the nominal one)"
        )

        def reuse(_: Any) -> Any:
            return monte_carlo_statistics(mc, ctx.trajectory, **probs)

        run = reuse
    else:
        check = f"{n}-run Monte Carlo, seed {ctx.seed}, at the allocated tolerances"
        ksig = dict(zip(main.table.sources, problem.sigma_multiple, strict=True))
        run = monte_carlo_verifier(
            ctx.trajectory,
            ctx.sensor_set,
            sigma_multiple=ksig,
            n_runs=n,
            seed=ctx.seed,
            **probs,
            **ctx.scenario.simulator_options(),
        )
    verified = replace(problem.verify(result, run), fragility=ver.fragility)
    needed = monte_carlo_runs_needed(verified.linear_margin)
    sampling = MC_CONFIDENCE_Z / math.sqrt(2.0 * n)
    info = {
        "runs_needed": needed,
        "confidence": 0.99,
        "runs": n,
        "half_width": sampling,
        "resolves": bool(needed is not None and n >= needed),
    }
    return ScenarioAllocation(
        main.table,
        problem,
        replace(result, verified=verified),
        verified,
        check,
        main.design_margin,
        sampling,
        info,
    )


def group_costs(problem: Any, ratios: Any) -> Any:
    """Cost of each decision group at ``ratios`` (same cost model as the solve)."""
    x = np.asarray(ratios, dtype=float)
    return np.array(
        [
            problem.cost_model.value(
                x[g : g + 1], problem.weight[g : g + 1], problem.exponents[g : g + 1]
            )
            for g in range(len(problem.groups))
        ]
    )


def _held_by(res: Any) -> dict[str, str]:
    """Group -> what holds it: its ceiling / floor, else the binding limits with their times."""
    held = {b.group: f"its {b.side} (ratio {b.ratio:.3g})" for b in res.bounds}
    seen: list[str] = []
    for bd in res.binding:
        text = f"{bd.output} at {bd.time / 60:.1f} min"
        if text not in seen:
            seen.append(text)
    limits = "; ".join(seen[:3]) or "no limit (cost minimum)"
    return {g: held.get(g, limits) for g in res.ratios}


def allocation_rows(problem: Any, res: Any) -> list[tuple[Any, ...]]:
    """One row per decision group: nominal -> allocated (data-sheet units), ratio, cost share,
    what binds it."""
    from linerr.units import to_unit

    x = np.array([res.ratios[g] for g in problem.groups])
    costs = group_costs(problem, x)
    total = float(costs.sum())
    held = _held_by(res)
    first: dict[str, Any] = {}
    for tol in res.tolerances.values():
        if tol.group is not None and tol.group not in first:
            first[tol.group] = tol
    rows = []
    for g, c in zip(problem.groups, costs, strict=True):
        tol = first.get(g)
        if tol is None:
            continue
        unit = tol.unit
        nominal = float(to_unit(tol.nominal, unit)) if unit else float(tol.nominal)
        share = 100.0 * float(c) / total if total > 0 else None
        rows.append(
            (g, nominal, float(tol.display_value), unit or "SI", float(tol.ratio), share, held[g])
        )
    return rows


def _intro(main: Any, method: str, options: Any) -> str:
    res, problem = main.result, main.problem
    cost = problem.cost_model
    fitted = getattr(options, "cost_kind", cost.kind) == "catalogue"
    return (
        "Minimum-cost tolerances for the scenario's limits, chosen by a convex program (cvxpy) on "
        f"the linear responses (the scenario's [allocation] table). Reading of the spec: "
        f"<b>{esc(problem.meaning)}</b>. Cost: {esc(cost.describe())}"
        + (
            ", the power law fitted per term group to the prices of the bundled catalogue of "
            "real grades (groups the catalogue does not price keep weight 1 per source, p = 1)"
            if fitted
            else ""
        )
        + f". The limits are tightened by a {main.design_margin:.0%} design margin for the solve; "
        "every margin below is against the scenario's own limits. "
        f"Status {esc(res.status)}, solver {esc(res.solver)}, {res.solve_time * 1000:.0f} ms. "
        f"Nonlinear check: {esc(main.nonlinear_check)}."
    )


def _methods_table(alloc: dict[str, Any]) -> Any:
    rows: list[tuple[Any, ...]] = []
    for m, a in [(alloc["method"], alloc["main"]), *alloc["others"].items()]:
        r = a.result
        nominal = r.comparisons.get("nominal") if r.feasible else None
        rows.append(
            (
                READING_TITLES[m],
                float(r.cost) if r.feasible else None,
                r.status,
                None if nominal is None else float(nominal.cost),
                None if nominal is None else margin_words(nominal.margin),
            )
        )
    return num_table(
        "allocation_methods",
        "Allocated cost under each reading of the spec, and the nominal set's margin in that "
        "reading (against the scenario's limits)",
        ("reading", "allocated cost", "status", "nominal cost", "nominal set"),
        rows,
        label="tab:methods",
    )


def _comparison_table(res: Any) -> Any:
    rows = []
    for key in ("nominal", "all_halved", "allocated"):
        c = res.comparisons.get(key)
        if c is None:
            continue
        w = c.worst
        rows.append(
            (
                key,
                float(c.cost),
                margin_words(c.margin),
                float(c.margin),
                f"{w.output} at {w.time / 60:.1f} min",
            )
        )
    return num_table(
        "allocation_comparison",
        "Cost and the tightest margin of each tolerance set (this reading, the solver's rows, "
        "against the scenario's limits; margin = smallest (limit - value) / limit)",
        ("tolerance set", "cost", "verdict", "margin", "tightest at"),
        rows,
        label="tab:cost",
    )


def describe_point(e: Any) -> str:
    """Where a check is tightest: ``"horizontal_position at 30.0 min: 0.488 against 0.5 nmi"``
    (value and limit, never a signed excess)."""
    return f"{e.output} at {e.time / 60:.1f} min: {e.value:.4g} against {e.limit:.4g} {e.unit}"


def verification_rows(main: Any) -> list[tuple[Any, ...]]:
    """Linear and nonlinear margins of the allocated set, with the check's tolerance."""
    ver = main.verification
    rows: list[tuple[Any, ...]] = [
        (
            "linear, independent re-evaluation",
            float(ver.linear_margin),
            "exact (1e-6 relative)",
            margin_words(ver.linear_margin, tolerance=1e-6),
            describe_point(ver.linear_worst),
        )
    ]
    if ver.nonlinear_margin is not None and ver.nonlinear_worst is not None:
        h = main.sampling_tolerance
        rows.append(
            (
                f"nonlinear: {main.nonlinear_check}",
                float(ver.nonlinear_margin),
                f"+-{100 * h:.1f} % (99 % interval of a sample sigma)"
                if h > 0
                else "deterministic",
                margin_words(ver.nonlinear_margin, tolerance=h),
                describe_point(ver.nonlinear_worst),
            )
        )
    return rows


def _binding_table(res: Any) -> Any:
    from linerr.units import to_unit

    rows = []
    for bnd in res.binding[:10]:
        u = bnd.unit
        rows.append(
            (
                bnd.output,
                bnd.time / 60.0,
                float(to_unit(bnd.value, u)),
                float(to_unit(bnd.limit, u)),
                u,
                float(bnd.dual_per_unit),
            )
        )
    return num_table(
        "allocation_binding",
        "Binding limits (largest marginal cost first): cost saved per unit the bound is loosened",
        ("output", "time [min]", "value", "limit", "unit", "marginal cost per unit"),
        rows,
    )


def _pareto(ctx: Context, sec: Section, problem: Any, res: Any) -> None:
    from linerr.allocate import pareto_sweep
    from linerr.report.figures import plot_pareto_front

    ctx.say("allocation: Pareto sweep")
    par = pareto_sweep(problem)
    nominal = res.comparisons.get("nominal")
    halved = res.comparisons.get("all_halved")
    png = ctx.render(
        plot_pareto_front,
        "pareto",
        par,
        nominal_cost=None if nominal is None else float(nominal.cost),
        halved_cost=None if halved is None else float(halved.cost),
    )
    sec.add(
        Figure(
            png,
            "Pareto front: minimum cost against the limit swept, with the nominal and all-halved "
            "costs; limits that no tolerance set meets are marked on the axis as infeasible.",
            label="fig:pareto",
        )
    )
    from linerr.report.figures import pareto_values

    values, unit = pareto_values(par)
    rows = [
        (float(f), float(v), s, None if not np.isfinite(c) else float(c))
        for f, v, s, c in zip(par.factors, values, par.statuses, par.costs, strict=True)
    ]
    sec.add(
        num_table(
            "pareto",
            f"Pareto sweep of the limit ({par.label})",
            ("factor", f"limit value [{unit}]", "status", "cost"),
            rows,
        )
    )
    ctx.data["pareto"] = {
        "factors": [float(x) for x in par.factors],
        "costs": [None if not np.isfinite(c) else float(c) for c in par.costs],
    }


def allocation_section(ctx: Context) -> Section:
    """Tolerance allocation: chosen tolerances, cost, binding limits, verification, Pareto front.

    Parameters
    ----------
    ctx : Context

    Returns
    -------
    Section
    """
    sec = Section("Tolerance allocation", "allocation")
    alloc = run_allocation(ctx)
    if alloc is None:
        sec.add("The scenario sets no velocity or horizontal-position limits: nothing to allocate.")
        return sec
    main = alloc["main"]
    res, problem = main.result, main.problem
    ctx.data["allocation"] = main.to_dict()
    if not res.feasible or main.verification is None:
        sec.add(
            "The specification cannot be met within the technology floors: "
            f"<pre>{esc(res.explain())}</pre>"
        )
        return sec
    sec.add(_intro(main, alloc["method"], alloc["options"]))
    sec.add(
        num_table(
            "allocation_tolerances",
            "Allocated tolerances per term group (every axis of a group scales together), in "
            "data-sheet units, with each group's share of the allocated cost",
            ("term group", "now", "allocated", "unit", "ratio", "cost share [%]", "held by"),
            allocation_rows(problem, res),
            label="tab:allocation",
        )
    )
    sec.add(_comparison_table(res))
    sec.add(
        num_table(
            "allocation_verification",
            "Verification of the allocated set against the scenario's limits, each with its "
            "tolerance",
            ("check", "margin", "tolerance", "verdict", "worst point"),
            verification_rows(main),
            label="tab:verification",
        )
    )
    sec.add(_methods_table(alloc))
    if res.binding:
        sec.add(_binding_table(res))
    _pareto(ctx, sec, problem, res)
    for m, a in [(alloc["method"], main), *alloc["others"].items()]:
        ctx.data.setdefault("readings_nominal", {})[m] = [
            v.__dict__ for v in reading_verdicts(a.problem)
        ]
    return sec
