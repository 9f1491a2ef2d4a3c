"""The chi-square band against scipy.stats, the simultaneous test's false-alarm rate and power by
simulation, and the comparison on synthetic samples."""

from __future__ import annotations

from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest
from scipy import stats

from linerr.errors import LinerrError
from linerr.validate import chi2_sigma_band


@pytest.mark.parametrize(("n", "conf"), [(200, 0.99), (1000, 0.99), (1000, 0.95), (30, 0.9)])
def test_band_matches_scipy(n, conf):
    lo, hi = chi2_sigma_band(n, conf)
    dof = n - 1
    # sigma_lin / s inside [lo, hi]  <=>  dof s^2 / sigma^2 inside the chi2 interval
    q_lo, q_hi = stats.chi2.interval(conf, dof)
    assert lo == pytest.approx(np.sqrt(dof / q_hi), rel=1e-12)
    assert hi == pytest.approx(np.sqrt(dof / q_lo), rel=1e-12)


def test_band_rule_of_thumb():
    lo, hi = chi2_sigma_band(1000, 0.99)
    half = 2.576 / np.sqrt(2 * 1000)  # design.md: about +-5.8 % at N = 1,000
    assert pytest.approx(half, abs=0.004) == 1 - lo
    assert hi - 1 == pytest.approx(half, abs=0.004)


def test_band_coverage_by_simulation():
    rng = np.random.default_rng(5)
    n, trials = 200, 4000
    lo, hi = chi2_sigma_band(n, 0.99)
    s = rng.standard_normal((trials, n)).std(axis=1, ddof=1)
    inside = np.mean((1 / s >= lo) & (1 / s <= hi))
    assert inside == pytest.approx(0.99, abs=0.006)


def test_bad_band_inputs():
    with pytest.raises(LinerrError, match="integer >= 2"):
        chi2_sigma_band(1)
    with pytest.raises(LinerrError, match=r"in \(0, 1\)"):
        chi2_sigma_band(100, 1.0)


def _experiments(regime: str, n_exp: int, n: int, k: int, rng: Any) -> Any:
    """``n_exp`` Monte Carlos of ``n`` runs of a zero-mean Gaussian process on ``k`` times, with
    its true sigma: ``"constant"`` (one random constant per run times a fixed shape: the sample
    sigma moves as one event), ``"white"`` (independent at every time) or ``"mixed"``
    (half the variance each)."""
    t = np.arange(1, k + 1, dtype=float)
    shape = 1.0 + np.sin(t / 7.0) ** 2
    for _ in range(n_exp):
        c = rng.standard_normal((n, 1)) * shape
        w = rng.standard_normal((n, k)) * shape
        x = {"constant": c, "white": w, "mixed": (c + w) / np.sqrt(2.0)}[regime]
        yield np.broadcast_to(x, (n, k)), shape


@pytest.mark.parametrize("regime", ["constant", "white", "mixed"])
def test_simultaneous_test_false_alarm_rate(regime):
    """At 90 % family-wise confidence a right model fails 10 % of Monte Carlos, whether the times
    move together or not: 300 experiments give 30 +- 5.2 failures; the bounds are 3.5 binomial
    sigma. (The fraction-of-times rule once used failed the ``constant`` regime at about its
    pointwise rate and the ``white`` one almost never.)"""
    from linerr.validate import simultaneous_critical, variance_statistic

    rng = np.random.default_rng(7)
    k = 40
    fails = 0
    for x, sigma in _experiments(regime, 300, 300, k, rng):
        z, _, cols = variance_statistic(x, sigma, np.ones(k, dtype=bool))
        fails += np.max(np.abs(z)) > simultaneous_critical([cols], 0.90, draws=600)
    assert 12 <= fails <= 48, fails


def test_simultaneous_critical_spans_one_event_to_independent_times():
    """The critical value is the pointwise one (2.58 at 99 %) for times that move as one event,
    and the Bonferroni-like one for independent times (Sidak 99 % over 40 times: 3.49)."""
    from linerr.validate import simultaneous_critical, variance_statistic

    rng = np.random.default_rng(8)
    k = 40
    crit = {}
    for regime in ("constant", "white"):
        x, sigma = next(_experiments(regime, 1, 2000, k, rng))
        _, _, cols = variance_statistic(x, sigma, np.ones(k, dtype=bool))
        crit[regime] = simultaneous_critical([cols], 0.99)
    assert crit["constant"] == pytest.approx(stats.norm.ppf(0.995), abs=0.1)
    sidak = stats.norm.ppf(1 - (1 - 0.99 ** (1 / k)) / 2)
    assert crit["white"] == pytest.approx(sidak, abs=0.12)


