"""Tolerance allocation: the cheapest sensor tolerances that meet the spec, with proof.

Build an :class:`AllocationProblem` from a :class:`ResponseTable` (linear responses per unit
source) and a list of :class:`linerr.limits.Limit`; :meth:`AllocationProblem.solve` returns an
:class:`AllocationResult` (status, cost, tolerances, binding limits with their marginal costs,
comparison with the nominal and "all halved" sets, verification margins). See docs/allocation.md.
"""

from __future__ import annotations

import importlib
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from linerr.allocate.adapter import (
        Mission,
        ScenarioAllocation,
        allocate_missions,
        allocate_scenario,
        build_problem,
        monte_carlo_runs_needed,
        monte_carlo_verifier,
        nonlinear_verifier,
        response_table_from_budget,
        worst_case_signs,
    )
    from linerr.allocate.catalogue import Grade, allocate_catalogue
    from linerr.allocate.costs import COST_KINDS, DEFAULT_WEIGHT, CostModel
    from linerr.allocate.defaults import (
        DEFAULT_CEILING_RATIO,
        DEFAULT_DIRECTIONS,
        DEFAULT_FLOOR_RATIO,
        DEFAULT_NOISE_SIGMA,
        METHODS,
    )
    from linerr.allocate.grades import fit_catalogue_cost, load_grades, triad_catalogue
    from linerr.allocate.options import (
        AllocationOptions,
        parse_allocation_options,
        scenario_options,
    )
    from linerr.allocate.pareto import ParetoResult, pareto_sweep, plot_pareto
    from linerr.allocate.probability import (
        DEFAULT_POSITION_PROBABILITY,
        DEFAULT_VELOCITY_PROBABILITY,
        axis_factor,
        radial_factor,
    )
    from linerr.allocate.problem import (
        CEP_PER_DRMS,
        AllocationProblem,
        NonlinearRun,
        default_groups,
        describe_method,
        validate_limits,
    )
    from linerr.allocate.result import (
        AllocationResult,
        Binding,
        BoundBinding,
        Comparison,
        Exceedance,
        LimitPrice,
        LimitReading,
        Tolerance,
        Verification,
    )
    from linerr.allocate.synthetic import synthetic_table
    from linerr.allocate.table import HORIZONTAL_COMPONENTS, ResponseTable, match_group
    from linerr.limits import Limit

