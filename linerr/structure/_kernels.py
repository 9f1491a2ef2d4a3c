"""Compiled helpers of the structural-mode model (numba)."""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray

__all__ = [
    "grid_derivative",
    "modal_sum",
    "mode_recursion",
    "station_increments",
]

FloatArray = NDArray[np.float64]


@njit(cache=True, nogil=True, error_model="numpy")
def modal_sum(
    eta: FloatArray,
    eta_dot: FloatArray,
    eta_ddot: FloatArray,
    rot_axis: NDArray[np.intp],
    rot_coef: FloatArray,
    disp_axis: NDArray[np.intp],
    disp_coef: FloatArray,
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray]:  # pragma: no cover
    """Instrument rotation and displacement from the modal coordinates, mode by mode.

    Mode ``j`` adds ``rot_coef[j] * eta[:, j]`` to rotation axis ``rot_axis[j]`` (and its rate
    from ``eta_dot``), and ``disp_coef[j] * eta[:, j]`` to displacement axis ``disp_axis[j]``
    (and its two derivatives), in mode order: the sums of ``sensor_motion``, bit for bit.

    Returns
    -------
    beta, beta_dot, u, u_dot, u_ddot : ndarray, shape (n_time, 3)
    """
    nt = eta.shape[0]
    nm = eta.shape[1]
    beta = np.zeros((nt, 3))
    beta_d = np.zeros((nt, 3))
    u = np.zeros((nt, 3))
    u_d = np.zeros((nt, 3))
    u_dd = np.zeros((nt, 3))
    for k in range(nt):
        for j in range(nm):
            ia = rot_axis[j]
            iu = disp_axis[j]
            cb = rot_coef[j]
            cu = disp_coef[j]
            beta[k, ia] += cb * eta[k, j]
            beta_d[k, ia] += cb * eta_dot[k, j]
            u[k, iu] += cu * eta[k, j]
            u_d[k, iu] += cu * eta_dot[k, j]
            u_dd[k, iu] += cu * eta_ddot[k, j]
    return beta, beta_d, u, u_d, u_dd


@njit(cache=True, nogil=True, error_model="numpy")
def mode_recursion(
    loads: FloatArray,
    load_index: NDArray[np.intp],
    load_coef: FloatArray,
    n_terms: NDArray[np.intp],
    A: FloatArray,
    B: FloatArray,
    C: FloatArray,
    D: FloatArray,
    eta: FloatArray,
    eta_dot: FloatArray,
    eta_ddot: FloatArray,
) -> None:  # pragma: no cover - compiled
    """Every mode's sampled state space, run from rest on its modal force, in one pass.

    Mode ``j``'s force is ``Q[k] = sum_i load_coef[j, i] * loads[load_index[j, i], k]`` over
    its first ``n_terms[j]`` terms, added in that order (from 0); its discrete system
    ``x[k+1] = A[j] x[k] + B[j] Q[k]``, ``y[k] = C[j] x[k] + D[j] Q[k]`` starts at ``x[0] = 0``.

    Parameters
    ----------
    loads : ndarray, shape (n_loads, n)
        Load inputs on the grid (m/s^2 and rad/s^2).
    load_index : ndarray of intp, shape (n_modes, n_max)
        Rows of ``loads`` forcing each mode.
    load_coef : ndarray, shape (n_modes, n_max)
        Their coefficients (1 and m).
    n_terms : ndarray of intp, shape (n_modes,)
        Terms used per mode.
    A, B, C, D : ndarray, shapes (n_modes, 2, 2), (n_modes, 2), (n_modes, 3, 2), (n_modes, 3)
        The discrete systems (one input, outputs eta, eta_dot, eta_ddot).
    eta, eta_dot, eta_ddot : ndarray, shape (n, n_modes)
        Filled with the outputs: m, m/s, m/s^2 (allocated by the caller, so that they are
        numpy-owned).
    """
    n = loads.shape[1]
    nm = A.shape[0]
    # each mode's 15 coefficients in one contiguous row (measured about 3x faster than
    # indexing A, B, C, D inside the loop)
    K = np.empty((nm, 15))
    for j in range(nm):
        K[j, 0], K[j, 1], K[j, 2], K[j, 3] = A[j, 0, 0], A[j, 0, 1], A[j, 1, 0], A[j, 1, 1]
        K[j, 4], K[j, 5] = B[j, 0], B[j, 1]
        K[j, 6], K[j, 7], K[j, 8] = C[j, 0, 0], C[j, 0, 1], C[j, 1, 0]
        K[j, 9], K[j, 10], K[j, 11] = C[j, 1, 1], C[j, 2, 0], C[j, 2, 1]
        K[j, 12], K[j, 13], K[j, 14] = D[j, 0], D[j, 1], D[j, 2]
    x = np.zeros((nm, 2))
    for k in range(n):
        for j in range(nm):
            q = 0.0
            for i in range(n_terms[j]):
                q += load_coef[j, i] * loads[load_index[j, i], k]
            s0 = x[j, 0]
            s1 = x[j, 1]
            c = K[j]
            eta[k, j] = c[6] * s0 + c[7] * s1 + c[12] * q
            eta_dot[k, j] = c[8] * s0 + c[9] * s1 + c[13] * q
            eta_ddot[k, j] = c[10] * s0 + c[11] * s1 + c[14] * q
            x[j, 0] = c[0] * s0 + c[1] * s1 + c[4] * q
            x[j, 1] = c[2] * s0 + c[3] * s1 + c[5] * q


