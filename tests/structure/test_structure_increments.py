"""The compiled increments and modal response against their array formulation."""

from __future__ import annotations

import numpy as np
import pytest

from linerr.structure import ModalResponse, modal_response, sensor_increments, sensor_motion
from linerr.structure.response import _simpson_weights
from tests.structure.array_form import cross, rotate_by_rotvec


def _simpson(y: np.ndarray, m: int, h: float) -> np.ndarray:
    """Composite Simpson integral over each block of m fine steps, (N m + 1, 3) -> (N, 3), as
    the array formulation summed it."""
    n = (y.shape[0] - 1) // m
    w = _simpson_weights(m, h)
    idx = np.arange(n)[:, None] * m + np.arange(m + 1)[None, :]
    return np.einsum("nk,nkj->nj", np.broadcast_to(w, idx.shape), y[idx])


def _array_increments(response, x: float, coupling: str, lever_arm: bool) -> dict:
    """sensor_increments written with (n_time, 3) arrays (the implementation before the
    compiled pass), from the public motion and the row-wise kernels."""
    spec = response.spec
    m = response.substeps
    h = 1.0 / (response.sensor_rate * m)
    beta, beta_d, u, u_d, u_dd = sensor_motion(response, x)
    w, alpha, f = response.omega_b, response.alpha_b, response.f_b
    r0 = np.array([spec.reference_station - x, 0.0, 0.0]) if lever_arm else np.zeros(3)
    lev_rigid = cross(alpha, r0) + cross(w, cross(w, r0))
    lev_flex = cross(alpha, u) + cross(w, cross(w, u)) + 2.0 * cross(w, u_d)
    g1 = np.zeros_like(w)
    a1 = lev_rigid + lev_flex
    if coupling == "kinematic":
        g1 = -cross(beta, w)
        a1 = a1 - cross(beta, f + lev_rigid)
    idx = np.arange(0, beta.shape[0], m)
    out = {
        "dtheta_first": np.diff(beta[idx], axis=0) + _simpson(g1, m, h),
        "dv_first": np.diff(u_d[idx], axis=0) + _simpson(a1, m, h),
        "beta": beta[idx],
        "u": u[idx],
        "u_dot": u_d[idx],
    }
    if coupling == "kinematic":
        nb = np.ascontiguousarray(-beta)
        w_s = rotate_by_rotvec(nb, np.ascontiguousarray(w)) + beta_d - 0.5 * cross(beta, beta_d)
        f_s = rotate_by_rotvec(nb, np.ascontiguousarray(f + lev_rigid + lev_flex + u_dd))
        out["dtheta_second"] = _simpson(w_s - w - beta_d - g1, m, h)
        out["dv_second"] = _simpson(f_s - f - u_dd - a1, m, h)
    else:
        out["dtheta_second"] = np.zeros_like(out["dtheta_first"])
        out["dv_second"] = np.zeros_like(out["dv_first"])
    return out


@pytest.fixture(scope="module")
def short_response(short_mission) -> ModalResponse:
    return modal_response(short_mission)


@pytest.mark.parametrize("coupling", ["kinematic", "additive"])
@pytest.mark.parametrize(("station", "lever_arm"), [(2.0, True), (10.6, True), (18.0, False)])
def test_compiled_increments_equal_the_array_formulation(
    short_response, coupling: str, station: float, lever_arm: bool
) -> None:
    """Point by point the same operations in the same order: equal but for the order of the
    Simpson sums (bit for bit on the machine this was written on)."""
    inc = sensor_increments(short_response, station, coupling=coupling, lever_arm=lever_arm)
    ref = _array_increments(short_response, station, coupling, lever_arm)
    for name, expected in ref.items():
        got = getattr(inc, name)
        assert got.shape == expected.shape
        # a 9-term sum in another order: a few ulp of the largest term (rad, m/s, m)
        atol = 8 * np.finfo(float).eps * max(float(np.max(np.abs(expected))), 1e-300)
        np.testing.assert_allclose(got, expected, rtol=0.0, atol=atol, err_msg=name)
    if coupling == "kinematic":
        assert np.max(np.abs(inc.dv_second)) > 0.0  # the second-order part is exercised


