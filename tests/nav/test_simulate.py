"""Analytic and behavioural tests of the nonlinear reference simulator (linerr.nav)."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

from linerr.earth import THESIS_EARTH, WGS84
from linerr.errors import LinerrError
from linerr.nav import BaroErrors, monte_carlo, simulate
from linerr.nav.simulate import resolve_selection
from linerr.vertical import VerticalChannel
from tests.nav.synthetic import (
    attitude_trajectory,
    snap_roll_trajectory,
    stationary_trajectory,
    with_increments,
)

# Non-rotating copy of the thesis sphere: the textbook Schuler formulas hold exactly (linearized)
E0 = dataclasses.replace(THESIS_EARTH, name="thesis-nonrotating", rate=0.0)
WS = float(E0.schuler_frequency(0.0, 0.0))  # rad/s
R0 = E0.a  # m
DEG_HR = np.pi / 180.0 / 3600.0  # rad/s per deg/hr


@pytest.mark.parametrize("algorithm", ["thesis", "exact"])
@pytest.mark.parametrize("earth", [THESIS_EARTH, WGS84])
def test_stationary_ideal_is_quiet(algorithm: str, earth) -> None:
    tr = stationary_trajectory(earth, lat=0.7, euler=(0.1, -0.05, 1.0), duration=1800.0)
    r = simulate(tr, algorithm=algorithm)
    assert r.time_s[-1] == pytest.approx(1800.0)
    tol_m = 1e-3  # m, 30 min
    tol_v = 1e-6  # m/s
    assert np.max(r.errors["horizontal_position"]) < tol_m
    for k in ("v_north", "v_east", "v_up"):
        assert np.max(np.abs(r.errors[k])) < tol_v


def _schuler_period(t: np.ndarray, x: np.ndarray) -> float:
    """Mean period from the upward zero crossings of x (linear interpolation)."""
    i = np.nonzero((x[:-1] < 0.0) & (x[1:] >= 0.0))[0]
    tc = t[i] - x[i] * (t[i + 1] - t[i]) / (x[i + 1] - x[i])
    return float(np.mean(np.diff(tc)))


@pytest.mark.parametrize("algorithm", ["thesis", "exact"])
def test_schuler_period(algorithm: str) -> None:
    period = 2.0 * np.pi / WS  # s, 84.3 min for R0 = 20,860,000 ft
    tr = stationary_trajectory(E0, duration=3.2 * period, sensor_rate=10.0)
    dv = tr.delta_v.copy()
    dv[:, 0] += 1e-3 * tr.dt  # 1e-3 m/s^2 north accelerometer bias
    r = simulate(with_increments(tr, tr.delta_theta, dv), algorithm=algorithm, output_rate=1.0)
    # v_north = (b/ws) sin(ws t): crosses zero upward at t = k * period
    measured = _schuler_period(r.time_s, -r.errors["v_north"] + 0.0 * r.time_s)
    rtol = 1e-3  # 0.1 %
    assert measured == pytest.approx(period, rel=rtol)
    assert period / 60.0 == pytest.approx(84.3, abs=0.1)  # min


@pytest.mark.parametrize("algorithm", ["thesis", "exact"])
def test_level_accelerometer_bias(algorithm: str) -> None:
    # north bias b, no earth rate: dN(t) = (b/ws^2)(1 - cos ws t), dv_N = (b/ws) sin ws t
    b = 1e-4 * 9.80665  # m/s^2
    tr = stationary_trajectory(E0, duration=2 * 2 * np.pi / WS)
    dv = tr.delta_v.copy()
    dv[:, 0] += b * tr.dt
    r = simulate(with_increments(tr, tr.delta_theta, dv), algorithm=algorithm)
    t = r.time_s
    north = r.errors["lat"] * R0
    rtol = 1e-3  # relative to the peak of the response
    pred = b / WS**2 * (1.0 - np.cos(WS * t))
    assert np.max(np.abs(north - pred)) <= rtol * np.max(pred)
    vpred = b / WS * np.sin(WS * t)
    assert np.max(np.abs(r.errors["v_north"] - vpred)) <= rtol * b / WS
    assert np.max(np.abs(r.errors["lon"])) * R0 < 1e-6 * np.max(pred)


@pytest.mark.parametrize("algorithm", ["thesis", "exact"])
def test_level_gyro_bias(algorithm: str) -> None:
    # north gyro bias eps, no earth rate: east error R eps (t - sin(ws t)/ws),
    # east tilt (roll for heading north) eps sin(ws t)/ws
    eps = 0.01 * DEG_HR  # rad/s
    tr = stationary_trajectory(E0, duration=2 * 2 * np.pi / WS)
    dth = tr.delta_theta.copy()
    dth[:, 0] += eps * tr.dt
    r = simulate(with_increments(tr, dth, tr.delta_v), algorithm=algorithm)
    t = r.time_s
    east = r.errors["lon"] * R0
    pred = R0 * eps * (t - np.sin(WS * t) / WS)
    rtol = 1e-3
    assert np.max(np.abs(east - pred)) <= rtol * np.max(np.abs(pred))
    roll_pred = eps * np.sin(WS * t) / WS
    assert np.max(np.abs(r.errors["roll"] - roll_pred)) <= 1e-2 * eps / WS


@pytest.mark.slow
def test_foucault_coupling_24h() -> None:
    # rotating earth, lat 45 deg, north accelerometer bias: the Schuler oscillation turns at the
    # vertical earth rate W sin L, so the east error grows as (b/ws^2) cos(ws t) sin(W sin(L) t)
    lat = np.radians(45.0)
    b = 1e-4 * 9.80665  # m/s^2
    tr = stationary_trajectory(THESIS_EARTH, lat=lat, duration=86400.0, sensor_rate=5.0)
    dv = tr.delta_v.copy()
    dv[:, 0] += b * tr.dt
    r = simulate(with_increments(tr, tr.delta_theta, dv), algorithm="exact", output_rate=0.1)
    ws = float(THESIS_EARTH.schuler_frequency(lat, 0.0))
    east = r.errors["lon"] * THESIS_EARTH.a * np.cos(lat)
    t = r.time_s
    wz = THESIS_EARTH.rate * np.sin(lat)
    late = t > 86400.0 - 2 * 2 * np.pi / ws  # the last two Schuler periods
    env_meas = np.max(np.abs(east[late]))
    env_pred = b / ws**2 * np.max(np.abs(np.sin(wz * t[late])))
    assert env_meas > 0.5 * b / ws**2  # clearly visible
    assert env_meas == pytest.approx(env_pred, rel=0.1)  # first-order Foucault envelope
    mid = np.abs(t - 6 * 3600.0) < 2 * np.pi / ws  # around 6 h the envelope is still growing
    env_mid = b / ws**2 * np.max(np.abs(np.sin(wz * t[mid])))
    assert np.max(np.abs(east[mid])) == pytest.approx(env_mid, rel=0.1)


@pytest.mark.parametrize("algorithm", ["thesis", "exact"])
def test_snap_roll_scale_factor_steps(algorithm: str) -> None:
    # a 5 ppm roll-gyro scale factor gives a roll step of 5e-6 * 360 deg = 0.0018 deg per
    # full roll, of opposite sign for the opposite roll (thesis p. 44)
    tr = snap_roll_trajectory(THESIS_EARTH, duration=45.0)
    ref = simulate(tr, algorithm=algorithm)
    dth = tr.delta_theta.copy()
    dth[:, 0] *= 1.0 + 5e-6
    r = simulate(with_increments(tr, dth, tr.delta_v), algorithm=algorithm)
    d_roll = np.degrees(r.errors["roll"] - ref.errors["roll"])
    atol_deg = 2e-5  # deg
    assert d_roll[5] == pytest.approx(0.0, abs=atol_deg)
    assert d_roll[20] == pytest.approx(0.0018, abs=atol_deg)  # after the first roll
    assert d_roll[40] == pytest.approx(0.0, abs=atol_deg)  # back after the opposite roll


def test_exact_beats_thesis_in_snap_rolls_and_coning() -> None:
    tr = snap_roll_trajectory(THESIS_EARTH, duration=45.0)
    ex = simulate(tr, algorithm="exact")
    th = simulate(tr, algorithm="thesis")
    assert np.max(np.abs(ex.errors["roll"])) < 1e-9  # rad
    assert np.max(np.abs(ex.errors["v_east"])) < 2e-5  # m/s
    assert np.max(np.abs(th.errors["roll"])) > 100 * np.max(np.abs(ex.errors["roll"]))
    # classic coning (half-angle a, rate w): plain increment sums drift at w (1 - cos a)
    a = np.radians(1.0)
    w = 2 * np.pi * 0.5

    def q_fn(t: np.ndarray) -> np.ndarray:
        one = np.ones_like(t)
        return np.stack(
            [
                np.cos(a / 2) * one,
                0 * t,
                np.sin(a / 2) * np.cos(w * t),
                np.sin(a / 2) * np.sin(w * t),
            ],
            axis=-1,
        )

    def w_fn(t: np.ndarray) -> np.ndarray:
        one = np.ones_like(t)
        return np.stack(
            [
                -2 * w * np.sin(a / 2) ** 2 * one,
                -w * np.sin(a) * np.sin(w * t),
                w * np.sin(a) * np.cos(w * t),
            ],
            axis=-1,
        )

    tr = attitude_trajectory(E0, q_fn, w_fn, duration=30.0)
    ex = simulate(tr, algorithm="exact")
    th = simulate(tr, algorithm="thesis-literal")  # no coning term
    drift = w * (1 - np.cos(a)) * 30.0  # rad, drift of a plain increment sum over 30 s
    assert np.max(np.abs(ex.errors["roll"])) < 1e-5 * drift
    assert np.max(np.abs(th.errors["roll"])) > 100 * np.max(np.abs(ex.errors["roll"]))


def test_result_export_is_json_ready() -> None:
    tr = stationary_trajectory(THESIS_EARTH, duration=20.0)
    r = simulate(tr, output_rate=1.0)
    d = r.to_dict()
    text = json.dumps(d)
    back = json.loads(text)
    assert back["time_s"][:3] == [0.0, 1.0, 2.0]
    assert set(back["errors"]) == set(r.errors)
    assert back["units"]["lat"] == "rad"
    rep = r.to_dict(units="report")
    assert rep["units"]["lat"] == "nmi"
    assert rep["units"]["v_north"] == "ft/s"
    with pytest.raises(ValueError, match="read-only"):
        r.errors["roll"][0] = 1.0


def test_baro_bias_moves_altitude_only() -> None:
    tr = stationary_trajectory(THESIS_EARTH, duration=1200.0)
    vc = VerticalChannel.from_time_constant(50.0, float(THESIS_EARTH.schuler_frequency()))
    r = simulate(tr, baro=BaroErrors(bias=10.0), vertical=vc)
    atol_m = 0.05  # m, after 24 time constants the altitude follows the baro bias
    assert r.errors["alt"][-1] == pytest.approx(10.0, abs=atol_m)
    # the only horizontal coupling is Coriolis on the transient vertical-velocity error
    # (2 W dv_up ~ 1e-5 m/s^2 for ~100 s at the equator): about a metre after 20 min
    assert np.max(r.errors["horizontal_position"]) < 3.0  # m


def test_bad_inputs() -> None:
    tr = stationary_trajectory(THESIS_EARTH, duration=10.0)
    with pytest.raises(LinerrError, match="algorithm = 'rk4' is not known"):
        simulate(tr, algorithm="rk4")
    with pytest.raises(LinerrError, match="output_rate = 3"):
        simulate(tr, output_rate=3.0)
    with pytest.raises(LinerrError, match="nav_rate = -5"):
        simulate(tr, nav_rate=-5.0)
    with pytest.raises(LinerrError, match="n_runs = 0"):
        monte_carlo(tr, None, 0, seed=1)
    with pytest.raises(LinerrError, match=r"baro\.noise"):
        BaroErrors(noise=-1.0)


def test_bad_sources_and_scales() -> None:
    from linerr.sensors import load_sensor_set

    sset = load_sensor_set("thesis-laser")
    tr = stationary_trajectory(THESIS_EARTH, duration=10.0)
    with pytest.raises(LinerrError, match=r"sensor source 'gyro\.bias\.w' does not exist"):
        simulate(tr, sset, only="gyro.bias.w")
    with pytest.raises(LinerrError, match="scale factor must be finite and >= 0"):
        simulate(tr, sset, scale=-0.5)
    with pytest.raises(LinerrError, match="scale factor must be finite and >= 0"):
        simulate(tr, sset, scale={"gyro": -1.0})
    with pytest.raises(LinerrError, match="mode = 'fuzzy'"):
        simulate(tr, sset, mode="fuzzy")
    names, factors = resolve_selection(sset, "gyro.bias", 0.5)
    assert names == ("gyro.bias.x", "gyro.bias.y", "gyro.bias.z")
    assert factors == dict.fromkeys(names, 0.5)


def test_scaled_sources_are_linear_for_small_terms() -> None:
    from linerr.sensors import load_sensor_set

    sset = load_sensor_set("thesis-laser")
    tr = stationary_trajectory(THESIS_EARTH, lat=0.6, duration=600.0)
    full = simulate(tr, sset, only="gyro.bias")
    half = simulate(tr, sset, only="gyro.bias", scale=0.5)
    assert full.sources == ("gyro.bias.x", "gyro.bias.y", "gyro.bias.z")
    rtol = 1e-3  # the response is linear in a small bias
    np.testing.assert_allclose(half.errors["yaw"][1:], 0.5 * full.errors["yaw"][1:], rtol=rtol)


def test_monte_carlo_reproducible_and_parallel() -> None:
    tr = stationary_trajectory(THESIS_EARTH, duration=300.0)
    calls: list[tuple[int, int]] = []
    kw = {"seed": 7, "baro": BaroErrors(noise=5.0)}
    a = monte_carlo(tr, None, 12, workers=1, progress=lambda d, n: calls.append((d, n)), **kw)
    b = monte_carlo(tr, None, 12, workers=2, **kw)
    assert a.histories["alt"].shape == (12, a.time_s.size)
    np.testing.assert_array_equal(a.histories["alt"], b.histories["alt"])
    assert calls[-1] == (12, 12)
    assert np.all(a.std["alt"][10:] > 0.0)
    json.dumps(a.to_dict(include_runs=True))


def test_monte_carlo_with_sensors_matches_single_runs() -> None:
    from linerr.sensors import load_sensor_set

    sset = load_sensor_set("thesis-laser")
    tr = stationary_trajectory(THESIS_EARTH, lat=0.5, duration=120.0)
    mc = monte_carlo(tr, sset, 4, seed=3, workers=2, only="gyro")
    seqs = np.random.SeedSequence(3).spawn(4)
    from linerr.nav.simulate import prepare_draw

    rng = np.random.Generator(np.random.SFC64(seqs[2]))  # linerr.nav.run_generator(3, 2)
    draw, _ = prepare_draw(sset, mode="random", rng=rng, only="gyro")
    one = simulate(tr, sset, draw, rng=rng)
    np.testing.assert_array_equal(mc.histories["yaw"][2], one.errors["yaw"])
