"""The linear error model against closed-form stationary solutions (design.md, analytic cases)."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.linalg import expm

from linerr.earth import THESIS_EARTH
from linerr.errormodel import (
    INIT_SOURCES,
    LINEAR_OUTPUTS,
    STATE_LAYOUT,
    build_error_model,
    euler_rate_matrix,
    system_matrices,
)
from linerr.errormodel.model import _series, default_vertical
from linerr.errors import LinerrError
from linerr.propagate import propagate
from linerr.sensors import error_inputs, load_sensor_set
from tests.errormodel.synth import stationary

RTOL_CLOSED_FORM = 1e-6  # relative, against the peak of the closed form (1)


def _run(earth, duration=5000.0, **kw):
    tr = stationary(earth, duration=duration, **kw)
    model = build_error_model(tr)
    inputs = error_inputs(tr.delta_theta, tr.delta_v, tr.dt, load_sensor_set("thesis-laser"))
    return model, propagate(model, inputs)


def _check(num, ana):
    err = np.max(np.abs(num - ana)) / np.max(np.abs(ana))
    assert err <= RTOL_CLOSED_FORM, err


def test_level_accel_bias_schuler(still_earth):
    _, r = _run(still_earth)
    g = float(still_earth.gravity_n(0.0, 0.0)[2])
    ws = np.sqrt(g / still_earth.a)
    t = r.time
    b = r.value[r.column("accel.bias.x")]
    _check(r.at_tolerance("north", "accel.bias.x"), b / ws**2 * (1 - np.cos(ws * t)))
    b = r.value[r.column("accel.bias.y")]
    _check(r.at_tolerance("east", "accel.bias.y"), b / ws**2 * (1 - np.cos(ws * t)))


def test_level_gyro_bias_without_earth_rate(still_earth):
    _, r = _run(still_earth)
    g = float(still_earth.gravity_n(0.0, 0.0)[2])
    R = still_earth.a
    ws = np.sqrt(g / R)
    t = r.time
    eps = r.value[r.column("gyro.bias.x")]
    _check(r.at_tolerance("east", "gyro.bias.x"), R * eps * (t - np.sin(ws * t) / ws))
    eps = r.value[r.column("gyro.bias.y")]
    _check(r.at_tolerance("north", "gyro.bias.y"), -R * eps * (t - np.sin(ws * t) / ws))


@pytest.mark.parametrize("lat_deg", [0.0, 45.0, -30.0])
def test_earth_rate_coupled_psi(lat_deg):
    """psi' = -W x psi - eps at rest: closed form for each gyro-bias axis."""
    lat = np.radians(lat_deg)
    _, r = _run(THESIS_EARTH, duration=20000.0, lat=lat)
    t = r.time[:, None]
    W = THESIS_EARTH.rate
    w_hat = np.array([np.cos(lat), 0.0, -np.sin(lat)])
    for ax in "xyz":
        name = f"gyro.bias.{ax}"
        eps = np.zeros(3)
        eps["xyz".index(ax)] = r.value[r.column(name)]
        par = np.dot(eps, w_hat) * w_hat
        perp = eps - par
        psi = -(par * t + np.sin(W * t) / W * perp - (1 - np.cos(W * t)) / W * np.cross(w_hat, eps))
        num = r.state[:, STATE_LAYOUT.psi, r.column(name)] * r.value[r.column(name)]
        err = np.max(np.abs(num - psi)) / np.max(np.abs(psi))
        assert err <= RTOL_CLOSED_FORM, (name, err)


def test_initial_tilt_and_velocity(still_earth):
    tr = stationary(still_earth, duration=5000.0)
    model = build_error_model(tr)
    r = propagate(model, None, init_tolerances={"init.attitude": 1e-4, "init.velocity": 0.1})
    g = float(still_earth.gravity_n(0.0, 0.0)[2])
    R = still_earth.a
    ws = np.sqrt(g / R)
    t = r.time
    phi0 = 1e-4  # rad
    _check(r.at_tolerance("north", "init.attitude.pitch"), -R * phi0 * (1 - np.cos(ws * t)))
    _check(r.at_tolerance("east", "init.attitude.roll"), R * phi0 * (1 - np.cos(ws * t)))
    _check(r.at_tolerance("pitch", "init.attitude.pitch"), phi0 * np.cos(ws * t))
    v0 = 0.1  # m/s
    _check(r.at_tolerance("north", "init.velocity.north"), v0 / ws * np.sin(ws * t))
    _check(r.at_tolerance("east", "init.velocity.east"), v0 / ws * np.sin(ws * t))


def test_initial_conditions_reproduce_at_t0():
    """H(0) X(0) gives back each initial-condition error and nothing else."""
    tr = stationary(THESIS_EARTH, duration=10.0, lat=0.6, euler=(0.1, -0.2, 2.0))
    model = build_error_model(tr)
    Y0 = model.H[0] @ model.init_map
    rows = {
        "init.attitude.roll": "roll",
        "init.attitude.pitch": "pitch",
        "init.attitude.yaw": "yaw",
        "init.velocity.north": "v_north",
        "init.velocity.east": "v_east",
        "init.velocity.up": "v_up",
        "init.position.north": "north",
        "init.position.east": "east",
        "init.position.alt": "alt",
    }
    atol = 1e-12  # per unit (1)
    # the attitude-error vector of an initial Euler error de is -E(euler) de (dalpha(0) = 0)
    E = euler_rate_matrix(np.array([0.1, -0.2, 2.0]))
    att = {"att_n": 0, "att_e": 1, "att_d": 2}
    for j, src in enumerate(INIT_SOURCES):
        for i, out in enumerate(LINEAR_OUTPUTS):
            if out in ("lat", "lon"):
                continue
            if out in att:
                want = -E[att[out], j] if j < 3 else 0.0
            else:
                want = 1.0 if rows[src] == out else 0.0
            assert abs(Y0[i, j] - want) <= atol, (src, out, Y0[i, j])