@njit(cache=True, nogil=True, inline="always", error_model="numpy")
def _cr(
    a0: float, a1: float, a2: float, b0: float, b1: float, b2: float
) -> tuple[float, float, float]:  # pragma: no cover - compiled
    return a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0


@njit(cache=True, nogil=True, inline="always", error_model="numpy")
def _rot_coefficients(v0: float, v1: float, v2: float) -> tuple[float, float]:  # pragma: no cover
    """Rodrigues coefficients ``a = sin(t) / t`` and ``b = (1 - cos t) / t^2`` of the rotation
    vector ``v``, ``t = |v|`` (series below 1e-8 rad)."""
    th = math.sqrt(v0 * v0 + v1 * v1 + v2 * v2)
    if th < 1e-8:
        a = 1.0 - th * th / 6.0
        b = 0.5 - th * th / 24.0
    else:
        a = math.sin(th) / th
        b = (1.0 - math.cos(th)) / (th * th)
    return a, b


@njit(cache=True, nogil=True, inline="always", error_model="numpy")
def _rot(
    v0: float, v1: float, v2: float, a: float, b: float, x0: float, x1: float, x2: float
) -> tuple[float, float, float]:  # pragma: no cover - compiled
    """``exp([v x]) x = x + a (v x x) + b (v x (v x x))``, ``a`` and ``b`` from
    :func:`_rot_coefficients`."""
    c0 = v1 * x2 - v2 * x1
    c1 = v2 * x0 - v0 * x2
    c2 = v0 * x1 - v1 * x0
    d0 = v1 * c2 - v2 * c1
    d1 = v2 * c0 - v0 * c2
    d2 = v0 * c1 - v1 * c0
    return x0 + a * c0 + b * d0, x1 + a * c1 + b * d1, x2 + a * c2 + b * d2


@njit(cache=True, nogil=True, inline="always", error_model="numpy")
def _modal_motion(
    k: int,
    eta: FloatArray,
    eta_dot: FloatArray,
    eta_ddot: FloatArray,
    rot_axis: NDArray[np.intp],
    rot_coef: FloatArray,
    disp_axis: NDArray[np.intp],
    disp_coef: FloatArray,
    mot: FloatArray,
) -> None:  # pragma: no cover - compiled
    """The station's motion at fine point ``k`` into ``mot`` (15): beta, beta_dot, u, u_dot,
    u_ddot, each (3,), the modes added in order (:func:`modal_sum` at one point)."""
    for i in range(15):
        mot[i] = 0.0
    for j in range(eta.shape[1]):
        ia = rot_axis[j]
        iu = disp_axis[j]
        cb = rot_coef[j]
        cu = disp_coef[j]
        mot[ia] += cb * eta[k, j]
        mot[3 + ia] += cb * eta_dot[k, j]
        mot[6 + iu] += cu * eta[k, j]
        mot[9 + iu] += cu * eta_dot[k, j]
        mot[12 + iu] += cu * eta_ddot[k, j]


