"""Linear propagation: per-source deterministic responses, covariance, error budget, CEP.

Public API
----------
::

    error_budget(trajectory, sensor_set="thesis-laser", *, output_rate=1.0, vertical=None,
                 init_tolerances=None, inputs=None, alignment=None) -> ErrorBudget
        (.responses, .covariance, .case(name), .sensitivity(...), .thesis_tables(), .to_dict(...))
    propagate(model, inputs, *, init_tolerances=None, initial_state=None) -> Responses
        (.combine(only, scale), .per_unit(output, source), .at_tolerance(...), .final())
    propagate_covariance_budget(model, inputs, responses) -> Covariance
        (.sigma(only), .budget(), .horizontal(), .cep(), .cep_circular(), .cep_rate(), .state(k))
    sensitivity_table(responses, *, baseline, columns, factor=0.5, time, quantity)
        -> SensitivityTable
    cep(l1, l2), cep_from_covariance(P), cep_circular_approx(l1, l2), probability_within(r, l1, l2)
    alignment_map(trajectory, sensor_set, alignment) -> AlignmentMap
        (a stationary alignment's initial attitude errors per source, docs/alignment.md)
"""

from __future__ import annotations

from linerr.propagate.alignment import AlignmentMap, alignment_map
from linerr.propagate.budget import NAMED_CASES, ErrorBudget, error_budget, group_rows, to_units
from linerr.propagate.cep import cep, cep_circular_approx, cep_from_covariance, probability_within
from linerr.propagate.covariance import Covariance, propagate_covariance_budget
from linerr.propagate.responses import (
    Responses,
    build_source_table,
    named_combination,
    propagate,
)
from linerr.propagate.sensitivity import SensitivityTable, sensitivity_table
from linerr.propagate.sources import SourceTable, resolve_weights
from linerr.propagate.validity import (
    MAX_LINEAR_ANGLE,
    LinearityWarning,
    Validity,
    assess_validity,
)

__all__ = [
    "MAX_LINEAR_ANGLE",
    "NAMED_CASES",
    "AlignmentMap",
    "Covariance",
    "ErrorBudget",
    "LinearityWarning",
    "Responses",
    "SensitivityTable",
    "SourceTable",
    "Validity",
    "alignment_map",
    "assess_validity",
    "build_source_table",
    "cep",
    "cep_circular_approx",
    "cep_from_covariance",
    "error_budget",
    "group_rows",
    "named_combination",
    "probability_within",
    "propagate",
    "propagate_covariance_budget",
    "resolve_weights",
    "sensitivity_table",
    "to_units",
]