@pytest.mark.parametrize("regime", ["constant", "white"])
def test_simultaneous_test_power(regime):
    """A model sigma 12 % off (variance 25 %) fails at N = 1,000 in either regime: the detectable
    error is about c / sqrt(2N) (5.8-8 % in sigma here)."""
    from linerr.validate import simultaneous_critical, variance_statistic

    rng = np.random.default_rng(9)
    k = 40
    for scale in (1.12, 1 / 1.12):
        x, sigma = next(_experiments(regime, 1, 1000, k, rng))
        z, _, cols = variance_statistic(x, scale * sigma, np.ones(k, dtype=bool))
        assert np.max(np.abs(z)) > simultaneous_critical([cols], 0.99), (regime, scale)


def test_simultaneous_critical_bad_inputs():
    from linerr.validate import simultaneous_critical

    with pytest.raises(LinerrError, match=r"in \(0, 1\)"):
        simultaneous_critical([np.zeros((10, 3))], 1.5)
    assert np.isnan(simultaneous_critical([np.zeros((10, 0))]))


def _synthetic(n: int, k: int, seed: int) -> tuple[Any, Any]:
    """A Monte Carlo of n runs of independent Gaussian errors of sigma 1e-3 (1 + t) on every
    output (lat / lon in rad) on k times, and a covariance stand-in with that sigma."""
    from linerr.earth import THESIS_EARTH
    from linerr.validate.montecarlo import MC_OUTPUTS

    rng = np.random.default_rng(seed)
    t = np.arange(k, dtype=float)
    sig = 1e-3 * (1 + t)
    hist = {o: rng.standard_normal((n, k)) * sig for o in MC_OUTPUTS}
    mc = SimpleNamespace(
        histories=hist,
        n_runs=n,
        time_s=t,
        earth=THESIS_EARTH,
        truth_lat=np.zeros(k),
        truth_alt=np.zeros(k),
    )
    R = THESIS_EARTH.a
    lin = dict.fromkeys(MC_OUTPUTS, sig)
    lin.update(north=sig * R, east=sig * R, horizontal_position=np.sqrt(2) * sig * R)

    class Cov:
        def sigma(self):
            return lin

    return mc, Cov()


def test_compare_monte_carlo_synthetic():
    from linerr.validate import compare_monte_carlo
    from linerr.validate.montecarlo import MC_OUTPUTS

    k = 50
    mc, cov = _synthetic(400, k, 2)
    out, hp = compare_monte_carlo(mc, cov, dict.fromkeys(MC_OUTPUTS, 0.0))
    for o in MC_OUTPUTS:
        assert out[o].n_tested == k - 1  # t = 0 excluded
        assert out[o].passed, out[o].summary()
    assert hp["median"] == pytest.approx(1.0, abs=0.1)


# ------------------------------------------------------ Gauss-Markov sources: MC vs covariance
@pytest.fixture(scope="module")
def short_thesis():
    """The thesis scenario's first 300 s (climb, turns, a snap roll) and its simulator options."""
    from linerr.scenario import load_scenario

    sc = load_scenario("thesis")
    return sc.trajectory(duration=300.0), sc.simulator_options()


def _mc_against_covariance(traj, opts, sset, gravity, *, budget_sset=None, budget_gravity=None):
    from linerr.nav import monte_carlo
    from linerr.propagate import error_budget
    from linerr.validate import compare_monte_carlo
    from linerr.validate.metrics import noise_floors

    mc = monte_carlo(traj, sset, 400, seed=11, workers=1, gravity=gravity, **opts)
    bud = error_budget(
        traj,
        sset if budget_sset is None else budget_sset,
        vertical=opts["vertical"],
        gravity=gravity if budget_gravity is None else budget_gravity,
    )
    outs, _ = compare_monte_carlo(mc, bud.covariance, noise_floors(sset, traj.earth))
    return outs


def _gm_sensors(tau_gyro: str = "100 s"):
    from linerr.sensors import parse_sensor_set

    return parse_sensor_set(
        {
            "set": "ideal",
            "gyro": {"bias_instability": {"all": "2 deg/hr", "correlation_time": tau_gyro}},
            "accel": {"bias_instability": {"all": "300 ug", "correlation_time": "60 s"}},
        }
    )


def test_monte_carlo_gauss_markov_bias_matches_covariance(short_thesis):
    """400 seeded nonlinear runs with random GM gyro and accelerometer biases against the
    covariance's shaping states: every output inside its family's simultaneous 99 % band."""
    traj, opts = short_thesis
    outs = _mc_against_covariance(traj, opts, _gm_sensors(), None)
    for name, out in outs.items():
        assert out.n_tested > 200, name
        assert out.passed, (name, out.summary())