@njit(cache=True, nogil=True, error_model="numpy")
def _integrands(
    k: int,
    eta: FloatArray,
    eta_dot: FloatArray,
    eta_ddot: FloatArray,
    rot_axis: NDArray[np.intp],
    rot_coef: FloatArray,
    disp_axis: NDArray[np.intp],
    disp_coef: FloatArray,
    w: FloatArray,
    alpha: FloatArray,
    f: FloatArray,
    r0: FloatArray,
    kinematic: bool,
    mot: FloatArray,
    out: FloatArray,
) -> None:  # pragma: no cover - compiled
    """Motion (``mot``: beta, beta_dot, u, u_dot, u_ddot) and the increment integrands
    (``out``: g1, a1, g2, a2) at fine point ``k``, in :func:`sensor_increments`' order."""
    _modal_motion(k, eta, eta_dot, eta_ddot, rot_axis, rot_coef, disp_axis, disp_coef, mot)
    b0, b1, b2 = mot[0], mot[1], mot[2]
    bd0, bd1, bd2 = mot[3], mot[4], mot[5]
    u0, u1, u2 = mot[6], mot[7], mot[8]
    ud0, ud1, ud2 = mot[9], mot[10], mot[11]
    udd0, udd1, udd2 = mot[12], mot[13], mot[14]
    w0, w1, w2 = w[k, 0], w[k, 1], w[k, 2]
    al0, al1, al2 = alpha[k, 0], alpha[k, 1], alpha[k, 2]
    f0, f1, f2 = f[k, 0], f[k, 1], f[k, 2]
    # lev_rigid = alpha x r0 + w x (w x r0)
    p0, p1, p2 = _cr(al0, al1, al2, r0[0], r0[1], r0[2])
    q0, q1, q2 = _cr(w0, w1, w2, r0[0], r0[1], r0[2])
    q0, q1, q2 = _cr(w0, w1, w2, q0, q1, q2)
    lr0, lr1, lr2 = p0 + q0, p1 + q1, p2 + q2
    # lev_flex = alpha x u + w x (w x u) + 2 w x u_dot
    p0, p1, p2 = _cr(al0, al1, al2, u0, u1, u2)
    q0, q1, q2 = _cr(w0, w1, w2, u0, u1, u2)
    q0, q1, q2 = _cr(w0, w1, w2, q0, q1, q2)
    s0, s1, s2 = _cr(w0, w1, w2, ud0, ud1, ud2)
    lf0 = (p0 + q0) + 2.0 * s0
    lf1 = (p1 + q1) + 2.0 * s1
    lf2 = (p2 + q2) + 2.0 * s2
    a10, a11, a12 = lr0 + lf0, lr1 + lf1, lr2 + lf2
    g10, g11, g12 = 0.0, 0.0, 0.0
    g20, g21, g22 = 0.0, 0.0, 0.0
    a20, a21, a22 = 0.0, 0.0, 0.0
    if kinematic:
        c0, c1, c2 = _cr(b0, b1, b2, w0, w1, w2)
        g10, g11, g12 = -c0, -c1, -c2
        c0, c1, c2 = _cr(b0, b1, b2, f0 + lr0, f1 + lr1, f2 + lr2)
        a10, a11, a12 = a10 - c0, a11 - c1, a12 - c2
        # the instrument axes turned by -beta
        n0, n1, n2 = -b0, -b1, -b2
        ra, rb = _rot_coefficients(n0, n1, n2)  # one rotation for both vectors
        r_0, r_1, r_2 = _rot(n0, n1, n2, ra, rb, w0, w1, w2)
        c0, c1, c2 = _cr(b0, b1, b2, bd0, bd1, bd2)
        ws0 = (r_0 + bd0) - 0.5 * c0
        ws1 = (r_1 + bd1) - 0.5 * c1
        ws2 = (r_2 + bd2) - 0.5 * c2
        fs0, fs1, fs2 = _rot(
            n0,
            n1,
            n2,
            ra,
            rb,
            ((f0 + lr0) + lf0) + udd0,
            ((f1 + lr1) + lf1) + udd1,
            ((f2 + lr2) + lf2) + udd2,
        )
        g20 = ((ws0 - w0) - bd0) - g10
        g21 = ((ws1 - w1) - bd1) - g11
        g22 = ((ws2 - w2) - bd2) - g12
        a20 = ((fs0 - f0) - udd0) - a10
        a21 = ((fs1 - f1) - udd1) - a11
        a22 = ((fs2 - f2) - udd2) - a12
    out[0], out[1], out[2] = g10, g11, g12
    out[3], out[4], out[5] = a10, a11, a12
    out[6], out[7], out[8] = g20, g21, g22
    out[9], out[10], out[11] = a20, a21, a22


