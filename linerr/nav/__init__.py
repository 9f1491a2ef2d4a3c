"""Nonlinear reference strapdown simulator (local-level wander-azimuth mechanization).

Public API: :func:`simulate` (one run), :func:`monte_carlo` (many random runs on a local pool),
the Monte Carlo engine that :mod:`linerr.scaleout` and the validation build on (:func:`make_job`,
:func:`run_chunk`, :func:`run_seed`, :func:`run_generator`, :class:`MonteCarloJob`,
:class:`MonteCarloChunk`, :class:`LightTrajectory`), the result objects
:class:`SimulationResult` and :class:`MonteCarloResult`, and the stationary alignment
(:func:`align_stationary`, :func:`aligned_attitude`, docs/alignment.md). The baro reference's
errors (``baro=`` of :func:`simulate`) are :class:`linerr.baro.BaroErrors` (also importable
from here, as before).
"""

from __future__ import annotations

from linerr.baro import BaroErrors as BaroErrors  # documented in linerr.baro
from linerr.nav.align import align_stationary, aligned_attitude
from linerr.nav.montecarlo import (
    DEFAULT_WORKERS,
    LightTrajectory,
    MonteCarloChunk,
    MonteCarloJob,
    make_job,
    monte_carlo,
    run_chunk,
    run_generator,
    run_seed,
)
from linerr.nav.result import (
    EULER_PITCH_LIMIT,
    OUTPUT_NAMES,
    SI_UNITS,
    MonteCarloResult,
    SimulationResult,
)
from linerr.nav.simulate import (
    ALGORITHMS,
    DEFAULT_NAV_RATE,
    DEFAULT_VERTICAL_TIME_CONSTANT,
    EXACT_SENSOR_RATE,
    default_vertical,
    resolve_selection,
    simulate,
)

__all__ = [
    "ALGORITHMS",
    "DEFAULT_NAV_RATE",
    "DEFAULT_VERTICAL_TIME_CONSTANT",
    "DEFAULT_WORKERS",
    "EULER_PITCH_LIMIT",
    "EXACT_SENSOR_RATE",
    "OUTPUT_NAMES",
    "SI_UNITS",
    "LightTrajectory",
    "MonteCarloChunk",
    "MonteCarloJob",
    "MonteCarloResult",
    "SimulationResult",
    "align_stationary",
    "aligned_attitude",
    "default_vertical",
    "make_job",
    "monte_carlo",
    "resolve_selection",
    "run_chunk",
    "run_generator",
    "run_seed",
    "simulate",
]
