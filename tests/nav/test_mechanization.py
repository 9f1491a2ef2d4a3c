"""The compiled high-speed loop against the same equations in plain array form (numpy)."""

from __future__ import annotations

import numpy as np

from linerr.attitude import dcm_from_quat, quat_multiply
from linerr.nav.mechanization import _thesis_high_speed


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


def test_high_speed_loop_is_the_array_form_to_rounding() -> None:
    # a hard case: 0.05 rad per sample (143 deg/s at 50 Hz) on every axis, and a w_ic ten times
    # the earth rate plus transport at Mach 1, over 2,000 samples (40 s)
    rng = np.random.default_rng(8)
    n, dt = 2000, 0.02
    dtheta = 0.05 * rng.standard_normal((n, 3))
    dv = 0.2 * rng.standard_normal((n, 3)) + np.array([0.0, 0.0, -9.8 * dt])
    w_ic = np.array([1.2e-3, -0.7e-3, 2.0e-3])
    q0 = np.array([0.9, 0.1, -0.3, 0.2])
    q0 = q0 / np.linalg.norm(q0)
    q_ref, acc_ref = _reference(dtheta, dv, dt, w_ic, q0)

    q = q0.copy()
    acc = np.zeros(3)
    k = _thesis_high_speed(dtheta, dv, dt, 0, n, True, q, w_ic.copy(), acc)
    assert k == n
    # measured: 2.7e-15 in q and 6.3e-13 m/s in the sum (2,000 normalized products and sums of
    # 2,000 terms: rounding); the bounds leave a factor of 7 and 18, while a missing coning term
    # is 1e-2 off
    assert np.max(np.abs(q - q_ref)) < 2e-14
    assert np.max(np.abs(acc - acc_ref)) < 1e-14 * np.sum(np.abs(dv))