@njit(cache=True, nogil=True, error_model="numpy")
def station_increments(
    eta: FloatArray,
    eta_dot: FloatArray,
    eta_ddot: FloatArray,
    rot_axis: NDArray[np.intp],
    rot_coef: FloatArray,
    disp_axis: NDArray[np.intp],
    disp_coef: FloatArray,
    w: FloatArray,
    alpha: FloatArray,
    f: FloatArray,
    r0: FloatArray,
    weights: FloatArray,
    kinematic: bool,
    dth1: FloatArray,
    dv1: FloatArray,
    dth2: FloatArray,
    dv2: FloatArray,
    beta_s: FloatArray,
    u_s: FloatArray,
    ud_s: FloatArray,
) -> None:  # pragma: no cover - compiled
    """The increments of ``linerr.structure.response.sensor_increments`` in one pass.

    Point by point the same operations, in the same order, as the array expressions of
    ``sensor_motion`` and ``sensor_increments`` (the motion of :func:`modal_sum`, cross products,
    Rodrigues rotations), without their
    (n_time, 3) temporaries; each sensor interval's integrals are the Simpson sums
    ``sum_q weights[q] * y[i m + q]`` over its ``m + 1`` fine points, added in ``q`` order.

    Parameters
    ----------
    eta, eta_dot, eta_ddot : ndarray, shape (n_time, n_modes)
        Modal coordinates (m, m/s, m/s^2), ``n_time = N m + 1``.
    rot_axis, rot_coef, disp_axis, disp_coef : ndarray, shape (n_modes,)
        Per mode: the rotation axis and slope (1/m), the displacement axis and shape value.
    w, alpha, f : ndarray, shape (n_time, 3)
        Rigid body rate (rad/s), angular acceleration (rad/s^2), specific force (m/s^2).
    r0 : ndarray, shape (3,)
        Rigid lever arm, m.
    weights : ndarray, shape (m + 1,)
        Simpson weights of one interval, s.
    kinematic : bool
        Kinematic coupling (else additive: no second-order part, zeros).
    dth1, dv1, dth2, dv2 : ndarray, shape (N, 3)
        Filled with dtheta_first, dv_first, dtheta_second, dv_second: rad, m/s.
    beta_s, u_s, ud_s : ndarray, shape (N + 1, 3)
        Filled with beta, u, u_dot at the sensor instants: rad, m, m/s.
    """
    m = weights.shape[0] - 1
    n = (eta.shape[0] - 1) // m
    mot = np.empty(15)
    y = np.empty(12)
    first = np.empty(12)  # integrands at an interval's first point (the last one's end)
    acc = np.empty(12)
    _integrands(
        0, eta, eta_dot, eta_ddot, rot_axis, rot_coef, disp_axis, disp_coef, w, alpha, f, r0,
        kinematic, mot, first,
    )  # fmt: skip
    for c in range(3):
        beta_s[0, c] = mot[c]
        u_s[0, c] = mot[6 + c]
        ud_s[0, c] = mot[9 + c]
    for i in range(n):
        for c in range(12):
            acc[c] = weights[0] * first[c]
        for q in range(1, m + 1):
            _integrands(
                i * m + q, eta, eta_dot, eta_ddot, rot_axis, rot_coef, disp_axis, disp_coef,
                w, alpha, f, r0, kinematic, mot, y,
            )  # fmt: skip
            wq = weights[q]
            for c in range(12):
                acc[c] += wq * y[c]
        for c in range(12):
            first[c] = y[c]
        for c in range(3):
            beta_s[i + 1, c] = mot[c]
            u_s[i + 1, c] = mot[6 + c]
            ud_s[i + 1, c] = mot[9 + c]
            dth1[i, c] = (beta_s[i + 1, c] - beta_s[i, c]) + acc[c]
            dv1[i, c] = (ud_s[i + 1, c] - ud_s[i, c]) + acc[3 + c]
            dth2[i, c] = acc[6 + c] if kinematic else 0.0
            dv2[i, c] = acc[9 + c] if kinematic else 0.0


