"""Constants and factors of the statistical allocation (linerr/allocate/probability.py)."""

from __future__ import annotations

import math

from scipy.special import erf, ndtri

from linerr.allocate.probability import DEFAULT_VELOCITY_PROBABILITY, axis_factor


def test_default_velocity_probability_is_scipys_erf() -> None:
    """math.erf (no scipy.special import when options are read) gives scipy's float exactly."""
    assert float(erf(1.0 / math.sqrt(2.0))) == DEFAULT_VELOCITY_PROBABILITY


def test_axis_factor_of_the_default_is_one_sigma() -> None:
    assert axis_factor(DEFAULT_VELOCITY_PROBABILITY) == float(
        ndtri(0.5 * (1.0 + DEFAULT_VELOCITY_PROBABILITY))
    )
    assert abs(axis_factor(DEFAULT_VELOCITY_PROBABILITY) - 1.0) < 1e-15
