"""Gauss-Markov sources in the covariance: discretisation, stationarity, the Schuler loop."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.integrate import solve_ivp
from scipy.linalg import expm

from linerr.errormodel.layout import LINEAR_OUTPUTS
from linerr.errors import LinerrError
from linerr.gravity import GravityDisturbance, gravity_inputs
from linerr.propagate import error_budget
from linerr.propagate.markov import markov_contributions, markov_step_noise
from linerr.sensors import SensorSet, SourceSpec
from tests.errormodel.synth import stationary

DEG_HR = np.pi / 180.0 / 3600.0  # rad/s per deg/hr


def _van_loan(x: float, h: float, sigma: float) -> np.ndarray:
    """Exact discrete noise of [y; b], y' = b, b' = -a b + w, E[w w] = 2 sigma^2 a (a = x/h)."""
    a = x / h
    A = np.array([[0.0, 1.0], [0.0, -a]])
    BQB = np.array([[0.0, 0.0], [0.0, 2.0 * sigma**2 * a]])
    M = np.zeros((4, 4))
    M[:2, :2] = -A
    M[:2, 2:] = BQB
    M[2:, 2:] = A.T
    E = expm(M * h)
    Phi = E[2:, 2:].T
    return Phi @ E[:2, 2:]


@pytest.mark.parametrize("x", [1e-9, 1e-5, 3e-4, 2e-2, 0.3, 1.0, 4.0])
def test_shaping_state_noise_is_exact_discretisation(x):
    """Q_bb over a step = the Van Loan discretisation of b' = -b/tau + w, q = 2 sigma^2/tau."""
    h, sigma, m = 0.7, 3.0, 35
    Q_bb = markov_step_noise(np.full((1, m), x / m), sigma)[0][0]
    assert_allclose(Q_bb, _van_loan(x, h, sigma)[1, 1], rtol=1e-12)


def test_held_sums_match_brute_force():
    """Q_yb, Q_yy against the explicit linear map from the sample noises to (sum_i b_i, b_m)."""
    rng = np.random.default_rng(3)
    d = rng.uniform(0.0, 0.2, (2, 7))
    d[1, 2:5] = 0.0  # a vehicle standing still for part of the step
    sigma = 1.7
    Q_bb, Q_yb, Q_yy = markov_step_noise(d, sigma)
    for k in range(2):
        beta = np.exp(-d[k])
        m = len(beta)
        # b_i = sum_l M[i, l] nu_l (i = 0..m, b_0 carries no new noise)
        M = np.zeros((m + 1, m))
        for i in range(1, m + 1):
            M[i] = beta[i - 1] * M[i - 1]
            M[i, i - 1] += 1.0
        var = sigma**2 * (1.0 - beta**2)
        y = M[:m].sum(axis=0)
        assert_allclose(Q_bb[k], np.sum(var * M[m] ** 2), rtol=1e-12)
        assert_allclose(Q_yb[k], np.sum(var * M[m] * y), rtol=1e-12)
        assert_allclose(Q_yy[k], np.sum(var * y**2), rtol=1e-12)


def test_held_sums_tend_to_continuous_process():
    """Many samples per step: the held sums tend to the continuous Gram integrals."""
    h, sigma, x, m = 1.0, 2.0, 0.5, 4000
    dt = h / m
    _, Q_yb, Q_yy = markov_step_noise(np.full((1, m), x / m), sigma)
    Q = _van_loan(x, h, sigma)
    # y = sum b_i is the integral / dt; the held process differs by O(1/m)
    assert_allclose(Q_yb[0] * dt, Q[0, 1], rtol=2.0 / m)
    assert_allclose(Q_yy[0] * dt**2, Q[0, 0], rtol=2.0 / m)


def test_step_noise_without_motion_is_zero():
    zero = markov_step_noise(np.zeros((1, 5)), 1.0)
    assert all(float(v[0]) == 0.0 for v in zero)


def test_step_noise_rejects_negative_decorrelation():
    with pytest.raises(LinerrError, match="finite and >= 0"):
        markov_step_noise(np.array([[-1e-3]]), 1.0)


def _gm_set(name: str, sigma: float, tau: float) -> SensorSet:
    return SensorSet("gm", (SourceSpec(name, sigma, correlation_time=tau),))