@njit(cache=True, nogil=True, error_model="numpy")
def grid_derivative(
    y: FloatArray, h: float, tol: float, dy: FloatArray, ok: NDArray[np.bool_]
) -> None:  # pragma: no cover - compiled
    """Time derivative of uniformly sampled rows by central differences, where they are smooth.

    At point ``k`` the 4th-, 6th- and 8th-order central differences (half-widths 2, 3, 4) are
    formed; where, in every column, the 4th and 6th and the 6th and 8th orders agree within
    ``tol``, the 8th-order value is kept (on a smooth signal the differences between orders
    measure the lower orders' truncation errors, and the 8th order is the most accurate).
    Elsewhere (a kink within the stencil, whose orders disagree; the four points at each end)
    ``ok`` is False and ``dy`` is left for the caller to fill.

    Parameters
    ----------
    y : ndarray, shape (n, 3)
        Samples every ``h`` s.
    h : float
        Sample step, s.
    tol : float
        Agreement required, units of ``y`` per s.
    dy : ndarray, shape (n, 3)
        Filled with the derivative where ``ok`` (units of ``y`` per s).
    ok : ndarray of bool, shape (n,)
        Filled.
    """
    n = y.shape[0]
    ncol = y.shape[1]
    tol_h = tol * h
    for k in range(min(4, n)):
        ok[k] = False
        ok[n - 1 - k] = False
    for k in range(4, n - 4):
        good = True
        for c in range(ncol):
            d1 = y[k + 1, c] - y[k - 1, c]
            d2 = y[k + 2, c] - y[k - 2, c]
            d3 = y[k + 3, c] - y[k - 3, c]
            d4 = y[k + 4, c] - y[k - 4, c]
            # the three differences times h (one division, for the value kept)
            s4 = 2.0 / 3.0 * d1 - 1.0 / 12.0 * d2
            s6 = 3.0 / 4.0 * d1 - 3.0 / 20.0 * d2 + 1.0 / 60.0 * d3
            s8 = 4.0 / 5.0 * d1 - 1.0 / 5.0 * d2 + 4.0 / 105.0 * d3 - 1.0 / 280.0 * d4
            if not (abs(s4 - s6) <= tol_h and abs(s6 - s8) <= tol_h):
                good = False
            dy[k, c] = s8 / h
        ok[k] = good


@njit(cache=True, nogil=True, error_model="numpy")
def sensed_motion(
    eta: FloatArray,
    eta_dot: FloatArray,
    eta_ddot: FloatArray,
    rot_axis: NDArray[np.intp],
    rot_coef: FloatArray,
    disp_axis: NDArray[np.intp],
    disp_coef: FloatArray,
    w: FloatArray,
    alpha: FloatArray,
    f: FloatArray,
    r0: FloatArray,
    kinematic: bool,
    w_s: FloatArray,
    f_s: FloatArray,
) -> None:  # pragma: no cover - compiled
    """Sensed rate and specific force on the fine grid, point by point.

    The operations, in the same order, of the array expressions of
    ``linerr.structure.response.sensed_rates``: ``r = u + r0``,
    ``full = f + alpha x r + w x (w x r) + 2 w x u_dot + u_ddot``; additive ``w + beta_dot`` and
    ``full``; kinematic both turned by ``-beta`` (plus ``beta_dot - beta x beta_dot / 2``).

    Parameters
    ----------
    eta, eta_dot, eta_ddot : ndarray, shape (n_time, n_modes)
    rot_axis, rot_coef, disp_axis, disp_coef : ndarray, shape (n_modes,)
        As for :func:`station_increments`.
    w, alpha, f : ndarray, shape (n_time, 3)
        Rigid rate (rad/s), angular acceleration (rad/s^2), specific force (m/s^2).
    r0 : ndarray, shape (3,)
        Rigid lever arm, m (zeros without it).
    kinematic : bool
    w_s, f_s : ndarray, shape (n_time, 3)
        Filled with the sensed rate (rad/s) and specific force (m/s^2).
    """
    mot = np.empty(15)
    for k in range(eta.shape[0]):
        _modal_motion(k, eta, eta_dot, eta_ddot, rot_axis, rot_coef, disp_axis, disp_coef, mot)
        b0, b1, b2 = mot[0], mot[1], mot[2]
        bd0, bd1, bd2 = mot[3], mot[4], mot[5]
        rr0, rr1, rr2 = mot[6] + r0[0], mot[7] + r0[1], mot[8] + r0[2]
        w0, w1, w2 = w[k, 0], w[k, 1], w[k, 2]
        p0, p1, p2 = _cr(alpha[k, 0], alpha[k, 1], alpha[k, 2], rr0, rr1, rr2)
        q0, q1, q2 = _cr(w0, w1, w2, rr0, rr1, rr2)
        q0, q1, q2 = _cr(w0, w1, w2, q0, q1, q2)
        s0, s1, s2 = _cr(w0, w1, w2, mot[9], mot[10], mot[11])
        full0 = (((f[k, 0] + p0) + q0) + 2.0 * s0) + mot[12]
        full1 = (((f[k, 1] + p1) + q1) + 2.0 * s1) + mot[13]
        full2 = (((f[k, 2] + p2) + q2) + 2.0 * s2) + mot[14]
        if kinematic:
            n0, n1, n2 = -b0, -b1, -b2
            ra, rb = _rot_coefficients(n0, n1, n2)
            r_0, r_1, r_2 = _rot(n0, n1, n2, ra, rb, w0, w1, w2)
            c0, c1, c2 = _cr(b0, b1, b2, bd0, bd1, bd2)
            w_s[k, 0] = (r_0 + bd0) - 0.5 * c0
            w_s[k, 1] = (r_1 + bd1) - 0.5 * c1
            w_s[k, 2] = (r_2 + bd2) - 0.5 * c2
            f_s[k, 0], f_s[k, 1], f_s[k, 2] = _rot(n0, n1, n2, ra, rb, full0, full1, full2)
        else:
            w_s[k, 0], w_s[k, 1], w_s[k, 2] = w0 + bd0, w1 + bd1, w2 + bd2
            f_s[k, 0], f_s[k, 1], f_s[k, 2] = full0, full1, full2


