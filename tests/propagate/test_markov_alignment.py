"""The alignment part of the Gauss-Markov sources: the window-mean moments and both branches."""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy import integrate, stats

from linerr.alignment import Alignment
from linerr.earth import get_earth
from linerr.errormodel.layout import LINEAR_OUTPUTS
from linerr.errors import LinerrError
from linerr.gravity import GravityDisturbance
from linerr.propagate import error_budget
from linerr.propagate.alignment import alignment_map
from linerr.propagate.markov import MarkovStart, markov_contributions, window_mean_moments
from linerr.sensors import SensorSet, SourceSpec
from linerr.sensors.markov import markov_samples
from tests.errormodel.synth import stationary

G0 = 9.80665
EARTH = get_earth("thesis")  # rotating: the gyrocompass needs earth rate


def _brute(d: float, m: int) -> tuple[float, float]:
    """Direct sums over the AR(1) autocorrelation rho^|i-j| (i, j = 1..m before b_0 = g_0)."""
    rho = math.exp(-d)
    j = np.arange(1, m + 1)
    R = rho ** np.abs(j[:, None] - j[None, :])
    return float(R.sum()) / m**2, float((rho**j).sum()) / m


@pytest.mark.parametrize(("d", "m"), [(0.0, 7), (1e-4, 1), (1e-4, 600), (0.01, 300), (0.5, 40)])
def test_window_moments_closed_form_is_the_sum(d: float, m: int) -> None:
    assert_allclose(window_mean_moments(d, m), _brute(d, m), rtol=1e-10)


@pytest.mark.parametrize("ratio", [0.05, 1.0, 4.0])
def test_window_moments_tend_to_the_continuous_integral(ratio: float) -> None:
    """T / tau = ratio, dt -> 0: an independent numerical (double) integral of the exponential
    autocorrelation over the window, and its single integral against b(0)."""
    tau, T = 1.0, ratio
    var_c = integrate.dblquad(lambda s, t: math.exp(-abs(s - t) / tau), -T, 0.0, -T, 0.0)[0]
    cov_c = integrate.quad(lambda s: math.exp(s / tau), -T, 0.0)[0]
    m = 200_000
    var, cov = window_mean_moments(T / tau / m, m)
    # held samples vs continuous: relative O(dt / tau) = O(ratio / m)
    assert_allclose(var, var_c / T**2, rtol=5.0 * ratio / m + 1e-8)
    assert_allclose(cov, cov_c / T, rtol=5.0 * ratio / m + 1e-8)


def test_window_moments_monte_carlo() -> None:
    """The simulator's own AR(1) samples: sample moments of (gbar, b_0) in their 99.9 % bands."""
    rng = np.random.default_rng(5)
    runs, m, d = 20_000, 50, 0.04
    z = rng.standard_normal((m + 1, runs))
    g = markov_samples(np.ones(runs), np.full((m + 1, runs), math.exp(-d)), z)
    gbar, b0 = g[:m].mean(axis=0), g[m]
    var, cov = window_mean_moments(d, m)
    n = runs - 1
    s2 = gbar.var(ddof=1)
    assert stats.chi2.ppf(5e-4, n) / n < s2 / var < stats.chi2.ppf(1 - 5e-4, n) / n
    # Fisher z of the correlation coefficient
    r = np.corrcoef(gbar, b0)[0, 1]
    z_expect = math.atanh(cov / math.sqrt(var))
    assert abs(math.atanh(r) - z_expect) * math.sqrt(runs - 3) < 3.3


def test_window_moments_bad_input() -> None:
    with pytest.raises(LinerrError, match="decorrelation = -1"):
        window_mean_moments(-1.0, 3)
    with pytest.raises(LinerrError, match="samples = 0"):
        window_mean_moments(0.1, 0)


def test_markov_start_checked(still_earth) -> None:
    from linerr.sensors import error_inputs

    traj = stationary(still_earth, duration=20.0)
    sset = SensorSet("gm", (SourceSpec("gyro.bias_instability.x", 1e-6, correlation_time=10.0),))
    b = error_budget(traj, sset)
    inputs = error_inputs(traj.delta_theta, traj.delta_v, traj.dt, sset)
    bad = MarkovStart(np.ones(11), 1e-12, 1e-11)  # |cov| > sqrt(var) sigma
    with pytest.raises(LinerrError, match="are not a covariance"):
        markov_contributions(b.model, inputs, initial={"gyro.bias_instability.x": bad})


ALIGN = Alignment(mode="stationary", duration=60.0, levelling_time=30.0)
LAT = 0.7


def _sset(tau: float) -> SensorSet:
    return SensorSet(
        "gm",
        (
            SourceSpec("accel.bias_instability.x", 200e-6 * G0, correlation_time=tau),
            SourceSpec(
                "gyro.bias_instability.y", 0.02 * math.pi / 180 / 3600, correlation_time=tau
            ),
        ),
    )


