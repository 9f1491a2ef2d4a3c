"""Discrete catalogue allocation: one real grade per group or per triad (a MILP).

A catalogue key is a decision group (its grades have one ``ratio``) or a triad (``"gyro"``:
each grade sets the ratios of several groups, :mod:`linerr.allocate.grades`); exactly one grade
is chosen per key; groups no key sets stay at nominal. With binaries ``z_gk`` (one per grade)
the ratio is ``x_g = sum_k z_gk r_gk`` and its square ``x_g^2 = sum_k z_gk r_gk^2`` (one-hot),
so every row of the problem (the N-direction and scalar rows of ``worst_case`` and ``signed``,
linear in x; the statistical rows, linear in x^2) is linear in z: a mixed-integer linear
program, solved by HiGHS (highspy) through cvxpy. A noise cone (decided noise groups in a
deterministic method) would need a mixed-integer conic solver; it is bounded by the sum of its
elements instead, linear and conservative.
"""

from __future__ import annotations

import math
import time as _time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from linerr.allocate.problem import AllocationProblem
from linerr.allocate.result import AllocationResult, Binding, Comparison
from linerr.errors import LinerrError

if TYPE_CHECKING:
    import cvxpy as cp

__all__ = ["Grade", "allocate_catalogue"]


@dataclass(frozen=True)
class Grade:
    """One purchasable grade of a group's sensors, or of a whole triad.

    Parameters
    ----------
    label : str
        Catalogue name (``"navigation grade"``).
    ratio : float
        Tolerance of the grade / the group's nominal tolerance, > 0 (used when the catalogue
        key is a decision group).
    price : float
        Cost of choosing it, >= 0 (the same units as any other cost of the run).
    ratios : mapping of str to float, optional
        For a triad grade (the catalogue key is not a group): the ratio it sets for each
        decision group (``{"gyro.bias": 100.0, "gyro.random_walk": 25.0}``); groups it does not
        list stay at nominal (ratio 1).
    """

    label: str
    ratio: float
    price: float
    ratios: Mapping[str, float] | None = None

    def __post_init__(self) -> None:
        if not (math.isfinite(self.ratio) and self.ratio > 0):
            raise LinerrError(
                f"catalogue grade {self.label!r}: ratio must be > 0, got {self.ratio}"
            )
        if not (math.isfinite(self.price) and self.price >= 0):
            raise LinerrError(
                f"catalogue grade {self.label!r}: price must be >= 0, got {self.price}"
            )