def test_response_arrays_are_read_only_and_callers_arrays_are_copied(short_response) -> None:
    r = short_response
    for a in (r.time, r.eta, r.eta_dot, r.eta_ddot, r.omega_b, r.alpha_b, r.f_b, *r.loads.values()):
        assert not a.flags.writeable
    mine = np.array(r.eta)  # a caller's writable array: frozen as a copy, the caller's stays
    other = ModalResponse(
        spec=r.spec,
        sensor_rate=r.sensor_rate,
        substeps=r.substeps,
        time=r.time,
        eta=mine,
        eta_dot=r.eta_dot,
        eta_ddot=r.eta_ddot,
        loads=dict(r.loads),
        omega_b=r.omega_b,
        alpha_b=r.alpha_b,
        f_b=r.f_b,
    )
    assert mine.flags.writeable
    assert other.eta is not mine
    assert np.array_equal(other.eta, mine)
    assert other.eta_dot is r.eta_dot  # already frozen and owning its data: kept, not copied


def test_angular_acceleration_is_never_less_accurate_than_the_central_difference(
    short_mission,
) -> None:
    """The grid's 8th-order differences where the rates are smooth, the +-1e-4 s central
    difference (the previous method, at every point) elsewhere: against a Richardson reference
    (error O(e^4)), the new value is nowhere farther off than the old one by more than rounding.

    Measured: 4 min mission, new - old <= 6.5e-12 rad/s^2, old kept at 1973 of 96001 points
    (the snap rolls' kinks, the ends); 30-min mission (not run here), old kept at 11259 of
    720001 points, nowhere worse than the old value by more than 6.9e-12, and within 3.2e-11 of
    the reference where the old one is off by up to 2.1e-8 (its e^2/6 truncation in the rolls)."""
    from linerr.structure.response import _DIFF_STEP, _truth_rates

    tr = short_mission
    h = 1.0 / (tr.sensor_rate * 8)  # s
    t = np.arange((tr.time.size - 1) * 8 + 1) * h
    t[-1] = min(t[-1], float(tr.time[-1]))
    w, alpha, f = _truth_rates(tr, t, h)
    w_ref, f_ref = tr.model.rates(t)
    assert np.array_equal(w, w_ref)
    assert np.array_equal(f, f_ref)

    def central(e: float) -> np.ndarray:
        tp = np.minimum(t + e, float(tr.time[-1]))
        tm = np.maximum(t - e, 0.0)
        return (tr.model.rates(tp)[0] - tr.model.rates(tm)[0]) / (tp - tm)[:, None]

    old = central(_DIFF_STEP)
    ref = (4.0 * central(0.5 * _DIFF_STEP) - old) / 3.0
    kept = np.all(alpha == old, axis=1)
    assert kept[0]  # the ends
    assert kept[-1]
    assert 0 < kept.sum() < 0.05 * t.size  # kinks fall back, the smooth majority does not
    worse = np.abs(alpha - ref) - np.abs(old - ref)  # rad/s^2
    assert np.max(worse) <= 1e-10


def _array_sensed_rates(response, x: float, coupling: str, lever_arm: bool):
    """sensed_rates with (n_time, 3) arrays (the implementation before the compiled pass)."""
    spec = response.spec
    beta, beta_d, u, u_d, u_dd = sensor_motion(response, x)
    w, alpha, f = response.omega_b, response.alpha_b, response.f_b
    r = u + (np.array([spec.reference_station - x, 0.0, 0.0]) if lever_arm else 0.0)
    full = f + cross(alpha, r) + cross(w, cross(w, r)) + 2.0 * cross(w, u_d) + u_dd
    if coupling == "additive":
        return w + beta_d, full
    nb = np.ascontiguousarray(-beta)
    w_s = rotate_by_rotvec(nb, np.ascontiguousarray(w)) + beta_d - 0.5 * cross(beta, beta_d)
    return w_s, rotate_by_rotvec(nb, np.ascontiguousarray(full))