def test_monte_carlo_detects_a_wrong_correlation_time(short_thesis):
    """The same runs against a covariance whose gyro correlation time is 4x too long fail the
    test: it has the power to see a model error of that size."""
    traj, opts = short_thesis
    outs = _mc_against_covariance(traj, opts, _gm_sensors(), None, budget_sset=_gm_sensors("400 s"))
    assert not all(out.passed for out in outs.values())


def test_monte_carlo_gravity_matches_covariance(short_thesis):
    """Gravity anomaly and deflection (first-order Markov in distance) in both branches; the
    values are exaggerated (3000 mGal, 500 arcsec, 2 nmi) so the errors stand far above the
    algorithm's own and the 300 s flight decorrelates the field several times."""
    from linerr.gravity import parse_gravity
    from linerr.sensors import load_sensor_set

    traj, opts = short_thesis
    gravity = parse_gravity(
        {
            "anomaly": "3000 mGal",
            "anomaly_correlation_distance": "2 nmi",
            "deflection": "500 arcsec",
            "deflection_correlation_distance": "2 nmi",
        }
    )
    outs = _mc_against_covariance(traj, opts, load_sensor_set("ideal"), gravity)
    for name, out in outs.items():
        assert out.n_tested > 200, name
        assert out.passed, (name, out.summary())


def test_linear_sigmas_leave_out_the_lags(thesis_trajectory: Any) -> None:
    # a lag time constant is the same in every Monte Carlo run: its response is part of the
    # runs' common mean, not of their spread
    from linerr.baro import BaroErrors
    from linerr.propagate import error_budget
    from linerr.validate.montecarlo import linear_sigmas

    b = error_budget(thesis_trajectory, None, baro=BaroErrors(bias=3.0, lag=0.5))
    sig = linear_sigmas(b.covariance, 300)
    only_bias = b.covariance.sigma("baro.bias.alt")["alt"][:300]
    np.testing.assert_array_equal(sig["alt"], only_bias)
    assert b.covariance.sigma()["alt"][150] > 1.01 * only_bias[150]  # in the descent


def _paired_case(
    draw_scale: float = 1.0, response_scale: float = 1.0, noise_scale: float = 1.0, seed: int = 3
):
    """A synthetic Monte Carlo: two constants with known per-unit responses (a Schuler-like
    sine and a ramp) plus white noise of known sigma, on every output (lat / lon in rad)."""
    from linerr.earth import THESIS_EARTH
    from linerr.errormodel.layout import LINEAR_OUTPUTS
    from linerr.validate.montecarlo import MC_OUTPUTS

    rng = np.random.default_rng(seed)
    n, k = 1000, 120
    t = np.arange(k, dtype=float)
    y = np.stack([np.sin(t / 20.0), t / k], axis=1)  # per-unit responses (k, 2)
    tol = np.array([2.0, 1.0])
    W = rng.standard_normal((n, 2)) * tol
    W *= draw_scale / W.std(axis=0, ddof=1) * tol  # the sample of constants off by draw_scale
    noise = 0.05 * (1.0 + t / k)
    R = THESIS_EARTH.a
    hist = {}
    for o in MC_OUTPUTS:
        x = W @ y.T + rng.standard_normal((n, k)) * noise
        hist[o] = x / R if o in ("lat", "lon") else x
    mc = SimpleNamespace(
        histories=hist,
        n_runs=n,
        time_s=t,
        earth=THESIS_EARTH,
        truth_lat=np.zeros(k),
        truth_alt=np.zeros(k),
    )
    linear = np.zeros((k, len(LINEAR_OUTPUTS), 2))
    linear[:] = response_scale * y[:, None, :]
    responses = SimpleNamespace(names=("c.a", "c.b"), linear=linear)
    const_sigma = np.sqrt((y**2) @ (tol**2))

    class Cov:
        names = ("c.a", "c.b", "n.w")

        def sigma(self, only=None):
            only = self.names if only is None else only
            s2 = (noise_scale * noise) ** 2 * ("n.w" in only)
            if "c.a" in only:
                s2 = s2 + const_sigma**2
            sig = np.sqrt(s2)
            out = dict.fromkeys(LINEAR_OUTPUTS, sig)
            out["horizontal_position"] = np.sqrt(2.0) * sig
            return out

    return mc, responses, Cov(), W


def _fractions(out):
    return min(v.fraction_inside for v in out.values())


def _passed(out):
    return all(v.passed for v in out.values())