def test_alignment_and_flight_start_jointly_gaussian() -> None:
    """Nonlinear alignment on one continuous sequence (:func:`markov_sequences`): the sample
    covariance of (tilt error, b_0 at the flight start) against the linear model's
    ``MarkovStart`` (per unit x variance, per unit x covariance), 99.9 % bands."""
    from linerr.attitude import euler_from_dcm
    from linerr.nav.align import aligned_attitude
    from linerr.sensors import make_draw, markov_sequences

    traj = stationary(EARTH, duration=10.0, lat=LAT)
    sset = SensorSet(
        "gm", (SourceSpec("accel.bias_instability.x", 200e-6 * G0, correlation_time=20.0),)
    )
    amap = alignment_map(traj, sset, ALIGN)
    n, m = amap.samples
    draw = make_draw(sset)
    rng = np.random.default_rng(11)
    runs = 600
    tilt, b0 = np.empty(runs), np.empty(runs)
    for r in range(runs):
        g, a = markov_sequences(n + 1, traj.dt, sset, draw, rng)
        C = aligned_attitude(traj, sset, draw, rng, ALIGN, markov=(g[:n], a[:n]))
        tilt[r] = euler_from_dcm(C)[1] - traj.euler[0][1]  # pitch: accelerometer x
        b0[r] = a[n, 0]
    sigma = 200e-6 * G0
    var, cov = window_mean_moments(traj.dt / 20.0, m)
    k = amap.force_euler[1, 0]  # pitch per unit mean x specific-force error
    dof = runs - 1
    s2 = tilt.var(ddof=1) / (k * k * sigma**2 * var)
    assert stats.chi2.ppf(5e-4, dof) / dof < s2 < stats.chi2.ppf(1 - 5e-4, dof) / dof
    r_expect = math.copysign(cov / math.sqrt(var), k)
    r = np.corrcoef(tilt, b0)[0, 1]
    assert abs(math.atanh(r) - math.atanh(r_expect)) * math.sqrt(runs - 3) < 3.3
    # the plain models would fail: no alignment part, or a fully correlated one (tau -> inf)
    assert abs(math.atanh(r) - math.atanh(math.copysign(1 - 1e-9, k))) * math.sqrt(runs) > 10


@pytest.mark.parametrize("tau", [20.0, 200.0])
def test_aligned_markov_linear_vs_monte_carlo(tau: float) -> None:
    """Both branches end to end: the aligned flight's position errors of N nonlinear runs
    (accelerometer x and gyro y bias instability) against the covariance, whose alignment part
    carries the window correlation; the truth-start covariance is rejected."""
    from linerr.nav import simulate

    traj = stationary(EARTH, duration=240.0, lat=LAT)
    sset = _sset(tau)
    budget = error_budget(traj, sset, alignment=ALIGN, output_rate=1.0)
    truth = error_budget(traj, sset, output_rate=1.0)
    runs = 150
    rng = np.random.default_rng(int(tau))
    north = []
    ideal = simulate(traj, None, output_rate=1.0, alignment=ALIGN)
    for _ in range(runs):
        res = simulate(traj, sset, rng=rng, output_rate=1.0, alignment=ALIGN)
        north.append(np.asarray(res.errors["lat"]) - np.asarray(ideal.errors["lat"]))
    s = np.asarray(north).std(axis=0, ddof=1)[-1]  # latitude error, rad
    lin = budget.covariance.sigma()["lat"][-1]
    wrong = truth.covariance.sigma()["lat"][-1]
    dof = runs - 1
    lo = math.sqrt(stats.chi2.ppf(5e-4, dof) / dof)
    hi = math.sqrt(stats.chi2.ppf(1 - 5e-4, dof) / dof)
    assert lo < s / lin < hi, (s, lin, wrong)
    assert not lo < s / wrong < hi, (s, lin, wrong)


def test_gravity_at_rest_tilts_levelling() -> None:
    """A deflection is constant at rest: the levelling senses it exactly as an accelerometer
    bias of gamma xi (north deflection: +gamma xi on the north-pointing body x axis), so the
    aligned linear response equals that bias's aligned response, and the simulator's aligned
    flight stays within it."""
    from linerr.nav import simulate

    traj = stationary(EARTH, duration=300.0, lat=LAT)
    xi = 5.0 / 206264.806
    dist = GravityDisturbance(deflection=xi, deflection_distance=37040.0)
    none = SensorSet("none", ())
    aligned = error_budget(traj, none, alignment=ALIGN, gravity=dist, output_rate=1.0)
    truth = error_budget(traj, none, gravity=dist, output_rate=1.0)
    bias = SensorSet("b", (SourceSpec("accel.bias.x", G0 * xi),))
    as_bias = error_budget(traj, bias, alignment=ALIGN, output_rate=1.0)
    i = aligned.covariance.names.index("gravity.deflection.north")
    lat_row = LINEAR_OUTPUTS.index("lat")
    s_al = np.sqrt(aligned.covariance.variance_at(-1)[lat_row][i])
    s_bias = as_bias.covariance.sigma()["lat"][-1]
    s_truth = truth.covariance.sigma()["lat"][-1]
    # the two are formed through different input frames (navigation vs body): equal to the
    # rounding of the un-cancelled response, which is ~1e4 times larger than the residual
    assert abs(s_al - s_bias) < 1e-8 * s_truth
    assert s_al < 1e-3 * s_truth  # the levelling cancels the deflection to first order
    rng = np.random.default_rng(3)
    res = simulate(traj, none, rng=rng, output_rate=1.0, alignment=ALIGN, gravity=dist)
    ideal = simulate(traj, None, output_rate=1.0)
    err = np.abs(np.asarray(res.errors["lat"]) - np.asarray(ideal.errors["lat"]))
    # a 4-sigma draw of xi would give 4 s_al; without the levelling it would be s_truth-like
    assert err[-1] < 4.0 * s_al
