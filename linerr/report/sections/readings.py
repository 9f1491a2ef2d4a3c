"""The spec read three ways, evaluated for any tolerance set: statistical (with its
probabilities), guaranteed worst case (every sign), and the thesis's signed deterministic run.

Every reading is evaluated from the allocator's raw per-source table with the independent
evaluators of :mod:`linerr.allocate.evaluate` (exact radius holding the probability, certified
worst case, one signed realisation), against the scenario's own limits (no design margin).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = ["READING_TITLES", "LimitVerdict", "contributors", "reading_verdicts"]

READING_TITLES = {
    "statistical": "statistical",
    "worst_case": "guaranteed (worst case, every sign)",
    "signed": "thesis's deterministic run (signed)",
}


@dataclass(frozen=True)
class LimitVerdict:
    """One limit under one reading, for one tolerance set.

    Attributes
    ----------
    method : str
        ``statistical``, ``worst_case`` or ``signed``.
    output : str
        The limited output.
    margin : float
        Smallest ``(limit - value) / limit`` over the limit's window (>= 0: within).
    time_s : float
        Where it is smallest, s.
    value, limit : float
        The value there and the limit, report units (nmi, ft/s).
    unit : str
    probability : float or None
        Statistical: the required probability.
    achieved : float or None
        Statistical: the smallest exact probability over the window.
    """

    method: str
    output: str
    margin: float
    time_s: float
    value: float
    limit: float
    unit: str
    probability: float | None = None
    achieved: float | None = None

    @property
    def meets(self) -> bool:
        """Within the limit at every time (margin >= 0)."""
        return self.margin >= 0.0


def _values(problem: Any, li: int, tol: Any) -> tuple[Any, Any, Any, Any]:
    """(time, value, bound, probability or None) of limit ``li`` at SI tolerances ``tol``."""
    from linerr.allocate.evaluate import guaranteed_value, signed_value, statistical_radius, window

    lim = problem.limits[li]
    tb = problem.table_for(li)
    rows, L = window(tb, lim)
    prob = None
    if problem.method == "statistical" or lim.output == "cep":
        value, prob = statistical_radius(
            tb,
            lim,
            tol,
            problem.sigma_multiple,
            problem.position_probability,
            problem.velocity_probability,
        )
    elif problem.method == "worst_case":
        value = guaranteed_value(tb, lim, tol, problem.noise_sigma)[1]
    else:
        n_s = len(tb.sources)
        value = signed_value(tb, lim, tb.signs * tol[:n_s], tol[n_s:], problem.noise_sigma)
    return tb.time[rows], np.asarray(value), np.asarray(L), prob


def reading_verdicts(problem: Any, ratios: Any = None) -> list[LimitVerdict]:
    """Every limit of ``problem`` under its method, for group ratios ``ratios`` (default the
    nominal set, all 1).

    Parameters
    ----------
    problem : linerr.allocate.AllocationProblem
    ratios : array_like, optional
        Group ratios (tolerance / nominal), :attr:`AllocationProblem.groups` order.

    Returns
    -------
    list of LimitVerdict
    """
    from linerr.report.context import report_unit
    from linerr.units import to_unit

    x = np.ones(len(problem.groups)) if ratios is None else np.asarray(ratios, dtype=float)
    tol = problem.ratios_to_tolerances(x)
    p_req = {"v_north": problem.velocity_probability, "v_east": problem.velocity_probability}
    out = []
    for li, lim in enumerate(problem.limits):
        t, value, L, prob = _values(problem, li, tol)
        rel = (L - value) / L
        k = int(np.argmin(rel))
        unit = report_unit("horizontal_position" if lim.output == "cep" else lim.output)
        statistical = prob is not None
        out.append(
            LimitVerdict(
                method=problem.method if lim.output != "cep" else "statistical",
                output=lim.output,
                margin=float(rel[k]),
                time_s=float(t[k]),
                value=float(to_unit(value[k], unit)),
                limit=float(to_unit(L[k], unit)),
                unit=unit,
                probability=(
                    (
                        0.5
                        if lim.output == "cep"
                        else p_req.get(lim.output, problem.position_probability)
                    )
                    if statistical
                    else None
                ),
                achieved=float(np.min(prob)) if statistical else None,
            )
        )
    return out


def contributors(budget: Any, output: str, time_s: float, n: int = 3) -> list[tuple[str, float]]:
    """The ``n`` term groups with the largest share (%) of an output's variance at one time.

    Parameters
    ----------
    budget : ErrorBudget
    output : str
        ``v_north``, ``v_east``, ``horizontal_position`` or ``cep`` (both: north + east), or any
        linear output.
    time_s : float
        s (the nearest output instant is used).
    n : int
        How many.

    Returns
    -------
    list of (str, float)
        ``(group, percent)``, largest first.
    """
    from linerr.errormodel.layout import LINEAR_OUTPUTS
    from linerr.report.sections.budget import group_variances

    k = int(np.argmin(np.abs(np.asarray(budget.time) - time_s)))
    gv = group_variances(budget, k)
    idx = {o: i for i, o in enumerate(LINEAR_OUTPUTS)}
    rows = (
        [idx["north"], idx["east"]] if output in ("horizontal_position", "cep") else [idx[output]]
    )
    part = {g: float(sum(v[r] for r in rows)) for g, v in gv.items()}
    total = sum(part.values())
    ranked = sorted(part.items(), key=lambda kv: -kv[1])[:n]
    return [(g, 100.0 * v / total if total > 0 else 0.0) for g, v in ranked]
