"""Truth trajectory and exact increments (linerr/profile/trajectory.py).

Accuracy checks, each independent of the generator's own quadrature:

* increments against scipy's adaptive QUADPACK quadrature of the dense truth rates;
* kinematic consistency by 4th-order central finite differences of the dense truth;
* a reference strapdown integration of the increments (tests/profile/reference_ins.py: frames of
  4 increments, cubic rate/specific-force reconstruction, Bortz equation by RK4, inertial
  velocity) reproducing the truth attitude and velocity.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from scipy.integrate import IntegrationWarning, quad

from linerr.attitude import dcm_from_euler, dcm_from_quat, quat_from_euler, rotvec_from_dcm
from linerr.earth import FOOT, THESIS_EARTH, WGS84
from linerr.frames import earth_rate_n, transport_rate_n
from linerr.profile import Trajectory, generate_trajectory, load_profile, timeline_rows
from tests.profile.reference_ins import reference_integration


@pytest.fixture(scope="module")
def traj(thesis_trajectory: Trajectory) -> Trajectory:
    """The thesis mission, 30 min at 50 Hz (the session's, tests/conftest.py)."""
    return thesis_trajectory


def span(traj: Trajectory, label: str):
    return next(s for s in traj.segments if s.label == label)


def test_contract_shapes_and_readonly(traj: Trajectory) -> None:
    n = 90_000
    assert traj.sensor_rate == 50.0
    assert traj.dt == pytest.approx(0.02)
    assert traj.time.shape == (n + 1,)
    assert traj.time[-1] == pytest.approx(1800.0, abs=1e-12)
    np.testing.assert_array_equal(traj.time, np.arange(n + 1) / 50.0)
    for name in ("lat", "lon", "alt", "wander"):
        assert getattr(traj, name).shape == (n + 1,)
    for name in ("vel_n", "euler", "omega_ib_b", "f_b"):
        assert getattr(traj, name).shape == (n + 1, 3)
    assert traj.quat_nb.shape == (n + 1, 4)
    assert traj.delta_theta.shape == (n, 3)
    assert traj.delta_v.shape == (n, 3)
    assert traj.C_n_b.shape == (n + 1, 3, 3)
    assert traj.wander[0] == 0.0
    with pytest.raises(ValueError, match="read-only"):
        traj.delta_theta[0, 0] = 1.0
    with pytest.raises(AttributeError):
        traj.sensor_rate = 100.0  # type: ignore[misc]


def test_inline_attitude_formulas_match_attitude_module(traj: Trajectory) -> None:
    k = slice(10_000, 25_000, 7)  # includes snap rolls 1 and 2 and the evasive
    tol = 1e-14  # 1, rounding
    np.testing.assert_allclose(
        traj.evaluate(traj.time[k]).C_n_b, dcm_from_euler(traj.euler[k]), atol=tol
    )
    np.testing.assert_allclose(traj.quat_nb[k], quat_from_euler(traj.euler[k]), atol=tol)


def test_increments_match_adaptive_quadrature(traj: Trajectory) -> None:
    m = traj.model
    brk = m.controls.all_breaks()
    times = traj.time
    picks = set(np.searchsorted(times, brk[2:200:7]) - 1)
    for label in ("snap roll 1", "3.5 g pull-up", "evasive bank left, level off", "loiter"):
        s = span(traj, label)
        picks.add(int(0.5 * (s.t_start + s.t_end) * 50.0))
    picks |= {0, 89_999}
    rel_tol = 1e-12  # relative
    floor_rad, floor_mps = 1e-17, 1e-15  # rad, m/s: double-precision time rounding near 1e3 s
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", IntegrationWarning)
        for k in sorted(picks):
            a, b = times[k], times[k + 1]
            pts = [x for x in brk if a < x < b] or None

            def ref(
                which: int, i: int, a: float = a, b: float = b, pts: list | None = pts
            ) -> float:
                def fun(t: float) -> float:
                    return float(m.rates(np.array([t]))[which][0, i])

                return quad(fun, a, b, points=pts, epsabs=1e-22, epsrel=1e-14, limit=200)[0]

            w_ref = np.array([ref(0, i) for i in range(3)])
            f_ref = np.array([ref(1, i) for i in range(3)])
            err_w = np.linalg.norm(traj.delta_theta[k] - w_ref)
            err_f = np.linalg.norm(traj.delta_v[k] - f_ref)
            assert err_w <= rel_tol * np.linalg.norm(w_ref) + floor_rad, (k, err_w)
            assert err_f <= rel_tol * np.linalg.norm(f_ref) + floor_mps, (k, err_f)


def _fd(fun, t: np.ndarray, h: float) -> np.ndarray:
    """4th-order central difference of fun at t (fun returns arrays time-first).

    Written with differences first so that a constant gives exactly zero.
    """
    return (8.0 * (fun(t + h) - fun(t - h)) - (fun(t + 2 * h) - fun(t - 2 * h))) / (12 * h)


def _smooth_times(traj: Trajectory, n: int = 400, margin: float = 0.15) -> np.ndarray:
    rng = np.random.default_rng(3)
    t = np.sort(rng.uniform(1.0, traj.duration - 1.0, n))
    for label in ("snap roll 1", "3.5 g pull-up", "evasive climb, bank right", "loiter"):
        s = span(traj, label)
        t = np.concatenate([t, rng.uniform(s.t_start, s.t_end, 60)])
    brk = traj.model.controls.all_breaks()
    d = np.min(np.abs(t[:, None] - brk[None, :]), axis=1)
    return np.sort(t[d > margin])


@pytest.mark.parametrize("earth", [THESIS_EARTH, WGS84], ids=["thesis", "wgs84"])
def test_kinematic_consistency(earth) -> None:
    traj = generate_trajectory(load_profile("thesis"), earth, sensor_rate=10.0)
    t = _smooth_times(traj)
    st = traj.evaluate(t)
    ev = traj.evaluate
    # position rates against the velocity; step 0.01 s: position rounding (ulp(lat) R ~ 1e-9 m)
    # / h gives ~1e-7 m/s, truncation h^4 v^(4) / 30 ~ 3e-9 m/s (v^(4) <~ 60 m/s^5 in speed ramps)
    hp = 0.01  # s
    R_N, R_E = earth.radii(st.lat)
    lat_d = _fd(lambda x: ev(x).lat, t, hp)
    lon_d = _fd(lambda x: ev(x).lon, t, hp)
    alt_d = _fd(lambda x: ev(x).alt, t, hp)
    tol_v = 3e-7  # m/s
    np.testing.assert_allclose(lat_d * (R_N + st.alt), st.vel_n[:, 0], atol=tol_v)
    np.testing.assert_allclose(lon_d * (R_E + st.alt) * np.cos(st.lat), st.vel_n[:, 1], atol=tol_v)
    np.testing.assert_allclose(-alt_d, st.vel_n[:, 2], atol=tol_v)
    wander_d = _fd(lambda x: ev(x).wander, t, hp)
    np.testing.assert_allclose(wander_d, lon_d * np.sin(st.lat), atol=1e-13)  # rad/s
    h = 1e-3  # s; truncation h^4 v^(5) / 30 ~ 2e-10, rounding ulp(v) / h ~ 1e-10 m/s^2
    # acceleration and specific force from differences of the velocity
    acc = _fd(lambda x: ev(x).vel_n, t, h)
    np.testing.assert_allclose(acc, st.accel_n, atol=1e-8)  # m/s^2
    w_ie = earth_rate_n(st.lat, earth.rate)
    w_en = transport_rate_n(st.lat, st.alt, st.vel_n, earth)
    f_n = acc + np.cross(2 * w_ie + w_en, st.vel_n) - earth.gravity_n(st.lat, st.alt)
    f_b = np.einsum("nji,nj->ni", st.C_n_b, f_n)
    np.testing.assert_allclose(f_b, st.f_b, atol=1e-8)  # m/s^2
    # body rate from differences of the attitude: C' = C [w_nb x]
    C_d = _fd(lambda x: ev(x).C_n_b, t, h)  # snap rolls: C^(5) ~ p^5 needs the short step
    W = np.einsum("nji,njk->nik", st.C_n_b, C_d)
    w_nb = np.stack([W[:, 2, 1], W[:, 0, 2], W[:, 1, 0]], axis=-1)
    w_ib = w_nb + np.einsum("nji,nj->ni", st.C_n_b, w_ie + w_en)
    np.testing.assert_allclose(w_ib, st.omega_ib_b, atol=1e-8)  # rad/s


def test_physical_sanity(traj: Trajectory) -> None:
    t = np.linspace(0.0, traj.duration, 180_001)
    st = traj.evaluate(t)
    assert st.alt.min() > 200 * FOOT  # m, "safely above the ground"
    assert st.alt.min() > 480 * FOOT
    # 3.5 g pull-up: the design peak is exact; the truth adds earth curvature (V^2/R ~ 1e-3 g)
    s = span(traj, "3.5 g pull-up")
    sp = traj.evaluate(np.linspace(s.t_start, s.t_end, 4001))
    assert sp.load_factor.max() == pytest.approx(3.5, abs=3e-3)  # g
    design = traj.model.controls.evaluate(sp.t).load_factor.max()
    assert design == pytest.approx(3.5, abs=1e-7)  # g (sampled at 1 ms: the peak is exact)
    # loiter: 30 deg bank, turn rate g tan(bank) / V, three turns, ends heading north
    s = span(traj, "loiter")
    tl = np.linspace(s.t_start + 5.0, s.t_end - 5.0, 2001)
    sl = traj.evaluate(tl)
    np.testing.assert_allclose(np.degrees(sl.euler[:, 0]), 30.0, atol=1e-9)  # deg
    psi_d = _fd(lambda x: traj.evaluate(x).heading, tl, 1e-3)
    g_ref = traj.model.controls.g_ref
    np.testing.assert_allclose(psi_d, g_ref * math.tan(math.radians(30.0)) / sl.speed, rtol=1e-9)
    g_local = np.linalg.norm(THESIS_EARTH.gravity_n(sl.lat, sl.alt), axis=1)
    np.testing.assert_allclose(psi_d, g_local * math.tan(math.radians(30.0)) / sl.speed, rtol=2e-3)
    end = traj.evaluate(np.array([s.t_end]))
    assert end.heading[0] - traj.evaluate(np.array([s.t_start])).heading[0] == pytest.approx(
        2 * math.pi * 3 - traj.evaluate(np.array([s.t_start])).heading[0], abs=1e-9
    )
    assert math.remainder(end.heading[0], 2 * math.pi) == pytest.approx(0.0, abs=1e-12)
    assert s.t_end == pytest.approx(1620.0, abs=0.5)  # s, thesis "about 1,620 s"
    assert traj.segments[1].t_start == 100.0  # descent at 100 s
    # each snap roll turns the body 360 deg about its x axis, in the stated direction
    for label, sign in (("snap roll 1", 1), ("snap roll 2", -1), ("snap roll 3", 1)):
        s = span(traj, label)
        c = traj.model.controls.evaluate(np.array([s.t_start, s.t_end]))
        assert c.snap[1] - c.snap[0] == pytest.approx(sign * 2 * math.pi, abs=1e-12)
        k0, k1 = int(np.ceil(s.t_start * 50)), int(np.floor(s.t_end * 50))
        roll_gyro = traj.delta_theta[k0 - 1 : k1 + 1, 0].sum()
        assert roll_gyro == pytest.approx(sign * 2 * math.pi, abs=2e-3)  # rad (earth rate etc.)
    rows = timeline_rows(traj)
    assert len(rows) == len(traj.segments)
    assert max(r.max_load_factor for r in rows) == pytest.approx(3.5, abs=0.01)


def test_duration_extends_and_truncates() -> None:
    spec = load_profile("thesis")
    long = generate_trajectory(spec, THESIS_EARTH, sensor_rate=5.0, duration=5040.0)
    assert long.time[-1] == pytest.approx(5040.0)
    assert long.segments[-1].t_end == 5040.0
    assert long.segments[-1].label == "level"
    short = generate_trajectory(spec, THESIS_EARTH, sensor_rate=5.0, duration=600.0)
    assert short.time[-1] == pytest.approx(600.0)
    assert short.segments[-1].t_end == 600.0
    k = len(short.time)
    np.testing.assert_allclose(short.vel_n, long.vel_n[:k], atol=1e-9)  # m/s
    with pytest.raises(ValueError, match="sensor_rate"):
        generate_trajectory(spec, THESIS_EARTH, sensor_rate=0.0)


def test_higher_sensor_rate_increments_add_up(traj: Trajectory) -> None:
    fast = generate_trajectory(
        load_profile("thesis"), THESIS_EARTH, sensor_rate=200.0, duration=520.0
    )
    n = 520 * 50
    np.testing.assert_allclose(
        fast.delta_theta.reshape(-1, 4, 3).sum(1), traj.delta_theta[:n], atol=1e-15
    )  # rad
    np.testing.assert_allclose(
        fast.delta_v.reshape(-1, 4, 3).sum(1), traj.delta_v[:n], atol=1e-13
    )  # m/s


def _reference_errors(traj: Trajectory) -> tuple[float, float]:
    _, k, C_ref, v_ref = reference_integration(traj, K=4, substeps=4)
    C_true = dcm_from_quat(np.asarray(traj.quat_nb)[k])
    att = np.linalg.norm(rotvec_from_dcm(np.einsum("nij,nkj->nik", C_ref, C_true)), axis=1)
    vel = np.linalg.norm(v_ref - traj.vel_n[k], axis=1)
    return float(att.max()), float(vel.max())


def test_reference_integration_30min_100hz() -> None:
    traj = generate_trajectory(load_profile("thesis"), THESIS_EARTH, sensor_rate=100.0)
    att, vel = _reference_errors(traj)
    # measured: 6.1e-10 rad, 2.8e-6 m/s (the reference algorithm's own error, ~h^4)
    assert att <= 1e-9  # rad
    assert vel <= 1e-5  # m/s


@pytest.mark.slow
@pytest.mark.parametrize("earth", [THESIS_EARTH, WGS84], ids=["thesis", "wgs84"])
def test_reference_integration_84min_200hz(earth) -> None:
    traj = generate_trajectory(load_profile("thesis"), earth, sensor_rate=200.0, duration=5040.0)
    att, vel = _reference_errors(traj)
    # measured (thesis earth): ~5e-11 rad, ~2e-6 m/s over 84 min
    assert att <= 1e-9  # rad (issue: <= 1e-8)
    assert vel <= 1e-5  # m/s


def test_rates_equal_the_full_state() -> None:
    """TruthModel.rates (compiled) gives evaluate's omega_ib_b and f_b to rounding past the
    numpy chunk size: the structural modal response relies on it."""
    import linerr.profile.trajectory as tmod
    from linerr.earth import THESIS_EARTH
    from linerr.profile import generate_trajectory, load_profile

    tr = generate_trajectory(load_profile("thesis"), THESIS_EARTH, duration=600.0)
    t = np.linspace(0.0, 600.0, tmod._CHUNK + 12_345)
    w, f = tr.model.rates(t)
    st = tr.evaluate(t)
    # a few units in the last place (tests/profile/test_kernels.py: 8 x 2.2e-16 of the scale)
    np.testing.assert_allclose(w, st.omega_ib_b, rtol=0, atol=2e-15)  # rad/s, |w| <~ 3.2
    np.testing.assert_allclose(f, st.f_b, rtol=0, atol=2e-14)  # m/s^2, |f| <~ 35