def test_paired_test_is_free_of_the_constants_sampling_error():
    """Constants whose sample happens to be 6 % wide (seed 2 of thesis-aligned; a 2.7-sigma event
    of 1,000 draws): the sample sigma is off over the whole profile at once, and the plain test
    sees it (here beyond its simultaneous band, with most times outside the pointwise one); the
    paired test (constants removed run by run) does not."""
    from linerr.validate import compare_monte_carlo
    from linerr.validate.montecarlo import MC_OUTPUTS, compare_paired_monte_carlo

    mc, resp, cov, W = _paired_case(draw_scale=1.06)
    floors = dict.fromkeys(MC_OUTPUTS, 0.0)
    plain, _ = compare_monte_carlo(mc, cov, floors)
    assert _fractions(plain) < 0.95
    assert not _passed(plain)
    paired = compare_paired_monte_carlo(mc, resp, cov, W, ["c.a", "c.b"], floors)
    assert _fractions(paired) >= 0.95
    assert _passed(paired)


@pytest.mark.parametrize(
    ("response_scale", "noise_scale"), [(1.05, 1.0), (0.95, 1.0), (1.0, 1.1), (1.0, 0.9)]
)
def test_paired_monte_carlo_catches_model_errors(response_scale, noise_scale):
    """A wrong scale of the constants' linear response, or a wrong noise density, fails."""
    from linerr.validate.montecarlo import MC_OUTPUTS, compare_paired_monte_carlo

    mc, resp, cov, W = _paired_case(response_scale=response_scale, noise_scale=noise_scale)
    floors = dict.fromkeys(MC_OUTPUTS, 0.0)
    paired = compare_paired_monte_carlo(mc, resp, cov, W, ["c.a", "c.b"], floors)
    assert not any(v.passed for v in paired.values())
    good = compare_paired_monte_carlo(
        *_paired_case()[:3], _paired_case()[3], ["c.a", "c.b"], floors
    )
    assert _passed(good)


def test_paired_monte_carlo_bad_inputs():
    from linerr.validate.montecarlo import MC_OUTPUTS, compare_paired_monte_carlo

    mc, resp, cov, W = _paired_case()
    floors = dict.fromkeys(MC_OUTPUTS, 0.0)
    with pytest.raises(LinerrError, match=r"draws have shape \(1000, 1\)"):
        compare_paired_monte_carlo(mc, resp, cov, W[:, :1], ["c.a", "c.b"], floors)
    with pytest.raises(LinerrError, match=r"no deterministic response for c\.z"):
        compare_paired_monte_carlo(mc, resp, cov, W, ["c.a", "c.z"], floors)


def test_constant_draws_replay_the_engine():
    """The replayed draws are the values the Monte Carlo engine used (same generator)."""
    from linerr.nav import run_generator
    from linerr.sensors import load_sensor_set, make_draw
    from linerr.validate.montecarlo import constant_draws

    ss = load_sensor_set("thesis-laser")
    W = constant_draws(ss, ["gyro.bias.x", "accel.bias.y"], 2, 3)
    d = make_draw(ss, mode="random", rng=run_generator(2, 1))
    assert W[1].tolist() == [d.value("gyro.bias.x"), d.value("accel.bias.y")]


def test_chi2_score_is_standard_normal_for_few_runs():
    """With 5 runs the score of the exact chi-square is standard normal (4,000 repetitions:
    mean 0 +- 0.05, sd 1 +- 0.04); the studentized statistic refuses so few runs."""
    from linerr.validate.montecarlo import chi2_score, variance_statistic

    rng = np.random.default_rng(12)
    x = rng.standard_normal((5, 4000)) * 3.0
    z = chi2_score(x, np.full(4000, 3.0), np.ones(4000, dtype=bool))
    assert abs(z.mean()) < 0.05
    assert z.std() == pytest.approx(1.0, abs=0.04)
    with pytest.raises(LinerrError, match="at least 30"):
        variance_statistic(x, np.full(4000, 3.0), np.ones(4000, dtype=bool))


def test_two_runs_are_tested_without_a_false_alarm():
    """Two runs (a 60-s fuzz scenario's monte_carlo_runs = 2): the two squared deviations are
    equal, so no standard error can be estimated from them; the family falls back to the exact
    score with a Bonferroni critical value and a right model passes."""
    from linerr.validate import compare_monte_carlo
    from linerr.validate.montecarlo import MC_OUTPUTS

    mc, cov = _synthetic(2, 60, 4)
    out, _ = compare_monte_carlo(mc, cov, dict.fromkeys(MC_OUTPUTS, 0.0))
    for o in MC_OUTPUTS:
        assert out[o].passed, out[o].summary()
        lo, hi = out[o].simultaneous_band()
        r = out[o].ratio[out[o].tested]
        assert np.all((lo[out[o].tested] <= r) & (r <= hi[out[o].tested]))
