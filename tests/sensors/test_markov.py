"""Exact Gauss-Markov samples of the simulator (linerr.sensors.markov)."""

from __future__ import annotations

import numpy as np
import pytest

from linerr.errors import LinerrError
from linerr.sensors.markov import markov_samples


def test_stationary_variance_and_correlation():
    rng = np.random.default_rng(4)
    n, m = 400, 20000
    d = 0.05
    b = markov_samples(np.full(m, 2.0), np.full((n, m), np.exp(-d)), rng.standard_normal((n, m)))
    # m independent sequences: at every sample the variance is sigma^2 = 4; the sample variance
    # of 20,000 normals has a relative standard error sqrt(2/m) = 1 %: 5 sigma is 5 %
    var = b.var(axis=1)
    assert np.all(np.abs(var / 4.0 - 1.0) < 5 * np.sqrt(2.0 / m))
    for lag in (1, 20, 100):
        rho = np.mean(b[:-lag] * b[lag:]) / 4.0
        assert rho == pytest.approx(np.exp(-d * lag), abs=5 / np.sqrt(m * (n - lag)) * 3)


def test_no_decorrelation_keeps_the_value():
    rng = np.random.default_rng(1)
    beta = np.ones((50, 2))
    beta[10:20, 1] = 0.5
    z = rng.standard_normal((50, 2))
    b = markov_samples(np.array([1.0, 3.0]), beta, z)
    assert np.all(b[:, 0] == b[0, 0])  # a vehicle at rest: a process in distance stands still
    assert b[0, 1] == 3.0 * z[0, 1]
    assert np.all(b[21:, 1] == b[21, 1])


def test_bad_inputs():
    z = np.zeros((5, 2))
    with pytest.raises(LinerrError, match="must be"):
        markov_samples(np.ones(3), np.ones((5, 2)), z)
    with pytest.raises(LinerrError, match="finite and >= 0"):
        markov_samples(np.array([1.0, -1.0]), np.ones((5, 2)), z)
    with pytest.raises(LinerrError, match=r"\[0, 1\]"):
        markov_samples(np.ones(2), np.full((5, 2), 1.5), z)
