"""The compiled high-speed loop against the same equations in plain array form (numpy)."""

from __future__ import annotations

import numpy as np

from linerr.attitude import dcm_from_quat, quat_multiply
from linerr.nav.mechanization import _gather_lanes, _thesis_high_speed, _thesis_high_speed_one


def _q3(s: np.ndarray) -> np.ndarray:
    """Third-order quaternion of a rotation vector (Reynolds 1979, eq. 8)."""
    s2 = float(s @ s)
    return np.concatenate([[1.0 - s2 / 8.0], (0.5 - s2 / 48.0) * s])


def _reference(dtheta, dv, dt, w_ic, q):  # type: ignore[no-untyped-def]
    """The thesis loop sample by sample: staggered matrix, w_ic re-projected, coning term."""
    acc = np.zeros(3)
    for k in range(len(dtheta)):
        d = dtheta[k]
        s = d - dcm_from_quat(q).T @ w_ic * dt
        t = quat_multiply(q, _q3(0.5 * s))
        t = t / np.linalg.norm(t)
        C_mid = dcm_from_quat(t)
        acc = acc + C_mid @ dv[k]
        s = d - C_mid.T @ w_ic * dt
        if k > 0:
            s = s + np.cross(dtheta[k - 1], d) / 12.0
        q = quat_multiply(q, _q3(s))
        q = q / np.linalg.norm(q)
    return q, acc


def _hard_case(seed: int, n: int = 2000) -> tuple[np.ndarray, ...]:
    """0.05 rad per sample (143 deg/s at 50 Hz) on every axis, and a w_ic ten times the earth
    rate plus transport at Mach 1, over 2,000 samples (40 s)."""
    rng = np.random.default_rng(seed)
    dtheta = 0.05 * rng.standard_normal((n, 3))
    dv = 0.2 * rng.standard_normal((n, 3)) + np.array([0.0, 0.0, -9.8 * 0.02])
    w_ic = np.array([1.2e-3, -0.7e-3, 2.0e-3]) * (1.0 + 0.1 * rng.standard_normal(3))
    q0 = np.array([0.9, 0.1, -0.3, 0.2]) + 0.05 * rng.standard_normal(4)
    return dtheta, dv, w_ic, q0 / np.linalg.norm(q0)


def test_high_speed_loop_is_the_array_form_to_rounding() -> None:
    n, dt = 2000, 0.02
    dtheta, dv, w_ic, q0 = _hard_case(8, n)
    q_ref, acc_ref = _reference(dtheta, dv, dt, w_ic, q0)

    q = q0.copy()
    acc = np.zeros(3)
    _thesis_high_speed_one(dtheta, dv, 0, n, 1, dt, q, w_ic.copy(), acc)
    # measured: 2.7e-15 in q and 6.3e-13 m/s in the sum (2,000 normalized products and sums of
    # 2,000 terms: rounding); the bounds leave a factor of 7 and 18, while a missing coning term
    # is 1e-2 off
    assert np.max(np.abs(q - q_ref)) < 2e-14
    assert np.max(np.abs(acc - acc_ref)) < 1e-14 * np.sum(np.abs(dv))


def test_lanes_are_each_run_alone_bit_for_bit() -> None:
    """17 runs through the lane loop (one vector pass of 16 and a lane left over) give each
    run's numbers of the one-run loop exactly, in m-sample steps as the kernel calls it."""
    n, m, dt, lanes = 400, 10, 0.02, 17
    cases = [_hard_case(seed, n) for seed in range(lanes)]
    dth = np.stack([c[0] for c in cases])
    dvs = np.stack([c[1] for c in cases])
    q = np.stack([c[3] for c in cases]).T.copy()
    w = np.stack([c[2] for c in cases]).T.copy()
    acc = np.zeros((3, lanes))
    sd, su = np.empty((m + 1, 3, lanes)), np.empty((m, 3, lanes))
    for k in range(0, n, m):
        _gather_lanes(dth, dvs, k, m, sd, su)
        _thesis_high_speed(sd, su, m, 1 if k == 0 else 0, dt, q, w, acc)
    for r, (dtheta, dv, w_ic, q0) in enumerate(cases):
        q1, acc1 = q0.copy(), np.zeros(3)
        for k in range(0, n, m):
            _thesis_high_speed_one(dtheta, dv, k, m, 1 if k == 0 else 0, dt, q1, w_ic.copy(), acc1)
        np.testing.assert_array_equal(q[:, r], q1)
        np.testing.assert_array_equal(acc[:, r], acc1)
        q_ref, _ = _reference(dtheta, dv, dt, w_ic, q0)  # and the loop is the thesis's
        assert np.max(np.abs(q1 - q_ref)) < 2e-14
