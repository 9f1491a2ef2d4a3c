"""Covariance and budget: additivity over independent sources, PSD, random walk, quantization."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from linerr.earth import THESIS_EARTH
from linerr.errormodel import OUTPUT_NAMES
from linerr.propagate import error_budget
from tests.errormodel.synth import stationary


@pytest.fixture(scope="module")
def budget():
    tr = stationary(THESIS_EARTH, duration=1200.0, lat=0.6, euler=(0.1, 0.05, 2.5))
    return error_budget(tr, "thesis-laser", init_tolerances={"init": 1e-3})


def test_covariance_of_a_sum_is_the_sum(budget):
    cov = budget.covariance
    a = cov.variances(["gyro.bias", "gyro.random_walk"])
    b = cov.variances("accel")
    both = cov.variances(["gyro.bias", "gyro.random_walk", "accel"])
    for o in OUTPUT_NAMES:
        assert_allclose(both[o], a[o] + b[o], rtol=1e-12, atol=0)
    # the constant part equals the deterministic responses squared
    r = budget.responses
    s = r.column("gyro.misalignment.xz")
    tol = r.sources.tolerance[r.sources.index("gyro.misalignment.xz")]
    var = cov.variances("gyro.misalignment.xz")["v_east"]
    assert_allclose(var, (r.per_unit("v_east", "gyro.misalignment.xz") * tol) ** 2, rtol=1e-13)
    assert s >= 0


def test_state_covariance_symmetric_psd(budget):
    cov = budget.covariance
    for k in (0, len(cov.time) // 2, -1):
        P = cov.state(k)
        assert_allclose(P, P.T, rtol=0, atol=0)
        d = np.sqrt(np.maximum(np.diag(P), 1e-300))
        corr = P / np.outer(d, d)
        assert np.min(np.linalg.eigvalsh(corr)) >= -1e-9


def test_white_covariance_psd(budget):
    cov = budget.covariance
    for i in range(len(cov.white_names)):
        P = cov.white_state[i, -1]
        d = np.sqrt(np.maximum(np.diag(P), 1e-300))
        lam = np.linalg.eigvalsh(P / np.outer(d, d))
        assert lam.min() >= -1e-9


def test_random_walk_sigma_is_arw_sqrt_t(still_earth):
    tr = stationary(still_earth, duration=2000.0)
    b = error_budget(tr, "thesis-laser")
    cov = b.covariance
    name = "gyro.random_walk.z"
    arw = b.responses.sources.tolerance[b.responses.sources.index(name)]
    sig = cov.sigma(name)["yaw"]
    t = cov.time
    assert_allclose(sig[1:], arw * np.sqrt(t[1:]), rtol=1e-9)


def test_quantization_of_an_axis_that_never_moves_is_zero(still_earth):
    # at rest on a still earth the gyros sense nothing: the counter never reaches a pulse, the
    # quantization error is exactly zero whatever the start (the approximate split would say
    # w^2/6)
    tr = stationary(still_earth, duration=200.0)
    b = error_budget(tr, "thesis-laser")
    assert np.all(b.covariance.sigma("gyro.quantization")["yaw"] == 0.0)


def test_quantization_is_bounded_with_the_exact_variance(still_earth):
    # at rest on the rotating earth (45 deg) the z gyro moves 6.2 pulses/s: the yaw error of its
    # quantization is the sawtooth of the accumulated angle, variance w^2 f (1 - f) at phase f,
    # w^2/6 on average; not a random walk. Heading errors at rest drive nothing else to first
    # order except the slow earth-rate coupling (1e-3 over 200 s). Modes 1..8 with the tail
    # continued: the time average within 2 % of w^2/6 (the tail's share is 7.6 %, its error a
    # fraction of that)
    from linerr.earth import THESIS_EARTH

    tr = stationary(THESIS_EARTH, duration=200.0, lat=np.pi / 4)
    b = error_budget(tr, "thesis-laser")
    name = "gyro.quantization.z"
    w = b.responses.sources.tolerance[b.responses.sources.index(name)]
    var = b.covariance.variances(name)["yaw"]
    assert np.max(np.sqrt(var)) < w  # below one pulse at every instant
    assert np.mean(var[10:]) == pytest.approx(w**2 / 6.0, rel=0.02)
    assert var[0] == 0.0  # the navigator starts at truth


def test_budget_and_cep(budget):
    cov = budget.covariance
    bud = cov.budget()
    total = sum(v["v_north"] ** 2 for v in bud.values())
    assert total == pytest.approx(cov.variances()["v_north"][-1], rel=1e-12)
    c = cov.cep()
    P = cov.horizontal()
    lam = np.linalg.eigvalsh(P[-1])
    assert np.sqrt(lam[1]) * 0.6744 <= c[-1] <= np.sqrt(lam[1]) * 1.1775 + 1e-12
    rate = cov.cep_rate()
    assert rate[0] == 0.0
    assert rate[-1] == pytest.approx(c[-1] / (cov.time[-1] - cov.time[0]))
    assert np.all(cov.cep_circular() >= 0)
