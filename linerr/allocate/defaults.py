"""The allocation problem's constraint forms and default settings (plain constants).

Kept apart from :mod:`linerr.allocate.problem` so that reading and checking a scenario's
``[allocation]`` table (:mod:`linerr.allocate.options`) does not import the optimizer (cvxpy).
"""

from __future__ import annotations

__all__ = [
    "DEFAULT_CEILING_RATIO",
    "DEFAULT_DIRECTIONS",
    "DEFAULT_FLOOR_RATIO",
    "DEFAULT_NOISE_SIGMA",
    "METHODS",
]

METHODS: tuple[str, ...] = ("statistical", "worst_case", "signed")
"""Constraint forms: probabilistic (default), guaranteed for every sign, thesis replication."""

DEFAULT_FLOOR_RATIO = 0.01
"""Default technology floor of every decision group, as tolerance / nominal (100x tighter)."""

DEFAULT_CEILING_RATIO = 1.0
"""Default ceiling: never looser than nominal (raise it to let the optimizer loosen sources)."""

DEFAULT_DIRECTIONS = 64
"""N, directions over the full circle of the horizontal rows: tightening cos(pi/64) = 0.9988."""

DEFAULT_NOISE_SIGMA = 3.0
"""k of the k-sigma white-noise allowance of the deterministic methods (99.7 % per axis)."""
