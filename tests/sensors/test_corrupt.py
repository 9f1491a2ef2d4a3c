"""Nonlinear corruption: term-by-term agreement with the first-order inputs, quantization,
random walk, lag, limiter, draws."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import stats

from linerr.errors import LinerrError
from linerr.sensors import (
    Draw,
    SensorSet,
    SourceSpec,
    corrupt_increments,
    error_inputs,
    load_sensor_set,
    make_draw,
)

G0 = 9.80665  # m/s^2
RTOL_LINEAR = 1e-12  # relative to the size of the effect: "to rounding"

# Every term of the catalogue on every axis, so one set covers every code path.
ALL_TERMS = {
    "gyro": {
        "bias": "0.01 deg/hr",
        "misalignment": "5e-5 rad",
        "scale_factor": "5 ppm",
        "random_walk": "0.005 deg/sqrt(hr)",
        "quantization": "1.57 arcsec",
        "lag": "1e-3 s",
        "g_dependent": "0.02 deg/hr/g",
        "g2_dependent": "0.02 deg/hr/g^2",
        "rate_dependent": "10 ppm",
        "angular_acceleration": "20 deg/hr/(deg/s^2)",
    },
    "accel": {
        "bias": "50 ug",
        "misalignment": "5e-5 rad",
        "scale_factor": "100 ppm",
        "random_walk": "0.01 ft/s/sqrt(hr)",
        "quantization": "32000 pulses/s/g",
        "lag": "1e-6 s",
        "nonlinearity": "40 ug/g^2",
        "cross_coupling": "19.6 ug/g^2",
        "limit": "10 g",
    },
}


@pytest.fixture(scope="module")
def full_set() -> SensorSet:
    return load_sensor_set({"name": "everything", **ALL_TERMS})


def _explicit(sensor_set: SensorSet, values: dict[str, float]) -> Draw:
    return Draw(set_name=sensor_set.name, values=values)


def _residual(sensor_set, stream, values):
    """(corrupt - ideal) - sum(value * per_unit), and the first-order effect itself."""
    dth, dv, dt = stream
    ideal = corrupt_increments(dth, dv, dt, sensor_set, Draw.ideal(sensor_set))
    meas = corrupt_increments(dth, dv, dt, sensor_set, _explicit(sensor_set, values))
    first = error_inputs(dth, dv, dt, sensor_set).combine(values)
    res = tuple(m - i - f for m, i, f in zip(meas, ideal, first, strict=True))
    return res, first


def _rel(res, first):
    scale = max(np.max(np.abs(first[0])), np.max(np.abs(first[1])))
    return max(np.max(np.abs(res[0])), np.max(np.abs(res[1]))) / scale


def test_ideal_draw_returns_exact_increments(full_set, stream_10min):
    dth, dv, dt = stream_10min
    g, a = corrupt_increments(dth, dv, dt, full_set, Draw.ideal(full_set))
    np.testing.assert_array_equal(g, dth)
    np.testing.assert_array_equal(a, dv)


# Coefficients sized so the effect is well above the rounding of the increment itself.
LINEAR_CASES = {
    "gyro.bias": 1e-2,  # rad/s
    "gyro.scale_factor": 1e-2,
    "gyro.misalignment": 1e-2,  # rad
    "gyro.g_dependent": 1e-3,  # rad/s per m/s^2
    "gyro.rate_dependent": 1e-2,
    "gyro.angular_acceleration": 1e-3,  # s
    "accel.bias": 1e-1,  # m/s^2
    "accel.scale_factor": 1e-2,
    "accel.misalignment": 1e-2,
}


@pytest.mark.parametrize("term", sorted(LINEAR_CASES))
def test_linear_term_alone_equals_first_order_input(full_set, stream_10min, term):
    for src in full_set.select(term):
        res, first = _residual(full_set, stream_10min, {src.name: LINEAR_CASES[term]})
        assert _rel(res, first) <= RTOL_LINEAR, src.name


def test_linear_terms_at_thesis_tolerance(stream_10min):
    s = load_sensor_set("thesis-laser")
    dth, dv, _ = stream_10min
    scale = max(np.max(np.abs(dth)), np.max(np.abs(dv)))
    linear = [src for src in s.sources if src.term in {"bias", "misalignment", "scale_factor"}]
    for src in linear:
        res, _ = _residual(s, stream_10min, {src.name: src.deterministic_value})
        worst = max(np.max(np.abs(res[0])), np.max(np.abs(res[1])))
        assert worst <= RTOL_LINEAR * scale, src.name


@pytest.mark.parametrize(
    ("term", "value"),
    [
        ("accel.nonlinearity", 1e-3),  # s^2/m
        ("accel.cross_coupling", 1e-3),
        ("gyro.g2_dependent", 1e-4),  # rad/s per (m/s^2)^2
    ],
)
def test_quadratic_term_alone_and_second_order(full_set, stream_10min, term, value):
    # Alone, each quadratic term is linear in its coefficient: agreement to rounding.
    for src in full_set.select(term):
        res, first = _residual(full_set, stream_10min, {src.name: value})
        assert _rel(res, first) <= RTOL_LINEAR, src.name
    # Together with the linear terms and the lag, the residual is second order: scaling every
    # coefficient by eps scales the residual by eps^2 (ratio 4 per halving, within 2 %).
    base = {src.name: value for src in full_set.select(term)}
    base.update(
        {
            "accel.bias.x": 0.05,
            "accel.bias.z": -0.05,
            "accel.misalignment.xz": 2e-3,
            "accel.misalignment.zx": -1e-3,
            "accel.scale_factor.x": 1e-3,
            "accel.lag.x": 1e-3,
            "gyro.scale_factor.x": 1e-3,
            "gyro.misalignment.yz": 1e-3,
        }
    )
    residuals = []
    for eps in (1.0, 0.5, 0.25):
        res, first = _residual(full_set, stream_10min, {k: eps * v for k, v in base.items()})
        worst = max(np.max(np.abs(res[0])), np.max(np.abs(res[1])))
        residuals.append(worst)
        assert worst < 0.05 * max(np.max(np.abs(first[0])), np.max(np.abs(first[1])))
    assert residuals[0] / residuals[1] == pytest.approx(4.0, rel=0.02)
    assert residuals[1] / residuals[2] == pytest.approx(4.0, rel=0.02)


@pytest.mark.parametrize("name", ["gyro.lag.x", "accel.lag.z"])
def test_lag_is_linear_in_tau_up_to_exp_terms(full_set, stream_10min, name):
    # z_k = x_k - (tau/dt)(x_k - x_{k-1}) + O(exp(-dt/tau)): the first-order input is exact
    # for tau << dt and the residual falls like exp(-dt/tau) as tau grows.
    dth, dv, dt = stream_10min
    signal = max(np.max(np.abs(dth)), np.max(np.abs(dv)))
    for tau in (1e-6, 1e-4, 1e-3, 2e-3, 4e-3):
        res, first = _residual(full_set, stream_10min, {name: tau})
        effect = max(np.max(np.abs(first[0])), np.max(np.abs(first[1])))
        worst = max(np.max(np.abs(res[0])), np.max(np.abs(res[1])))
        assert worst <= 2.0 * math.exp(-dt / tau) * effect + RTOL_LINEAR * signal, tau
    res, first = _residual(full_set, stream_10min, {name: 4e-3})
    assert _rel(res, first) > 1e-4  # the exponential term is really there at tau = dt / 5


def test_lag_preserves_a_constant_and_delays_a_ramp():
    s = load_sensor_set({"name": "lag", "accel": {"lag": "0.1 s"}})
    dt = 0.01  # s
    n = 4000
    dv = np.zeros((n, 3))
    dv[:, 0] = 0.3 * dt  # constant 0.3 m/s^2
    dv[:, 1] = 0.2 * np.arange(n) * dt * dt  # ramp 0.2 m/s^3
    _, out = corrupt_increments(np.zeros((n, 3)), dv, dt, s, make_draw(s))
    np.testing.assert_allclose(out[:, 0], dv[:, 0], rtol=1e-14)
    # In steady state a ramp through 1/(tau s + 1) lags by tau: output = input - slope tau dt.
    np.testing.assert_allclose(out[-100:, 1], dv[-100:, 1] - 0.2 * 0.1 * dt, rtol=0, atol=1e-12)


def test_limiter_clips_at_10g():
    s = load_sensor_set({"name": "lim", "accel": {"limit": "10 g"}})
    dt = 0.02  # s
    dv = np.array([[12 * G0 * dt, -11 * G0 * dt, 3 * G0 * dt]])
    _, out = corrupt_increments(np.zeros((1, 3)), dv, dt, s, make_draw(s))
    np.testing.assert_allclose(out[0], [10 * G0 * dt, -10 * G0 * dt, 3 * G0 * dt], rtol=1e-15)
    ins = error_inputs(np.zeros((1, 3)), dv, dt, s)
    assert ins.limit_exceeded == {"accel.limit.x": 1, "accel.limit.y": 1, "accel.limit.z": 0}


# --- quantization ------------------------------------------------------------------------------


def _check_one_pulse(sensor_set, stream, seed=11):
    dth, dv, dt = stream
    draw = make_draw(sensor_set)
    unq = make_draw(sensor_set, exclude="*.quantization")
    qg, qa = corrupt_increments(dth, dv, dt, sensor_set, draw, np.random.default_rng(seed))
    ug, ua = corrupt_increments(dth, dv, dt, sensor_set, unq, np.random.default_rng(seed))
    worst = {}
    for sensor, q, u in (("gyro", qg, ug), ("accel", qa, ua)):
        for axis in range(3):
            w = sensor_set.source(f"{sensor}.quantization.{'xyz'[axis]}").tolerance
            sf = draw.value(f"{sensor}.scale_factor.{'xyz'[axis]}")
            pulse = w * (1.0 + sf)
            # exact-ish reference sums (extended precision), so the check sees the pulses only
            diff = np.cumsum(q[:, axis].astype(np.longdouble)) - np.cumsum(
                u[:, axis].astype(np.longdouble)
            )
            # remainder carried from the centred start 1/2: the accumulated output is the
            # rounded accumulated signal, within half a pulse either way (1e-4: float64
            # running-sum rounding)
            assert np.max(diff) <= 0.5 * pulse * (1 + 1e-4)
            assert np.min(diff) >= -0.5 * pulse * (1 + 1e-4)
            counts = q[:, axis] / pulse
            np.testing.assert_allclose(counts, np.round(counts), rtol=0, atol=1e-6)
            worst[f"{sensor}.{'xyz'[axis]}"] = float(np.max(np.abs(diff)) / pulse)
    return worst


def test_quantization_within_one_pulse_over_84_min(stream_84min, full_set):
    worst = _check_one_pulse(load_sensor_set("thesis-laser"), stream_84min)
    assert max(worst.values()) <= 0.5 + 1e-4
    _check_one_pulse(full_set, stream_84min)


def test_quantization_from_a_random_start_stays_within_one_pulse(stream_10min):
    # remainder carried from the start u: the accumulated error floor(u + S) - S lies in
    # (u - 1, u] pulse at every sample (the quantization of the integrated signal, bounded, not
    # a random walk); every run draws its own u (uniform) through the explicit rng
    s = load_sensor_set("thesis-laser")
    dth, dv, dt = stream_10min
    only = ["gyro.quantization", "accel.quantization"]
    phases = set()
    for seed in (1, 2, 3):
        draw = make_draw(s, mode="random", rng=np.random.default_rng(seed), only=only)
        q, qa = corrupt_increments(dth, dv, dt, s, draw)
        for sensor, out, truth in (("gyro", q, dth), ("accel", qa, dv)):
            for axis in range(3):
                name = f"{sensor}.quantization.{'xyz'[axis]}"
                w = s.source(name).tolerance
                u = draw.phase(name)
                phases.add(u)
                err = np.cumsum(out[:, axis] - truth[:, axis], dtype=np.longdouble) / w
                # 1e-6 pulse: float64 rounding of the running remainder over 30,000 samples
                assert np.max(err) <= u + 1e-6
                assert np.min(err) > u - 1.0 - 1e-6
    assert len(phases) == 18  # each run and axis its own phase
    assert make_draw(s, only=only).phases == {}  # deterministic: the centred start


def test_phase_validation(stream_10min):
    s = load_sensor_set("thesis-laser")
    name = "gyro.quantization.x"
    for bad in (1.0, -0.1, float("nan")):
        with pytest.raises(
            LinerrError, match=r"draw\.phases\.gyro\.quantization\.x: .* in \[0, 1\)"
        ):
            Draw(s.name, {name: 1e-6}, phases={name: bad})
    dth, dv, dt = stream_10min
    with pytest.raises(LinerrError, match=r"draw\.phases\.gyro\.bias\.x: a phase belongs to a"):
        corrupt_increments(
            dth, dv, dt, s, Draw(s.name, {"gyro.bias.x": 1e-6}, phases={"gyro.bias.x": 0.2})
        )
    with pytest.raises(LinerrError, match=r"draw\.phases\.gyro\.quantization\.y: a phase belongs"):
        corrupt_increments(
            dth, dv, dt, s, Draw(s.name, {name: 1e-6}, phases={"gyro.quantization.y": 0.2})
        )


@pytest.mark.slow
def test_quantization_within_one_pulse_thesis_profile():
    from linerr.earth import get_earth
    from linerr.profile import generate_trajectory, load_profile

    traj = generate_trajectory(load_profile("thesis"), get_earth("thesis"), duration=5040.0)
    _check_one_pulse(load_sensor_set("thesis-laser"), (traj.delta_theta, traj.delta_v, traj.dt))


# --- random walk -------------------------------------------------------------------------------


def test_angle_random_walk_grows_as_sqrt_t():
    """Chi-square test of the angle-error variance at 10, 30 and 60 s over 2000 seeded runs.

    For n independent N(0, sigma^2) angle errors, (n - 1) s^2 / sigma^2 ~ chi2(n - 1); each check
    uses the central 99.9 % interval, so the three (correlated) checks have a false-alarm
    probability below 0.3 % (and the seeds make the run reproducible).
    """
    s = load_sensor_set("thesis-laser")
    arw = s.source("gyro.random_walk.x").tolerance  # rad/sqrt(s)
    draw = make_draw(s, only="gyro.random_walk")
    dt, n_runs, n = 0.02, 2000, 3000
    zeros = np.zeros((n, 3))
    rng = np.random.default_rng(1979)
    checkpoints = {500: 10.0, 1500: 30.0, 3000: 60.0}
    finals = {k: [] for k in checkpoints}
    for _ in range(n_runs):
        g, _ = corrupt_increments(zeros, zeros, dt, s, draw, rng)
        angle = np.cumsum(g[:, 0])
        for k in checkpoints:
            finals[k].append(angle[k - 1])
    lo, hi = stats.chi2.ppf([0.0005, 0.9995], n_runs - 1)
    for k, t in checkpoints.items():
        sample = np.asarray(finals[k])
        sigma = arw * math.sqrt(t)
        stat = (n_runs - 1) * np.var(sample, ddof=1) / sigma**2
        assert lo <= stat <= hi, (t, math.sqrt(stat / (n_runs - 1)))


def test_noise_needs_rng():
    s = load_sensor_set("thesis-laser")
    z = np.zeros((10, 3))
    with pytest.raises(LinerrError, match=r"pass an explicit rng"):
        corrupt_increments(z, z, 0.02, s, make_draw(s))


@pytest.mark.parametrize("which", ["delta_theta", "delta_v"])
@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_increments_are_refused(which: str, bad: float) -> None:
    """The sensor kernels' sums of their inputs are the finiteness check: a single NaN or inf
    anywhere in either stream is named; finite values whose sum overflows are not refused."""
    s = load_sensor_set("thesis-laser")
    rng = np.random.default_rng(0)
    dth, dv = np.zeros((50, 3)), np.zeros((50, 3))
    (dth if which == "delta_theta" else dv)[37, 2] = bad
    with pytest.raises(LinerrError, match=rf"{which}: contains NaN or infinite values"):
        corrupt_increments(dth, dv, 0.02, s, make_draw(s), rng)
    huge = np.full((50, 3), 1e308)  # the sums overflow to inf, every entry is finite
    ideal = load_sensor_set("ideal")
    g, a = corrupt_increments(huge, huge, 0.02, ideal, make_draw(ideal))
    assert g.shape == a.shape == (50, 3)


def test_same_seed_same_output(stream_10min):
    s = load_sensor_set("thesis-laser")
    dth, dv, dt = stream_10min
    a = corrupt_increments(dth, dv, dt, s, make_draw(s), np.random.default_rng(5))
    b = corrupt_increments(dth, dv, dt, s, make_draw(s), np.random.default_rng(5))
    np.testing.assert_array_equal(a[0], b[0])
    np.testing.assert_array_equal(a[1], b[1])


def test_parallel_and_in_place_outputs_are_the_same_numbers(full_set, stream_10min):
    """The accelerometer kernel on a second thread, and outputs written into given arrays,
    change no number: with random walks and bias instabilities on both triads, the draws
    happen in the documented order before either kernel runs."""
    dth, dv, dt = stream_10min
    sset = SensorSet(
        "everything+gm",
        (
            *full_set.sources,
            SourceSpec("gyro.bias_instability.x", 1e-6, correlation_time=30.0),
            SourceSpec("accel.bias_instability.y", 1e-4, correlation_time=60.0),
        ),
    )
    draw = make_draw(sset, mode="random", rng=np.random.default_rng(2))
    serial = corrupt_increments(dth, dv, dt, sset, draw, np.random.default_rng(8))
    parallel = corrupt_increments(dth, dv, dt, sset, draw, np.random.default_rng(8), parallel=True)
    into = (np.full_like(dth, np.nan), np.full_like(dv, np.nan))
    given = corrupt_increments(dth, dv, dt, sset, draw, np.random.default_rng(8), out=into)
    assert np.shares_memory(given[0], into[0])
    assert np.shares_memory(given[1], into[1])
    for got in (parallel, given):
        np.testing.assert_array_equal(got[0], serial[0])
        np.testing.assert_array_equal(got[1], serial[1])
    # accelerometers that draw nothing (thesis-laser) start before the gyros' draws
    laser = load_sensor_set("thesis-laser")
    draw = make_draw(laser, mode="random", rng=np.random.default_rng(4))
    serial = corrupt_increments(dth, dv, dt, laser, draw, np.random.default_rng(6))
    parallel = corrupt_increments(dth, dv, dt, laser, draw, np.random.default_rng(6), parallel=True)
    np.testing.assert_array_equal(parallel[0], serial[0])
    np.testing.assert_array_equal(parallel[1], serial[1])


def test_bad_output_arrays_are_refused(stream_10min):
    s = load_sensor_set("thesis-laser")
    dth, dv, dt = stream_10min
    rng = np.random.default_rng(1)
    good = np.empty_like(dth)
    with pytest.raises(LinerrError, match="out must be a pair"):
        corrupt_increments(dth, dv, dt, s, make_draw(s), rng, out=good)  # type: ignore[arg-type]
    with pytest.raises(LinerrError, match=r"out\[1\] \(accelerometer\) must be .* shape"):
        corrupt_increments(dth, dv, dt, s, make_draw(s), rng, out=(good, np.empty((5, 3))))
    strided = np.empty((len(dth), 6))[:, :3]
    with pytest.raises(LinerrError, match=r"out\[0\] \(gyro\).*C-contiguous False"):
        corrupt_increments(dth, dv, dt, s, make_draw(s), rng, out=(strided, good))


# --- draws -------------------------------------------------------------------------------------


def test_deterministic_draw_is_signed_tolerance():
    s = load_sensor_set("thesis-laser")
    d = make_draw(s)
    for src in s.sources:
        expect = src.sign * src.tolerance if src.kind == "constant" else src.tolerance
        assert d.value(src.name) == expect
    half = make_draw(s, scale={"gyro": 0.5, "gyro.bias.x": 0.0})
    assert half.value("gyro.bias.x") == 0.0
    assert half.value("gyro.bias.y") == 0.5 * s.source("gyro.bias.y").tolerance
    assert half.value("accel.bias.x") == s.source("accel.bias.x").tolerance


def test_random_draw_zero_mean_tolerance_sigma():
    s = load_sensor_set("thesis-laser")
    rng = np.random.default_rng(3)
    n = 4000
    samples = np.array(
        [make_draw(s, mode="random", rng=rng).value("gyro.bias.z") for _ in range(n)]
    )
    tol = s.source("gyro.bias.z").tolerance
    assert abs(samples.mean()) < 4 * tol / math.sqrt(n)  # 4-sigma bound on the mean
    lo, hi = stats.chi2.ppf([0.0005, 0.9995], n - 1)
    assert lo <= (n - 1) * samples.var(ddof=1) / tol**2 <= hi
    # nominal parameters are not randomized
    d = make_draw(s, mode="random", rng=rng)
    assert d.value("accel.lag.x") == s.source("accel.lag.x").tolerance


def test_random_draw_common_random_numbers():
    s = load_sensor_set("thesis-laser")
    full = make_draw(s, mode="random", rng=np.random.default_rng(9))
    part = make_draw(s, mode="random", rng=np.random.default_rng(9), only="gyro.bias")
    assert part.enabled == frozenset(["gyro.bias.x", "gyro.bias.y", "gyro.bias.z"])
    for name in part.enabled:
        assert part.value(name) == full.value(name)


def test_draw_validation():
    s = load_sensor_set("thesis-laser")
    with pytest.raises(LinerrError, match=r"random draws need an explicit rng"):
        make_draw(s, mode="random")
    with pytest.raises(LinerrError, match=r'draw.mode: "monte"'):
        make_draw(s, mode="monte")
    with pytest.raises(LinerrError, match=r'only: "gyro.bais" matches no source'):
        make_draw(s, only="gyro.bais")
    with pytest.raises(LinerrError, match=r"factor must be a number >= 0"):
        make_draw(s, scale={"gyro": -1.0})
    z = np.zeros((3, 3))
    with pytest.raises(LinerrError, match=r'made for sensor set "ideal"'):
        corrupt_increments(z, z, 0.02, s, Draw.ideal("ideal"))
    with pytest.raises(LinerrError, match=r"must be finite"):
        Draw("thesis-laser", {"gyro.bias.x": float("inf")})
    with pytest.raises(LinerrError, match=r"no source"):
        corrupt_increments(z, z, 0.02, s, Draw("thesis-laser", {"gyro.lag.x": 1e-3}))


def test_input_validation():
    s = SensorSet("one", (SourceSpec("gyro.bias.x", 1e-8),))
    d = make_draw(s)
    z = np.zeros((4, 3))
    with pytest.raises(LinerrError, match=r"delta_theta: expected an \(N, 3\) array"):
        corrupt_increments(np.zeros((4, 2)), z, 0.02, s, d)
    with pytest.raises(LinerrError, match=r"must have one shape"):
        corrupt_increments(z, np.zeros((5, 3)), 0.02, s, d)
    with pytest.raises(LinerrError, match=r"dt: must be a positive"):
        corrupt_increments(z, z, 0.0, s, d)
    with pytest.raises(LinerrError, match=r"NaN"):
        corrupt_increments(z + np.nan, z, 0.02, s, d)


# ------------------------------------------------------------ bias instability (Gauss-Markov)
def test_bias_instability_adds_the_gauss_markov_bias(stream_10min):
    from linerr.sensors import Draw, SensorSet, SourceSpec, corrupt_increments
    from linerr.sensors.markov import markov_samples

    dth, dv, dt = stream_10min
    sigma_g, tau_g = 1e-5, 50.0
    sigma_a, tau_a = 1e-3, 200.0
    sset = SensorSet(
        "gm",
        (
            SourceSpec("gyro.bias_instability.y", sigma_g, correlation_time=tau_g),
            SourceSpec("accel.bias_instability.z", sigma_a, correlation_time=tau_a),
        ),
    )
    draw = Draw("gm", {s.name: s.tolerance for s in sset.sources})
    g, a = corrupt_increments(dth, dv, dt, sset, draw, np.random.default_rng(9))
    # the same normals in the documented order: gyro bias instability, then accelerometer
    rng = np.random.default_rng(9)
    n = len(dth)
    bg = markov_samples(
        np.array([0.0, sigma_g, 0.0]),
        np.full((n, 3), np.exp(-dt / tau_g)),
        rng.standard_normal((n, 3)),
    )
    ba = markov_samples(
        np.array([0.0, 0.0, sigma_a]),
        np.full((n, 3), np.exp(-dt / tau_a)),
        rng.standard_normal((n, 3)),
    )
    # no quantization, scale factor or lag: output = exact + b_k dt, to rounding
    np.testing.assert_allclose(g - dth, bg * dt, rtol=0, atol=1e-18)
    np.testing.assert_allclose(a - dv, ba * dt, rtol=0, atol=1e-16)
    assert np.all(g[:, [0, 2]] == dth[:, [0, 2]])


def test_bias_instability_needs_rng(stream_10min):
    from linerr.sensors import Draw, SensorSet, SourceSpec, corrupt_increments

    dth, dv, dt = stream_10min
    sset = SensorSet("gm", (SourceSpec("gyro.bias_instability.x", 1e-6, correlation_time=9.0),))
    with pytest.raises(LinerrError, match="bias instability is on; pass an explicit rng"):
        corrupt_increments(dth, dv, dt, sset, Draw("gm", {"gyro.bias_instability.x": 1e-6}))
    with pytest.raises(LinerrError, match="must be >= 0"):
        corrupt_increments(dth, dv, dt, sset, Draw("gm", {"gyro.bias_instability.x": -1e-6}))


def test_bias_instability_inputs():
    from linerr.sensors import SensorSet, SourceSpec, error_inputs

    sset = SensorSet("gm", (SourceSpec("accel.bias_instability.x", 2e-4, correlation_time=60.0),))
    inputs = error_inputs(np.zeros((10, 3)), np.zeros((10, 3)), 0.02, sset)
    assert inputs.names == ()
    assert inputs.markov_names == ("accel.bias_instability.x",)
    assert inputs.markov_sigma.tolist() == [2e-4]
    assert inputs.markov_time.tolist() == [60.0]