def _array_algorithm_error(w, f, m: int, h: float, algorithm: str):
    """The coning / sculling increment errors with (N, m+1, 3) arrays (the previous form)."""
    n = (w.shape[0] - 1) // m
    idx = np.arange(n)[:, None] * m + np.arange(m + 1)[None, :]
    wi = w[idx]
    fi = f[idx]
    incr_w = 0.5 * h * (wi[:, 1:] + wi[:, :-1])
    incr_f = 0.5 * h * (fi[:, 1:] + fi[:, :-1])
    th = np.concatenate([np.zeros((n, 1, 3)), np.cumsum(incr_w, axis=1)], axis=1)
    v = np.concatenate([np.zeros((n, 1, 3)), np.cumsum(incr_f, axis=1)], axis=1)
    wts = np.ones(m + 1)
    wts[1:-1:2] = 4.0
    wts[2:-1:2] = 2.0
    wts *= h / 3.0
    coning = 0.5 * np.einsum("k,nkj->nj", wts, np.cross(th, wi))
    scul = 0.5 * np.einsum("k,nkj->nj", wts, np.cross(th, fi) + np.cross(v, wi))
    dth = _simpson(w, m, h)
    if algorithm == "exact":
        return np.zeros((n, 3)), np.zeros((n, 3))
    applied = np.zeros((n, 3))
    if algorithm == "thesis":
        applied[1:] = np.cross(dth[:-1], dth[1:]) / 12.0
    return applied - coning, -scul


def _close(got: np.ndarray, expected: np.ndarray, name: str) -> None:
    """Equal but for the order of a 9-term sum: a few ulp of the largest value."""
    assert got.shape == expected.shape
    atol = 8 * np.finfo(float).eps * max(float(np.max(np.abs(expected))), 1e-300)
    np.testing.assert_allclose(got, expected, rtol=0.0, atol=atol, err_msg=name)


@pytest.mark.parametrize("coupling", ["kinematic", "additive"])
@pytest.mark.parametrize(("station", "lever_arm"), [(2.0, True), (18.0, False)])
def test_compiled_sensed_rates_and_rectification_equal_the_array_formulation(
    short_response, coupling: str, station: float, lever_arm: bool
) -> None:
    from linerr.structure.linear import _algorithm_error, rectification_increments
    from linerr.structure.response import sensed_rates

    r = short_response
    w_s, f_s = sensed_rates(r, station, coupling=coupling, lever_arm=lever_arm)
    w_ref, f_ref = _array_sensed_rates(r, station, coupling, lever_arm)
    assert np.array_equal(w_s, w_ref)  # point by point, no sums: bit for bit
    assert np.array_equal(f_s, f_ref)
    m = r.substeps
    h = 1.0 / (r.sensor_rate * m)  # s
    for algorithm in ("thesis", "thesis-literal", "exact"):
        got = _algorithm_error(w_s, f_s, m, h, algorithm)
        expected = _array_algorithm_error(w_ref, f_ref, m, h, algorithm)
        for g, e, name in zip(got, expected, ("dtheta", "dv"), strict=True):
            _close(g, e, f"{algorithm} {name}")
    rth, rv = rectification_increments(r, station, coupling=coupling, lever_arm=lever_arm)
    e_th, e_v = _array_algorithm_error(w_ref, f_ref, m, h, "thesis")
    b_th, b_v = _array_algorithm_error(np.asarray(r.omega_b), np.asarray(r.f_b), m, h, "thesis")
    # a difference of two nearly equal errors: the tolerance of each, not of the difference
    for got, a, b, name in ((rth, e_th, b_th, "dtheta"), (rv, e_v, b_v, "dv")):
        atol = 8 * np.finfo(float).eps * max(float(np.max(np.abs(a))), float(np.max(np.abs(b))))
        np.testing.assert_allclose(got, a - b, rtol=0.0, atol=atol, err_msg=name)
    assert np.max(np.abs(rv)) > 0.0