def test_shaping_state_stays_stationary(still_earth):
    from linerr.sensors import error_inputs

    traj = stationary(still_earth, duration=300.0)
    sigma = 0.5 * DEG_HR
    sset = _gm_set("gyro.bias_instability.x", sigma, 60.0)
    b = error_budget(traj, sset)
    inputs = error_inputs(traj.delta_theta, traj.delta_v, traj.dt, sset)
    (c,) = markov_contributions(b.model, inputs)
    assert_allclose(c.shaping, sigma**2, rtol=1e-12)  # exact discretisation


def _schuler_lyapunov(g: float, R: float, sigma: float, tau: float, t: np.ndarray) -> np.ndarray:
    """Independent model: tilt psi' = -b, v' = -g psi - (g/R) e, e' = v, b' = -b/tau + w;
    the continuous Lyapunov equation integrated by solve_ivp; returns var(e) at t."""
    A = np.array(
        [[0.0, 0.0, 0.0, -1.0], [-g, 0.0, -g / R, 0.0], [0.0, 1.0, 0.0, 0.0], [0, 0, 0, -1 / tau]]
    )
    BQB = np.zeros((4, 4))
    BQB[3, 3] = 2.0 * sigma**2 / tau
    P0 = np.zeros((4, 4))
    P0[3, 3] = sigma**2

    def rhs(_t: float, p: np.ndarray) -> np.ndarray:
        P = p.reshape(4, 4)
        return (A @ P + P @ A.T + BQB).ravel()

    sol = solve_ivp(rhs, (0.0, t[-1]), P0.ravel(), t_eval=t, rtol=1e-11, atol=1e-30)
    return np.asarray(sol.y.reshape(4, 4, -1)[2, 2])


@pytest.mark.parametrize("tau", [30.0, 600.0])
def test_gm_gyro_bias_drives_schuler_loop(still_earth, tau):
    """A level, resting INS without earth rate: the east position variance of a north-axis GM
    gyro bias against an independent high-accuracy integration of the Lyapunov equation."""
    traj = stationary(still_earth, duration=3000.0)
    sigma = 0.1 * DEG_HR  # small enough for the linear model's validity check
    b = error_budget(traj, _gm_set("gyro.bias_instability.x", sigma, tau))
    t = b.time
    var = b.covariance.variances()["east"]
    g = float(np.linalg.norm(still_earth.gravity_n(0.0, 0.0)))
    R = float(still_earth.radii(0.0)[1])
    ref = _schuler_lyapunov(g, R, sigma, tau, t)
    sel = t >= 300.0
    # the within-step noise is spread along the step's mean input direction (markov module);
    # measured 2.3e-5 at the 1 s step (it falls as step^2: 9e-7 at 0.2 s, whatever the sensor
    # rate), the reference's own tolerance is 1e-11
    assert_allclose(np.sqrt(var[sel]), np.sqrt(ref[sel]), rtol=1e-4)
    # the other horizontal channel and the attitude about east see nothing
    assert np.max(b.covariance.variances()["north"]) < 1e-20 * np.max(var)


def test_gm_limits_constant_and_white(still_earth):
    """tau >> T: the GM bias acts as a random constant of one sigma; tau << T: as a white
    rate noise of density sigma sqrt(2 tau) (an angle random walk)."""
    traj = stationary(still_earth, duration=600.0)
    sigma = 1.0 * DEG_HR
    gm = error_budget(traj, _gm_set("gyro.bias_instability.x", sigma, 1e9))
    const = error_budget(traj, SensorSet("c", (SourceSpec("gyro.bias.x", sigma),)))
    e_gm = gm.covariance.sigma()["east"][1:]
    e_c = const.covariance.sigma()["east"][1:]
    assert_allclose(e_gm, e_c, rtol=1e-5)  # tau = 1e9 s: exp(-600/1e9) - 1 ~ 6e-7
    tau = 2.0
    gm = error_budget(traj, _gm_set("gyro.bias_instability.x", sigma, tau))
    arw = SourceSpec("gyro.random_walk.x", sigma * np.sqrt(2.0 * tau))
    white = error_budget(traj, SensorSet("w", (arw,)))
    t = gm.time
    sel = t >= 300.0
    # the GM's lag behind the white noise is of relative size tau / t (<= 0.7 %)
    ratio = gm.covariance.sigma()["east"][sel] / white.covariance.sigma()["east"][sel]
    assert np.all(np.abs(ratio - 1.0) < 2.0 * tau / t[sel])