@njit(cache=True, nogil=True, error_model="numpy")
def interval_rectification(
    w: FloatArray,
    f: FloatArray,
    weights: FloatArray,
    h: float,
    coning: FloatArray,
    sculling: FloatArray,
    dtheta: FloatArray,
) -> None:  # pragma: no cover - compiled
    """Coning and sculling integrals within each sensor interval, and its rate integral.

    Within interval ``i`` (fine points ``i m`` to ``i m + m``), ``theta`` and ``v`` are the
    trapezoidal integrals of ``w`` and ``f`` from its start (running sums of
    ``0.5 h (y[k] + y[k-1])``); ``coning = 1/2 int theta x w``, ``sculling = 1/2 int (theta x f
    + v x w)`` and ``dtheta = int w`` by the Simpson ``weights``: the operations of the array
    form in ``linerr.structure.linear``, in the same order.

    Parameters
    ----------
    w, f : ndarray, shape (N m + 1, 3)
        Rate (rad/s) and specific force (m/s^2) on the fine grid.
    weights : ndarray, shape (m + 1,)
        Simpson weights, s.
    h : float
        Fine step, s.
    coning, sculling, dtheta : ndarray, shape (N, 3)
        Filled: rad, m/s, rad.
    """
    m = weights.shape[0] - 1
    n = (w.shape[0] - 1) // m
    half_h = 0.5 * h
    for i in range(n):
        th0, th1, th2 = 0.0, 0.0, 0.0
        v0, v1, v2 = 0.0, 0.0, 0.0
        ac0, ac1, ac2 = 0.0, 0.0, 0.0
        as0, as1, as2 = 0.0, 0.0, 0.0
        ad0, ad1, ad2 = 0.0, 0.0, 0.0
        for q in range(m + 1):
            k = i * m + q
            w0, w1, w2 = w[k, 0], w[k, 1], w[k, 2]
            f0, f1, f2 = f[k, 0], f[k, 1], f[k, 2]
            if q > 0:
                th0 = th0 + half_h * (w0 + w[k - 1, 0])
                th1 = th1 + half_h * (w1 + w[k - 1, 1])
                th2 = th2 + half_h * (w2 + w[k - 1, 2])
                v0 = v0 + half_h * (f0 + f[k - 1, 0])
                v1 = v1 + half_h * (f1 + f[k - 1, 1])
                v2 = v2 + half_h * (f2 + f[k - 1, 2])
            wq = weights[q]
            c0, c1, c2 = _cr(th0, th1, th2, w0, w1, w2)
            ac0 += wq * c0
            ac1 += wq * c1
            ac2 += wq * c2
            c0, c1, c2 = _cr(th0, th1, th2, f0, f1, f2)
            d0, d1, d2 = _cr(v0, v1, v2, w0, w1, w2)
            as0 += wq * (c0 + d0)
            as1 += wq * (c1 + d1)
            as2 += wq * (c2 + d2)
            ad0 += wq * w0
            ad1 += wq * w1
            ad2 += wq * w2
        coning[i, 0], coning[i, 1], coning[i, 2] = 0.5 * ac0, 0.5 * ac1, 0.5 * ac2
        sculling[i, 0], sculling[i, 1], sculling[i, 2] = 0.5 * as0, 0.5 * as1, 0.5 * as2
        dtheta[i, 0], dtheta[i, 1], dtheta[i, 2] = ad0, ad1, ad2