# Names are imported from their module on first use (PEP 562), so that ``from linerr.allocate
# import scenario_options`` (what ``linerr scenario check`` needs) does not import cvxpy.
_LAZY: dict[str, str] = {
    "AllocationOptions": "linerr.allocate.options",
    "AllocationProblem": "linerr.allocate.problem",
    "AllocationResult": "linerr.allocate.result",
    "Binding": "linerr.allocate.result",
    "BoundBinding": "linerr.allocate.result",
    "CEP_PER_DRMS": "linerr.allocate.problem",
    "COST_KINDS": "linerr.allocate.costs",
    "Comparison": "linerr.allocate.result",
    "CostModel": "linerr.allocate.costs",
    "DEFAULT_CEILING_RATIO": "linerr.allocate.defaults",
    "DEFAULT_DIRECTIONS": "linerr.allocate.defaults",
    "DEFAULT_FLOOR_RATIO": "linerr.allocate.defaults",
    "DEFAULT_NOISE_SIGMA": "linerr.allocate.defaults",
    "DEFAULT_POSITION_PROBABILITY": "linerr.allocate.probability",
    "DEFAULT_VELOCITY_PROBABILITY": "linerr.allocate.probability",
    "DEFAULT_WEIGHT": "linerr.allocate.costs",
    "Exceedance": "linerr.allocate.result",
    "Grade": "linerr.allocate.catalogue",
    "HORIZONTAL_COMPONENTS": "linerr.allocate.table",
    "Limit": "linerr.limits",
    "LimitPrice": "linerr.allocate.result",
    "LimitReading": "linerr.allocate.result",
    "METHODS": "linerr.allocate.defaults",
    "Mission": "linerr.allocate.adapter",
    "NonlinearRun": "linerr.allocate.problem",
    "ParetoResult": "linerr.allocate.pareto",
    "ResponseTable": "linerr.allocate.table",
    "ScenarioAllocation": "linerr.allocate.adapter",
    "Tolerance": "linerr.allocate.result",
    "Verification": "linerr.allocate.result",
    "allocate_catalogue": "linerr.allocate.catalogue",
    "allocate_missions": "linerr.allocate.adapter",
    "allocate_scenario": "linerr.allocate.adapter",
    "axis_factor": "linerr.allocate.probability",
    "build_problem": "linerr.allocate.adapter",
    "default_groups": "linerr.allocate.problem",
    "describe_method": "linerr.allocate.problem",
    "fit_catalogue_cost": "linerr.allocate.grades",
    "load_grades": "linerr.allocate.grades",
    "match_group": "linerr.allocate.table",
    "monte_carlo_runs_needed": "linerr.allocate.adapter",
    "monte_carlo_verifier": "linerr.allocate.adapter",
    "nonlinear_verifier": "linerr.allocate.adapter",
    "pareto_sweep": "linerr.allocate.pareto",
    "parse_allocation_options": "linerr.allocate.options",
    "plot_pareto": "linerr.allocate.pareto",
    "radial_factor": "linerr.allocate.probability",
    "response_table_from_budget": "linerr.allocate.adapter",
    "scenario_options": "linerr.allocate.options",
    "synthetic_table": "linerr.allocate.synthetic",
    "triad_catalogue": "linerr.allocate.grades",
    "validate_limits": "linerr.allocate.problem",
    "worst_case_signs": "linerr.allocate.adapter",
}

__all__ = [
    "CEP_PER_DRMS",
    "COST_KINDS",
    "DEFAULT_CEILING_RATIO",
    "DEFAULT_DIRECTIONS",
    "DEFAULT_FLOOR_RATIO",
    "DEFAULT_NOISE_SIGMA",
    "DEFAULT_POSITION_PROBABILITY",
    "DEFAULT_VELOCITY_PROBABILITY",
    "DEFAULT_WEIGHT",
    "HORIZONTAL_COMPONENTS",
    "METHODS",
    "AllocationOptions",
    "AllocationProblem",
    "AllocationResult",
    "Binding",
    "BoundBinding",
    "Comparison",
    "CostModel",
    "Exceedance",
    "Grade",
    "LimitPrice",
    "LimitReading",
    "Mission",
    "NonlinearRun",
    "ParetoResult",
    "ResponseTable",
    "ScenarioAllocation",
    "Tolerance",
    "Verification",
    "allocate",
    "allocate_catalogue",
    "allocate_missions",
    "allocate_scenario",
    "axis_factor",
    "build_problem",
    "default_groups",
    "describe_method",
    "fit_catalogue_cost",
    "load_grades",
    "match_group",
    "monte_carlo_runs_needed",
    "monte_carlo_verifier",
    "nonlinear_verifier",
    "pareto_sweep",
    "parse_allocation_options",
    "plot_pareto",
    "radial_factor",
    "response_table_from_budget",
    "scenario_options",
    "synthetic_table",
    "triad_catalogue",
    "validate_limits",
    "worst_case_signs",
]


def __getattr__(name: str) -> Any:
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'linerr.allocate' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))


def allocate(table: ResponseTable, limits: Sequence[Limit], **options: Any) -> AllocationResult:
    """Build an :class:`AllocationProblem` and solve it once (options as its constructor)."""
    from linerr.allocate.problem import AllocationProblem

    nonlinear = options.pop("nonlinear", None)
    problem = AllocationProblem(table, limits, **options)
    result = problem.solve()
    if nonlinear is not None and result.feasible:
        from dataclasses import replace

        result = replace(result, verified=problem.verify(result, nonlinear))
    return result