def allocate_catalogue(
    problem: AllocationProblem,
    catalogue: Mapping[str, Sequence[Grade]],
    *,
    solver: str = "HIGHS",
) -> AllocationResult:
    """Cheapest choice of one grade per group that meets every limit of `problem`.

    Parameters
    ----------
    problem : AllocationProblem
        Supplies the table, the limits, the method and the decision groups.
    catalogue : mapping of group to sequence of Grade
        Keys must be decision groups of `problem`; groups not listed stay at nominal.
    solver : str
        A mixed-integer solver installed for cvxpy (default HIGHS).

    Returns
    -------
    AllocationResult
        ``cost`` is the total price; ``notes`` lists the chosen grades; binding rows have no dual
        (a MILP has none; ``dual`` is nan).

    Raises
    ------
    LinerrError
        Unknown group, empty grade list, constraint forms that are not MILP-representable, or no
        mixed-integer solver installed.
    """
    import cvxpy as cp

    if solver.upper() not in cp.installed_solvers():
        raise LinerrError(
            f"catalogue: solver {solver!r} is not installed; installed: "
            f"{', '.join(cp.installed_solvers())}"
        )
    groups = problem.groups
    owner: dict[int, str] = {}  # group -> the catalogue key that sets it
    for key, grades in catalogue.items():
        if not grades:
            raise LinerrError(f"catalogue[{key!r}]: no grade given")
        if key in groups:
            hit = [groups.index(key)]
        else:
            if any(gr.ratios is None for gr in grades):
                raise LinerrError(
                    f"catalogue: {key!r} is not a decision group; groups: {', '.join(groups)} "
                    "(a triad key needs grades with ratios per group)"
                )
            names = {g for gr in grades for g in (gr.ratios or {})}
            unknown = sorted(names - set(groups))
            if unknown:
                raise LinerrError(
                    f"catalogue[{key!r}]: {unknown} are not decision groups; groups: "
                    f"{', '.join(groups)}"
                )
            hit = [groups.index(g) for g in names]
        for g in hit:
            if g in owner:
                raise LinerrError(
                    f"catalogue: group {groups[g]!r} is set by both {owner[g]!r} and {key!r}"
                )
            owner[g] = key
    n_g = len(groups)
    rows = problem.rows
    lo, hi = problem.lower_ratio, problem.upper_ratio
    z_of: dict[str, tuple[cp.Variable, list[Grade]]] = {}
    price: cp.Expression = cp.Constant(0.0)
    for key, grades in catalogue.items():
        z = cp.Variable(len(grades), boolean=True, name=f"grade_{len(z_of)}")
        z_of[key] = (z, list(grades))
        price = price + np.array([gr.price for gr in grades]) @ z

    def grade_ratio(key: str, gr: Grade, g: int) -> float:
        return gr.ratio if key in groups else float((gr.ratios or {}).get(groups[g], 1.0))

    terms: list[cp.Expression] = []
    for g in range(n_g):
        if g not in owner:
            ref = 1.0 if lo[g] <= 1.0 <= hi[g] else float(hi[g])
            terms.append(cp.Constant(ref * ref if rows.squared else ref))
            continue
        key = owner[g]
        z, grades = z_of[key]
        r = np.array([grade_ratio(key, gr, g) for gr in grades])
        # one-hot: x = sum z_k r_k and x^2 = sum z_k r_k^2 exactly
        terms.append((r * r if rows.squared else r) @ z)
    var = cp.hstack(terms)
    cons: list[cp.Constraint] = [z.sum() == 1 for z, _ in z_of.values()]
    if rows.cone_groups.size:
        # the noise cone ||(S x_n, c)|| is bounded by S x_n + c (triangle inequality): linear,
        # conservative, so the chosen grades still meet every row
        cone = rows.S @ cp.hstack([terms[g] for g in rows.cone_groups])
        cons.append(rows.A @ var + rows.f + cone + rows.c <= 1.0)
    else:
        cons.append(rows.A @ var + rows.f + rows.c <= 1.0)
    prob = cp.Problem(cp.Minimize(price), cons)
    t0 = _time.perf_counter()
    try:
        prob.solve(solver=solver.upper())
        status = str(prob.status)
    except cp.error.SolverError as exc:
        status = f"solver_error: {exc}".splitlines()[0]
    elapsed = _time.perf_counter() - t0
    if status not in ("optimal", "optimal_inaccurate"):
        tight = np.ones(n_g)
        for g, key in owner.items():
            z, grades = z_of[key]
            tight[g] = min(grade_ratio(key, gr, g) for gr in grades)
        _, _, per = problem.worst(tight)
        viol = tuple(e for e in per if e.excess > 0)
        return AllocationResult(
            status="infeasible" if status.startswith("infeasible") else status,
            cost=math.nan,
            method=problem.method,
            solver=solver.upper(),
            tolerances={},
            ratios={},
            binding=(),
            bounds=(),
            comparisons={},
            infeasibility=viol,
            verified=None,
            notes=("limits evaluated with every group at its tightest grade",),
            solve_time=elapsed,
            meaning=problem.meaning,
            sign_robust=problem.sign_robust,
            design_margin=problem.design_margin,
        )
    ratio = np.array([1.0 if lo[g] <= 1.0 <= hi[g] else float(hi[g]) for g in range(n_g)])
    notes = []
    chosen: dict[str, dict[str, Any]] = {}
    for key, (z, grades) in z_of.items():
        k = int(np.argmax(np.asarray(z.value)))
        gr = grades[k]
        for g, who in owner.items():
            if who == key:
                ratio[g] = grade_ratio(key, gr, g)
        chosen[key] = {"grade": gr.label, "price": gr.price}
        notes.append(f"{key}: {gr.label} (price {gr.price:g})")
    margin, worst, per = problem.worst(ratio)
    binding = tuple(
        Binding(e.limit_index, e.output, e.time, e.value, e.limit, math.nan, e.unit, math.nan)
        for e in per
        if e.relative > -1e-4 - problem.design_margin
    )
    cost = float(prob.value)
    return AllocationResult(
        status=status,
        cost=cost,
        method=problem.method,
        solver=solver.upper(),
        tolerances=problem.tolerances_of(ratio),
        ratios={g: float(v) for g, v in zip(groups, ratio, strict=True)},
        binding=binding,
        bounds=(),
        comparisons={"allocated": Comparison("allocated", cost, margin >= -1e-6, margin, worst)},
        infeasibility=(),
        verified=None,
        notes=tuple(notes),
        solve_time=elapsed,
        meaning=problem.meaning,
        sign_robust=problem.sign_robust,
        certificate={"catalogue": chosen, "milp": "one grade per group, HiGHS via cvxpy"},
        design_margin=problem.design_margin,
    )
