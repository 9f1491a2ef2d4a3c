"""The baro reference's error terms (linerr.baro): parsing, the nonlinear reference, the inputs."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from linerr.baro import (
    BARO_SOURCES,
    BaroErrors,
    corrupted_reference,
    parse_baro,
    reference_error_per_unit,
)
from linerr.errors import LinerrError


def test_parse_baro_units_and_defaults() -> None:
    b = parse_baro(
        {"bias": "30 ft", "scale_factor": "0.2 %", "reference_altitude": "1000 ft", "lag": "0.5 s"}
    )
    assert b is not None
    assert b.bias == pytest.approx(30 * 0.3048, rel=1e-12)
    assert b.scale_factor == pytest.approx(2e-3, rel=1e-12)
    assert b.reference_altitude == pytest.approx(304.8, rel=1e-12)
    assert b.lag == 0.5
    assert b.noise == 0.0
    assert tuple(b.tolerances) == BARO_SOURCES
    assert parse_baro({}) is None
    assert parse_baro(None) is None
    assert tuple(parse_baro({"bias": "10 m"}).tolerances) == ("baro.bias.alt",)


@pytest.mark.parametrize(
    ("table", "match"),
    [
        ({"bias": 30}, r"baro\.bias = 30 is not allowed; give a number with its unit"),
        ({"lag": "-1 s"}, r"baro\.lag = \"-1 s\" is not allowed; it must be >= 0"),
        ({"bias": "-30 ft"}, r"baro\.bias = \"-30 ft\" is not allowed; it must be >= 0"),
        ({"lag": "3 m"}, r"baro\.lag"),
        ({"bias": "3 s"}, r"baro\.bias"),
        ({"offset": "3 m"}, r"baro\.offset: unknown key; allowed bias, scale_factor"),
        ({"scale_factor": "50 %"}, r"baro\.scale_factor = \"50 %\" is implausibly large"),
        ({"lag": "10 min"}, r"baro\.lag = \"10 min\" is implausibly large"),
    ],
)
def test_parse_baro_refuses(table: dict, match: str) -> None:
    with pytest.raises(LinerrError, match=match):
        parse_baro(table)


def test_baro_errors_refuses_bad_values() -> None:
    with pytest.raises(LinerrError, match=r"baro\.lag = -0\.1 s is not allowed; it must be >= 0"):
        BaroErrors(lag=-0.1)
    with pytest.raises(LinerrError, match=r"baro\.noise = -1\.0 m is not allowed"):
        BaroErrors(noise=-1.0)
    with pytest.raises(LinerrError, match=r"baro\.bias = nan m is not allowed; it must be finite"):
        BaroErrors(bias=float("nan"))
    with pytest.raises(LinerrError, match=r"baro\.scale_factor = '1' .*finite"):
        BaroErrors(scale_factor="1")  # type: ignore[arg-type]


def test_reference_bias_and_scale_factor_exact() -> None:
    h = np.linspace(100.0, 3000.0, 50)
    ref = corrupted_reference(h, 0.0, 0.2, BaroErrors(bias=7.0, scale_factor=1e-3))
    assert_allclose(ref, h + 7.0 + 1e-3 * h, rtol=0, atol=1e-12)
    b = BaroErrors(scale_factor=1e-3, reference_altitude=500.0)
    assert_allclose(corrupted_reference(h, 0.0, 0.2, b) - h, 1e-3 * (h - 500.0), atol=1e-12)


def test_lag_of_a_constant_climb_is_rate_times_tau() -> None:
    # h = h0 + r t: the first-order lag started in steady state reads h - r tau at every epoch
    # (the first-order-hold discretization is exact for a ramp)
    r, tau, T = 12.5, 0.8, 0.2
    t = np.arange(400) * T
    h = 1000.0 + r * t
    ref = corrupted_reference(h, r, T, BaroErrors(lag=tau))
    assert_allclose(ref - h, -r * tau, rtol=0, atol=1e-9)
    per = reference_error_per_unit(h, np.full_like(h, r), 0.0)
    assert_allclose(per["baro.lag.alt"] * tau, ref - h, atol=1e-9)


def test_lag_follows_a_step_with_its_time_constant() -> None:
    tau, T = 2.0, 0.2
    h = np.r_[np.zeros(1), np.full(200, 10.0)]
    ref = corrupted_reference(h, 0.0, T, BaroErrors(lag=tau))
    # a step seen as a ramp over the first interval: the exact response of 1/(tau s + 1) to it
    t = np.arange(1, 201) * T
    exact = 10.0 * (1.0 - (tau / T) * (1.0 - np.exp(-T / tau)) * np.exp(-(t - T) / tau))
    assert_allclose(ref[1:], exact, rtol=1e-12)


def test_subset_and_random() -> None:
    b = BaroErrors(bias=5.0, scale_factor=1e-3, reference_altitude=10.0, lag=0.5, noise=1.0)
    s = b.subset(["baro.lag.alt"], 0.5)
    assert (s.bias, s.scale_factor, s.lag, s.noise, s.reference_altitude) == (
        0.0,
        0.0,
        0.25,
        0.0,
        10.0,
    )
    draws = np.array(
        [
            [d.bias, d.scale_factor]
            for d in (b.random(np.random.default_rng(i)) for i in range(4000))
        ]
    )
    # N(0, tol^2): the sample sd within 5 % of the tolerance (4000 draws: sd of s/sigma ~ 1.1 %)
    assert_allclose(draws.std(axis=0), [5.0, 1e-3], rtol=0.05)
    assert b.random(np.random.default_rng(1)).lag == 0.5