def _random_dynamics(rng: np.random.Generator, K: int) -> np.ndarray:
    """``F`` of ``K`` random states: latitudes, altitudes to 10 km, wander angles, velocities of
    250 m/s and specific forces of 30 m/s^2 per axis (one sigma), a 20 s vertical channel."""
    return system_matrices(
        THESIS_EARTH,
        rng.uniform(-1.2, 1.2, K),
        rng.uniform(0, 1e4, K),
        rng.uniform(-3, 3, K),
        rng.normal(0, 250, (K, 3)),
        rng.normal(0, 30, (K, 3)),
        default_vertical(THESIS_EARTH, 20.0),
    )


def test_series_matches_expm():
    F = _random_dynamics(np.random.default_rng(3), 20)
    Phi, G0, TG1 = _series(F, n_cols=F.shape[1])
    for k in range(len(F)):
        ref = expm(F[k])
        assert_allclose(Phi[k], ref, rtol=0, atol=1e-12 * np.max(np.abs(ref)))
    # G0 m0 + G1 m1 is exact for a constant input: = int_0^T exp(F s) ds u
    n = F.shape[1]
    for k in range(3):
        aug = np.zeros((2 * n, 2 * n))
        aug[:n, :n] = F[k]
        aug[:n, n:] = np.eye(n)
        J0 = expm(aug)[:n, n:]  # T = 1
        got = G0[k] + TG1[k] * 0.5  # m0 = u T, m1 = u T^2 / 2 with T = 1
        assert_allclose(got, J0, rtol=0, atol=1e-12 * np.max(np.abs(J0)))


def test_series_equals_the_dense_powers():
    """The compiled series (products with A's nonzeros only) equals the dense numpy powers of
    the same sums to rounding (the dense products add zeros, and their summation order may
    differ): 1e-15 of each matrix's scale (measured 5.5e-19 here and 1.1e-16 on the thesis
    mission's 1,800 steps), on a model with the sparsity of the real one."""
    from linerr.errormodel.model import _SERIES_ORDER, _series_weights

    F = _random_dynamics(np.random.default_rng(8), 30)
    assert 25 <= int(np.count_nonzero(F[0])) <= 45  # sparse, as the real model
    w_phi, w_g0, w_g1 = _series_weights(_SERIES_ORDER)
    # the dense form, in the kernel's order of terms: I + A, I and A first, then A^2 .. A^8
    eye = np.broadcast_to(np.eye(11), F.shape)
    Phi, G0, TG1, P = eye + F, eye[..., :6].copy(), F[..., :6].copy(), F
    for p in range(2, _SERIES_ORDER + 1):
        P = P @ F
        Phi = Phi + P * w_phi[p]
        G0 = G0 + P[..., :6] * w_g0[p]
        TG1 = TG1 + P[..., :6] * w_g1[p]
    got = _series(F)
    for a, r in zip(got, (Phi, G0, TG1), strict=True):
        assert np.max(np.abs(a - r)) <= 1e-15 * np.max(np.abs(r))


def test_layout_names():
    assert STATE_LAYOUT.size == 11
    assert STATE_LAYOUT.index("alt") == 9
    with pytest.raises(LinerrError, match="state 'nope' does not exist"):
        STATE_LAYOUT.index("nope")


@pytest.mark.parametrize("rate", [0.0, -1.0, 7.0, float("nan")])
def test_bad_output_rate(rate, still_earth):
    tr = stationary(still_earth, duration=10.0)
    with pytest.raises(LinerrError, match="output_rate"):
        build_error_model(tr, output_rate=rate)


def test_too_short_trajectory(still_earth):
    tr = stationary(still_earth, duration=0.5)
    with pytest.raises(LinerrError, match="fewer than one output step"):
        build_error_model(tr, output_rate=1.0)


def test_output_rate_5hz_agrees_with_1hz(still_earth):
    """Inputs at the sensor rate: the propagation step does not change the answer."""
    tr = stationary(THESIS_EARTH, duration=600.0, lat=0.5, euler=(0.3, 0.1, 1.0))
    inputs = error_inputs(tr.delta_theta, tr.delta_v, tr.dt, load_sensor_set("thesis-laser"))
    r1 = propagate(build_error_model(tr, output_rate=1.0), inputs)
    r5 = propagate(build_error_model(tr, output_rate=5.0), inputs)
    a = r1.linear
    b = r5.linear[::5]
    scale = np.max(np.abs(a), axis=0)  # (output, source)
    # ignore responses that are round-off (< 1e-9 of the output's largest response)
    floor = 1e-9 * np.max(scale, axis=1, keepdims=True)
    rel = np.max(np.abs(a - b), axis=0) / np.maximum(scale, floor)
    assert np.max(rel) <= 1e-6


def test_used_samples_are_whole_output_steps() -> None:
    from linerr.errormodel.model import used_samples
    from linerr.errors import LinerrError

    assert used_samples(90_049, 50.0, 1.0) == 90_000
    assert used_samples(90_000, 50.0, 10.0) == 90_000
    with pytest.raises(LinerrError, match="must divide the sensor rate"):
        used_samples(90_000, 50.0, 3.0)
    with pytest.raises(LinerrError, match="fewer than one output step"):
        used_samples(49, 50.0, 1.0)
