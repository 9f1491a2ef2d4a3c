"""The report's sections, one module per section; shared helpers in :mod:`.common`.

Each builder takes the shared :class:`~linerr.report.context.Context`, computes its numbers,
draws its figures and returns a :class:`~linerr.report.document.Section`; the numbers it prints
go to ``ctx.data`` (exported to ``data/report.json``). Builders share runs through the context's
caches (one trajectory, one budget, one Monte Carlo, one allocation per report).
"""

from __future__ import annotations

from linerr.report.sections.alignment import second_answer_section, wants_second_answer
from linerr.report.sections.allocation import allocation_section
from linerr.report.sections.budget import budget_section
from linerr.report.sections.common import (
    SCHULER_PERIOD_S,
    chosen_times,
    deterministic_selection,
    limit_bounds,
    term_groups,
)
from linerr.report.sections.conclusions import conclusions_section
from linerr.report.sections.monte_carlo import monte_carlo_section
from linerr.report.sections.scenario import scenario_section
from linerr.report.sections.schuler import gyro_types_section, schuler_section
from linerr.report.sections.sensitivity import sensitivity_section
from linerr.report.sections.structure import structure_section
from linerr.report.sections.suite import suite_section
from linerr.report.sections.summary import summary_section
from linerr.report.sections.thesis_figures import thesis_figures_section
from linerr.report.sections.validation import validation_section

__all__ = [
    "SCHULER_PERIOD_S",
    "allocation_section",
    "budget_section",
    "chosen_times",
    "conclusions_section",
    "deterministic_selection",
    "gyro_types_section",
    "limit_bounds",
    "monte_carlo_section",
    "scenario_section",
    "schuler_section",
    "second_answer_section",
    "sensitivity_section",
    "structure_section",
    "suite_section",
    "summary_section",
    "term_groups",
    "thesis_figures_section",
    "validation_section",
    "wants_second_answer",
]