def test_gravity_at_rest_is_a_constant(still_earth):
    """Standing still, a process in distance does not decorrelate: the deflection acts as a
    random constant tilt of the specific force, -gamma xi."""
    traj = stationary(still_earth, duration=600.0)
    dist = GravityDisturbance(deflection=5.0 / 206264.806, deflection_distance=37040.0)
    b = error_budget(traj, SensorSet("none", ()), gravity=dist)
    grav = gravity_inputs(traj, dist)
    assert np.all(grav.distance == 0.0)
    const = error_budget(
        traj, SensorSet("c", (SourceSpec("accel.bias.x", 9.80665 * 5.0 / 206264.806),))
    )
    # north deflection = accelerometer-bias-like north input of magnitude gamma xi
    s_g = np.sqrt(b.covariance.variance_at(-1)[LINEAR_OUTPUTS.index("north")])
    s_c = const.covariance.sigma()["north"][-1]
    i = b.covariance.names.index("gravity.deflection.north")
    assert_allclose(s_g[i], s_c, rtol=1e-12)


def test_budget_rows_and_sensitivity(still_earth):
    traj = stationary(still_earth, duration=300.0)
    sset = _gm_set("accel.bias_instability.y", 100e-6 * 9.80665, 120.0)
    b = error_budget(traj, sset)
    assert b.responses.sources.kinds[b.responses.sources.index("accel.bias_instability.y")] == (
        "gauss_markov"
    )
    row = b.covariance.budget()["accel.bias_instability.y"]
    assert row["v_east"] > 0.0
    assert_allclose(row["v_east"], b.covariance.sigma()["v_east"][-1], rtol=1e-12)
    # the variance scales with sigma^2: halving sigma halves every one-sigma value
    table = b.sensitivity(baseline="accel", factor=0.5, quantity="sigma")
    col = table.columns.index("accel.bias_instability")
    assert_allclose(table.percent[table.outputs.index("v_east"), col], -50.0, atol=1e-9)
    with pytest.raises(LinerrError, match="without a deterministic response"):
        b.responses.column("accel.bias_instability.y")


def test_sensor_model_and_gravity_superpose(still_earth):
    traj = stationary(still_earth, duration=200.0)
    sset = _gm_set("gyro.bias_instability.y", 0.3 * DEG_HR, 50.0)
    dist = GravityDisturbance(anomaly=30e-5, anomaly_distance=37040.0)
    both = error_budget(traj, sset, gravity=dist).covariance
    one = error_budget(traj, sset).covariance
    grav = error_budget(traj, None, gravity=dist).covariance
    assert_allclose(
        both.variances()["alt"], one.variances()["alt"] + grav.variances()["alt"], rtol=1e-12
    )


def test_initial_correlation_hook(still_earth):
    """``initial``: the error state starts at ``x0 b_0`` (e.g. an alignment's tilt from the bias
    it sees). With tau = 1e12 s the process is a random constant, so the covariance is that of
    the constant bias's response plus ``x0``'s free response, exactly."""
    from linerr.sensors import error_inputs

    traj = stationary(still_earth, duration=600.0)
    sigma = 0.2 * DEG_HR
    sset = SensorSet(
        "c",
        (
            SourceSpec("gyro.bias.x", sigma),
            SourceSpec("gyro.bias_instability.x", sigma, correlation_time=1e12),
        ),
    )
    b = error_budget(traj, sset)
    inputs = error_inputs(traj.delta_theta, traj.delta_v, traj.dt, sset)
    c = -1500.0  # s: initial roll error per unit bias (rad per rad/s)
    x0 = c * b.model.init_map[:, 0]  # init.attitude.roll column
    (contribution,) = markov_contributions(b.model, inputs, initial={"gyro.bias_instability.x": x0})
    r = b.responses
    y = r.per_unit("east", "gyro.bias.x") + c * r.per_unit("east", "init.attitude.roll")
    east = LINEAR_OUTPUTS.index("east")
    # the process decays by 6e-10 over the flight and its noise is q = 2 sigma^2 / 1e12
    assert_allclose(contribution.variance[1:, east], (sigma * y[1:]) ** 2, rtol=1e-8)
    with pytest.raises(LinerrError, match="not a Gauss-Markov source"):
        markov_contributions(b.model, inputs, initial={"gyro.bias.x": x0})
    with pytest.raises(LinerrError, match="finite vector of 11 states"):
        markov_contributions(b.model, inputs, initial={"gyro.bias_instability.x": x0[:3]})
