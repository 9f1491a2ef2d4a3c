"""Validation: the linear model against the nonlinear simulator, Monte Carlo and closed forms.

Public API
----------
::

    run_validation(scenario, *, n_runs=1000, seeds=(1, 2, 3), durations=None, mc_duration=None,
                   confidence=0.99, include_10x=True, analytic=True, thesis=None, workers=2,
                   progress=None) -> ValidationResult      (.to_dict(units), .passed, .failures(),
                                                              .worst_nrms(), .mc_fraction(output))
    write_validation_report(result, out_dir, *, units="report") -> Path  (.md, .json, figures)
    build_cases(sensor_set) -> list[Case]; run_case(...)
    nrms, peak_diff, final_diff, compare, noise_floors
    chi2_sigma_band(n_runs, confidence=0.99) -> (lo, hi)
    compare_monte_carlo(mc, covariance, floors); variance_statistic(...),
    simultaneous_critical(columns, confidence)   (the simultaneous Monte Carlo test)
    run_analytic_cases(...), stationary_trajectory(...); thesis_claims(...)
"""

from __future__ import annotations

from linerr.validate.analytic import AnalyticResult, run_analytic_cases, stationary_trajectory
from linerr.validate.cases import CASE_KINDS, Case, CaseResult, build_cases, run_case
from linerr.validate.metrics import (
    NRMS_BAR,
    OUTPUT_CLASS,
    VALIDATION_OUTPUTS,
    Comparison,
    compare,
    final_diff,
    noise_floors,
    nrms,
    peak_diff,
)
from linerr.validate.montecarlo import (
    MC_BAR_OUTPUTS,
    McOutput,
    chi2_sigma_band,
    compare_monte_carlo,
    simultaneous_critical,
    variance_statistic,
)
from linerr.validate.report import write_validation_report
from linerr.validate.runner import ValidationResult, run_validation
from linerr.validate.thesis import ThesisClaim, thesis_claims

__all__ = [
    "CASE_KINDS",
    "MC_BAR_OUTPUTS",
    "NRMS_BAR",
    "OUTPUT_CLASS",
    "VALIDATION_OUTPUTS",
    "AnalyticResult",
    "Case",
    "CaseResult",
    "Comparison",
    "McOutput",
    "ThesisClaim",
    "ValidationResult",
    "build_cases",
    "chi2_sigma_band",
    "compare",
    "compare_monte_carlo",
    "final_diff",
    "noise_floors",
    "nrms",
    "peak_diff",
    "run_analytic_cases",
    "run_case",
    "run_validation",
    "simultaneous_critical",
    "stationary_trajectory",
    "thesis_claims",
    "variance_statistic",
    "write_validation_report",
]
