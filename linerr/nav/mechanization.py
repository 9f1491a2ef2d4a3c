"""Compiled strapdown LVWA mechanization kernels (numba).

Two algorithms share the navigator state and the low-rate loop:

``thesis`` (code 0), Reynolds (1979) pp. 6-12
    High-speed loop at the sensor rate: the body-to-computational quaternion ``q_cb`` is advanced
    by the third-order quaternion of ``sigma = dtheta - C_b_c w_ic^c dt`` (``w_ic^c`` from the
    last low-speed cycle, eqs. 7-8), then normalized. The velocity increment ``dv`` of the same
    interval is transformed into c with the matrix at the interval midpoint (the thesis's
    staggering: matrix computed midway between velocity transformations), which is
    ``q_cb ⊗ q3(sigma / 2)``, and summed over the low-speed period. Low-speed loop at the
    navigation rate: velocity differential equation (eq. 2) with gravity and Coriolis taken at a
    predicted mid-interval velocity, transport rate (eqs. 3-4), ``C_e^c`` update (eqs. 5-6) with
    the mean velocity of the interval, latitude / longitude / wander extraction (App. C), earth
    rate (eqs. 9-10), third-order baro-damped vertical channel.
    ``thesis`` adds the two-sample coning term ``(1/12) dtheta_{k-1} x dtheta_k`` to ``sigma``;
    ``thesis-literal`` (code 2) is the same loop without it (the thesis does not mention one).
``exact`` (code 1)
    Per sample, cubic fits of the integrated gyro and accelerometer increments through samples
    ``k-1, k, k+1`` (one-sample look-ahead) give a high-order coning correction (closed form) and
    the velocity increment ``int exp([theta(s) x]) V'(s) ds`` (3-point Gauss-Legendre: rotation
    and sculling compensation); exact quaternions of the body rotation vector (right) and of the
    c-frame rotation ``zeta = w_ic^c dt`` (left); ``-1/2 zeta x dv^c`` correction. Gravity,
    earth and transport rates of both algorithms are centred on each low-speed interval by
    linear extrapolation from the last two epochs.

Frames follow ``docs/conventions.md`` (c: x, y level, z down; b: forward, right, down). The earth
model enters as a packed float array (see :func:`linerr.nav.mechanization.pack_earth`).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray

__all__ = ["run_navigation"]

# --------------------------------------------------------------------------- small helpers


@njit(cache=True, nogil=True, inline="always", error_model="numpy")
def _gravity_nd(lat: float, h: float, ep: NDArray[np.float64]) -> tuple[float, float]:
    """North and down plumb-bob gravity (m/s^2) of the packed earth model."""
    a = ep[0]
    rate = ep[2]
    s = math.sin(lat)
    c = math.cos(lat)
    if ep[3] == 0.0:
        ratio = h / a
        w2r = rate * rate * a * (1.0 + ratio)
        g_d = ep[4] * (1.0 - 2.0 * ratio + 3.0 * ratio * ratio) - w2r * c * c
        g_n = -w2r * s * c
        return g_n, g_d
    e2 = ep[1]
    f = ep[7]
    b = a * (1.0 - f)
    s2 = s * s
    k = b * ep[5] / (a * ep[4]) - 1.0
    gamma0 = ep[4] * (1.0 + k * s2) / math.sqrt(1.0 - e2 * s2)
    m = rate * rate * a * a * b / ep[6]
    corr = 1.0 - 2.0 / a * (1.0 + f + m - 2.0 * f * s2) * h + 3.0 / (a * a) * h * h
    return 0.0, gamma0 * corr


@njit(cache=True, nogil=True, inline="always", error_model="numpy")
def _radii(lat: float, ep: NDArray[np.float64]) -> tuple[float, float]:
    """Meridian and prime-vertical radii (m)."""
    s = math.sin(lat)
    w = math.sqrt(1.0 - ep[1] * s * s)
    return ep[0] * (1.0 - ep[1]) / (w * w * w), ep[0] / w


@njit(cache=True, nogil=True, inline="always", error_model="numpy")
def _qmul(p: NDArray[np.float64], q: NDArray[np.float64], out: NDArray[np.float64]) -> None:
    """Hamilton product ``out = p ⊗ q`` (scalar first); out may not alias p or q."""
    out[0] = p[0] * q[0] - p[1] * q[1] - p[2] * q[2] - p[3] * q[3]
    out[1] = p[0] * q[1] + p[1] * q[0] + p[2] * q[3] - p[3] * q[2]
    out[2] = p[0] * q[2] - p[1] * q[3] + p[2] * q[0] + p[3] * q[1]
    out[3] = p[0] * q[3] + p[1] * q[2] - p[2] * q[1] + p[3] * q[0]


@njit(cache=True, nogil=True, inline="always", error_model="numpy")
def _dcm(q: NDArray[np.float64], C: NDArray[np.float64]) -> None:
    """DCM of a unit quaternion (``C_a_b`` of ``q_ab``)."""
    w, x, y, z = q[0], q[1], q[2], q[3]
    C[0, 0] = w * w + x * x - y * y - z * z
    C[0, 1] = 2.0 * (x * y - w * z)
    C[0, 2] = 2.0 * (x * z + w * y)
    C[1, 0] = 2.0 * (x * y + w * z)
    C[1, 1] = w * w - x * x + y * y - z * z
    C[1, 2] = 2.0 * (y * z - w * x)
    C[2, 0] = 2.0 * (x * z - w * y)
    C[2, 1] = 2.0 * (y * z + w * x)
    C[2, 2] = w * w - x * x - y * y + z * z


@njit(cache=True, nogil=True, inline="always", error_model="numpy")
def _q3(sx: float, sy: float, sz: float, out: NDArray[np.float64]) -> None:
    """Third-order quaternion of a rotation vector: ``[1 - s^2/8, s (1/2 - s^2/48)]``."""
    s2 = sx * sx + sy * sy + sz * sz
    out[0] = 1.0 - s2 / 8.0
    k = 0.5 - s2 / 48.0
    out[1] = k * sx
    out[2] = k * sy
    out[3] = k * sz


@njit(cache=True, nogil=True, inline="always", error_model="numpy")
def _qexact(sx: float, sy: float, sz: float, out: NDArray[np.float64]) -> None:
    """Exact quaternion of a rotation vector (series below 1e-4 rad)."""
    s2 = sx * sx + sy * sy + sz * sz
    if s2 < 1e-8:
        out[0] = 1.0 - s2 / 8.0 + s2 * s2 / 384.0
        k = 0.5 - s2 / 48.0 + s2 * s2 / 3840.0
    else:
        s = math.sqrt(s2)
        out[0] = math.cos(0.5 * s)
        k = math.sin(0.5 * s) / s
    out[1] = k * sx
    out[2] = k * sy
    out[3] = k * sz


@njit(cache=True, nogil=True, inline="always", error_model="numpy")
def _normalize(q: NDArray[np.float64]) -> None:
    n = 1.0 / math.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
    q[0] *= n
    q[1] *= n
    q[2] *= n
    q[3] *= n


@njit(cache=True, nogil=True, inline="always", error_model="numpy")
def _rotate_C_e_c(C: NDArray[np.float64], tx: float, ty: float, tz: float) -> None:
    """``C <- C exp([theta x])`` (Rodrigues, exact)."""
    t2 = tx * tx + ty * ty + tz * tz
    if t2 < 1e-12:
        a = 1.0 - t2 / 6.0
        b = 0.5 - t2 / 24.0
    else:
        t = math.sqrt(t2)
        a = math.sin(t) / t
        b = (1.0 - math.cos(t)) / t2
    # R = I + a K + b K^2, K = skew(theta)
    r00 = 1.0 - b * (ty * ty + tz * tz)
    r11 = 1.0 - b * (tx * tx + tz * tz)
    r22 = 1.0 - b * (tx * tx + ty * ty)
    r01 = -a * tz + b * tx * ty
    r10 = a * tz + b * tx * ty
    r02 = a * ty + b * tx * tz
    r20 = -a * ty + b * tx * tz
    r12 = -a * tx + b * ty * tz
    r21 = a * tx + b * ty * tz
    for i in range(3):
        c0, c1, c2 = C[i, 0], C[i, 1], C[i, 2]
        C[i, 0] = c0 * r00 + c1 * r10 + c2 * r20
        C[i, 1] = c0 * r01 + c1 * r11 + c2 * r21
        C[i, 2] = c0 * r02 + c1 * r12 + c2 * r22


@njit(cache=True, nogil=True, inline="always", error_model="numpy")
def _position(C: NDArray[np.float64]) -> tuple[float, float]:
    """Latitude and wander angle (rad) from ``C_e_c`` (App. C, our axes)."""
    lat = math.atan2(-C[2, 2], math.hypot(C[2, 0], C[2, 1]))
    alpha = math.atan2(-C[2, 1], C[2, 0])
    return lat, alpha


@njit(cache=True, nogil=True, inline="always", error_model="numpy")
def _rates(
    C: NDArray[np.float64],
    vx: float,
    vy: float,
    h: float,
    ep: NDArray[np.float64],
    w_ie: NDArray[np.float64],
    w_ec: NDArray[np.float64],
    g: NDArray[np.float64],
) -> tuple[float, float, float, float]:
    """Earth rate, transport rate and gravity in c at the current position and velocity.

    Returns ``cos(alpha), sin(alpha), R_N, R_E`` of this position, which the next low-speed
    cycle reuses (``C_e_c`` does not change in between).
    """
    lat, alpha = _position(C)
    rate = ep[2]
    w_ie[0] = rate * C[2, 0]
    w_ie[1] = rate * C[2, 1]
    w_ie[2] = rate * C[2, 2]
    ca = math.cos(alpha)
    sa = math.sin(alpha)
    r_n, r_e = _radii(lat, ep)
    v_n = ca * vx - sa * vy
    v_e = sa * vx + ca * vy
    om_n = v_e / (r_e + h)
    om_e = -v_n / (r_n + h)
    w_ec[0] = ca * om_n + sa * om_e
    w_ec[1] = -sa * om_n + ca * om_e
    w_ec[2] = 0.0
    g_n, g_d = _gravity_nd(lat, h, ep)
    g[0] = ca * g_n
    g[1] = -sa * g_n
    g[2] = g_d
    return ca, sa, r_n, r_e


@njit(cache=True, nogil=True, inline="always", error_model="numpy")
def _store(
    j: int,
    q: NDArray[np.float64],
    v: NDArray[np.float64],
    C: NDArray[np.float64],
    h: float,
    q_out: NDArray[np.float64],
    v_out: NDArray[np.float64],
    C_out: NDArray[np.float64],
    h_out: NDArray[np.float64],
) -> None:
    for i in range(4):
        q_out[j, i] = q[i]
    for i in range(3):
        v_out[j, i] = v[i]
        for k in range(3):
            C_out[j, i, k] = C[i, k]
    h_out[j] = h


_GL_S = np.array([0.5 - 0.5 * math.sqrt(0.6), 0.5, 0.5 + 0.5 * math.sqrt(0.6)])
_GL_W = np.array([5.0 / 18.0, 8.0 / 18.0, 5.0 / 18.0])


@njit(cache=True, nogil=True, inline="always", error_model="numpy")
def _cross(a: NDArray[np.float64], b: NDArray[np.float64], out: NDArray[np.float64]) -> None:
    out[0] = a[1] * b[2] - a[2] * b[1]
    out[1] = a[2] * b[0] - a[0] * b[2]
    out[2] = a[0] * b[1] - a[1] * b[0]


@njit(cache=True, nogil=True, inline="always", error_model="numpy")
def _rodrigues_apply(
    th: NDArray[np.float64], v: NDArray[np.float64], out: NDArray[np.float64]
) -> None:
    """``out = exp([th x]) v``."""
    t2 = th[0] * th[0] + th[1] * th[1] + th[2] * th[2]
    if t2 < 1e-12:
        a = 1.0 - t2 / 6.0
        b = 0.5 - t2 / 24.0
    else:
        t = math.sqrt(t2)
        a = math.sin(t) / t
        b = (1.0 - math.cos(t)) / t2
    cx = th[1] * v[2] - th[2] * v[1]
    cy = th[2] * v[0] - th[0] * v[2]
    cz = th[0] * v[1] - th[1] * v[0]
    ccx = th[1] * cz - th[2] * cy
    ccy = th[2] * cx - th[0] * cz
    ccz = th[0] * cy - th[1] * cx
    out[0] = v[0] + a * cx + b * ccx
    out[1] = v[1] + a * cy + b * ccy
    out[2] = v[2] + a * cz + b * ccz


@njit(cache=True, nogil=True, inline="always", error_model="numpy")
def _dcm_t(
    w: float, x: float, y: float, z: float
) -> tuple[float, float, float, float, float, float, float, float, float]:
    """The 9 entries of :func:`_dcm` (row-major), as scalars kept in registers."""
    return (
        w * w + x * x - y * y - z * z,
        2.0 * (x * y - w * z),
        2.0 * (x * z + w * y),
        2.0 * (x * y + w * z),
        w * w - x * x + y * y - z * z,
        2.0 * (y * z - w * x),
        2.0 * (x * z - w * y),
        2.0 * (y * z + w * x),
        w * w - x * x - y * y + z * z,
    )


_INV48 = 1.0 / 48.0
_INV12 = 1.0 / 12.0
_NEAR_UNIT = 1e-9  # |x - 1| below which the first-order normalization is exact to rounding


@njit(cache=True, nogil=True, inline="always", error_model="numpy")
def _qmul_q3_raw(
    p0: float, p1: float, p2: float, p3: float, sx: float, sy: float, sz: float
) -> tuple[float, float, float, float, float]:
    """``p ⊗ q3(s)`` before normalization (:func:`_q3`, :func:`_qmul` on scalars), and its
    squared norm."""
    s2 = sx * sx + sy * sy + sz * sz
    a0 = 1.0 - s2 * 0.125
    kk = 0.5 - s2 * _INV48
    a1 = kk * sx
    a2 = kk * sy
    a3 = kk * sz
    o0 = p0 * a0 - p1 * a1 - p2 * a2 - p3 * a3
    o1 = p0 * a1 + p1 * a0 + p2 * a3 - p3 * a2
    o2 = p0 * a2 - p1 * a3 + p2 * a0 + p3 * a1
    o3 = p0 * a3 + p1 * a2 - p2 * a1 + p3 * a0
    return o0, o1, o2, o3, o0 * o0 + o1 * o1 + o2 * o2 + o3 * o3


@njit(cache=True, nogil=True, inline="always", error_model="numpy")
def _qmul_q3_t(
    p0: float, p1: float, p2: float, p3: float, sx: float, sy: float, sz: float
) -> tuple[float, float, float, float]:
    """``p ⊗ q3(s)`` normalized (:func:`_q3`, :func:`_qmul`, :func:`_normalize` on scalars).

    The normalization of a product of unit quaternions (``|x - 1| < 1e-9``) is the first-order
    ``1.5 - 0.5 |q|^2``, equal to ``1 / sqrt(|q|^2)`` to rounding, without a square root and a
    division on the loop's dependency chain.
    """
    o0, o1, o2, o3, x = _qmul_q3_raw(p0, p1, p2, p3, sx, sy, sz)
    # near unit: one Newton step of 1/sqrt(x) from 1, error 3/8 (x - 1)^2 < 4e-19 (below rounding)
    n = 1.5 - 0.5 * x if abs(x - 1.0) < _NEAR_UNIT else 1.0 / math.sqrt(x)
    return o0 * n, o1 * n, o2 * n, o3 * n


@njit(cache=True, nogil=True, inline="always", error_model="numpy")
def _inverse_square_norm(x: float) -> float:
    """``1 / x`` for a squared quaternion norm ``x``: near unit (``|x - 1| < 1e-9``) the
    first-order ``2 - x``, equal to it to rounding ((x - 1)^2 < 1e-18)."""
    return 2.0 - x if abs(x - 1.0) < _NEAR_UNIT else 1.0 / x


@njit(cache=True, nogil=True, inline="always", error_model="numpy")
def _thesis_high_speed(
    dtheta: NDArray[np.float64],
    dv: NDArray[np.float64],
    dt: float,
    k: int,
    m: int,
    coning: bool,
    q: NDArray[np.float64],
    w_ic: NDArray[np.float64],
    acc: NDArray[np.float64],
) -> int:
    """The thesis's high-speed loop over samples ``k .. k + m - 1``; returns the next ``k``.

    Advances ``q`` (q_cb) in place and adds the c-frame velocity increments to ``acc``. The
    arithmetic is that of :func:`_dcm`, :func:`_q3`, :func:`_qmul` and :func:`_normalize`, on
    scalars so that the compiler keeps the state in registers instead of re-reading arrays that
    might alias, with the divisions taken off the dependency chain (see :func:`_qmul_q3_t`)
    and the midpoint's normalization applied to its matrix: equal to the array form to rounding
    (``tests/nav/test_mechanization.py``).
    """
    q0, q1, q2, q3 = q[0], q[1], q[2], q[3]
    wx, wy, wz = w_ic[0], w_ic[1], w_ic[2]
    a0, a1, a2 = acc[0], acc[1], acc[2]
    for _s in range(m):
        d0 = dtheta[k, 0]
        d1 = dtheta[k, 1]
        d2 = dtheta[k, 2]
        c00, c01, c02, c10, c11, c12, c20, c21, c22 = _dcm_t(q0, q1, q2, q3)
        sx = d0 - (c00 * wx + c10 * wy + c20 * wz) * dt
        sy = d1 - (c01 * wx + c11 * wy + c21 * wz) * dt
        sz = d2 - (c02 * wx + c12 * wy + c22 * wz) * dt
        # staggered matrix: the attitude midway through the interval, from the first half of
        # the corrected increment; it transforms dv and re-projects w_ic
        t0, t1, t2, t3, xt = _qmul_q3_raw(q0, q1, q2, q3, 0.5 * sx, 0.5 * sy, 0.5 * sz)
        n2 = _inverse_square_norm(xt)
        # the matrix of the normalized midpoint quaternion: |t|^-2 times that of t (the DCM is
        # quadratic in t), so the norm is taken beside the products instead of before them
        c00, c01, c02, c10, c11, c12, c20, c21, c22 = _dcm_t(t0, t1, t2, t3)
        c00 *= n2
        c01 *= n2
        c02 *= n2
        c10 *= n2
        c11 *= n2
        c12 *= n2
        c20 *= n2
        c21 *= n2
        c22 *= n2
        u0 = dv[k, 0]
        u1 = dv[k, 1]
        u2 = dv[k, 2]
        a0 += c00 * u0 + c01 * u1 + c02 * u2
        a1 += c10 * u0 + c11 * u1 + c12 * u2
        a2 += c20 * u0 + c21 * u1 + c22 * u2
        sx = d0 - (c00 * wx + c10 * wy + c20 * wz) * dt
        sy = d1 - (c01 * wx + c11 * wy + c21 * wz) * dt
        sz = d2 - (c02 * wx + c12 * wy + c22 * wz) * dt
        if coning and k > 0:
            # two-sample coning term (1/12) dtheta_{k-1} x dtheta_k
            p0 = dtheta[k - 1, 0]
            p1 = dtheta[k - 1, 1]
            p2 = dtheta[k - 1, 2]
            sx += (p1 * d2 - p2 * d1) * _INV12
            sy += (p2 * d0 - p0 * d2) * _INV12
            sz += (p0 * d1 - p1 * d0) * _INV12
        q0, q1, q2, q3 = _qmul_q3_t(q0, q1, q2, q3, sx, sy, sz)
        k += 1
    q[0], q[1], q[2], q[3] = q0, q1, q2, q3
    acc[0], acc[1], acc[2] = a0, a1, a2
    return k


# --------------------------------------------------------------------------- kernel


@njit(cache=True, nogil=True, error_model="numpy")
def run_navigation(
    dtheta: NDArray[np.float64],
    dv: NDArray[np.float64],
    dt: float,
    steps_per_nav: int,
    navs_per_output: int,
    algorithm: int,
    q0: NDArray[np.float64],
    v0: NDArray[np.float64],
    C0: NDArray[np.float64],
    h0: float,
    ep: NDArray[np.float64],
    gains: NDArray[np.float64],
    h_ref: NDArray[np.float64],
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Run the navigator over all increments.

    Parameters
    ----------
    dtheta, dv : ndarray, shape (N, 3)
        Measured gyro (rad) and accelerometer (m/s) increments over each sensor interval.
    dt : float
        Sensor interval, s.
    steps_per_nav : int
        Sensor intervals per low-speed (navigation) cycle.
    navs_per_output : int
        Navigation cycles per stored output.
    algorithm : int
        0 thesis, 1 exact, 2 thesis-literal.
    q0 : ndarray (4,)
        Initial ``q_cb``.
    v0 : ndarray (3,)
        Initial velocity in c, m/s.
    C0 : ndarray (3, 3)
        Initial ``C_e_c``.
    h0 : float
        Initial altitude, m.
    ep : ndarray (8,)
        Packed earth model.
    gains : ndarray (3,)
        Vertical-channel gains ``k1, k2, k3``.
    h_ref : ndarray (n_nav + 1,)
        Reference (baro) altitude at every navigation epoch, m.

    Returns
    -------
    q_out (n_out+1, 4), v_out (n_out+1, 3), C_out (n_out+1, 3, 3), h_out (n_out+1,)
        Navigator state at the output epochs (the first is t = 0).
    """
    n = dtheta.shape[0]
    m = steps_per_nav
    n_nav = n // m
    n_out = n_nav // navs_per_output
    q_out = np.empty((n_out + 1, 4))
    v_out = np.empty((n_out + 1, 3))
    C_out = np.empty((n_out + 1, 3, 3))
    h_out = np.empty(n_out + 1)

    q = q0.copy()
    v = v0.copy()
    C = C0.copy()
    h = h0
    x3 = 0.0
    k1, k2, k3 = gains[0], gains[1], gains[2]
    T = m * dt

    w_ie = np.zeros(3)
    w_ec = np.zeros(3)
    g = np.zeros(3)
    w_ie_p = np.zeros(3)
    w_ec_p = np.zeros(3)
    g_p = np.zeros(3)
    w_ic = np.zeros(3)
    w_ie_m = np.zeros(3)
    w_ec_m = np.zeros(3)
    g_m = np.zeros(3)
    Cb = np.zeros((3, 3))
    qa = np.zeros(4)
    qb = np.zeros(4)
    qt = np.zeros(4)
    acc = np.zeros(3)
    dvb = np.zeros(3)
    fa = np.zeros(3)
    fb = np.zeros(3)
    fc = np.zeros(3)
    va_ = np.zeros(3)
    vb_ = np.zeros(3)
    vc_ = np.zeros(3)
    t1 = np.zeros(3)
    t2 = np.zeros(3)
    t3 = np.zeros(3)
    phi = np.zeros(3)
    th = np.zeros(3)
    fv = np.zeros(3)

    _store(0, q, v, C, h, q_out, v_out, C_out, h_out)
    ca, sa, r_n, r_e = _rates(C, v[0], v[1], h, ep, w_ie, w_ec, g)
    for i in range(3):
        w_ie_p[i] = w_ie[i]
        w_ec_p[i] = w_ec[i]
        g_p[i] = g[i]

    k = 0
    for j in range(n_nav):
        # slow quantities centred on this low-speed interval (linear extrapolation from the last
        # two epochs), and the slope of w_ic per interval for the per-sample extrapolation
        for i in range(3):
            if j == 0:
                w_ie_m[i] = w_ie[i]
                w_ec_m[i] = w_ec[i]
                g_m[i] = g[i]
                w_ic[i] = 0.0
            else:
                w_ie_m[i] = 1.5 * w_ie[i] - 0.5 * w_ie_p[i]
                w_ec_m[i] = 1.5 * w_ec[i] - 0.5 * w_ec_p[i]
                g_m[i] = 1.5 * g[i] - 0.5 * g_p[i]
                w_ic[i] = (w_ie[i] + w_ec[i]) - (w_ie_p[i] + w_ec_p[i])
            acc[i] = 0.0
        if algorithm != 1:
            # ---------------- thesis: high-speed loop, w_ic^c held at its mid-interval value
            for i in range(3):
                w_ic[i] = w_ie_m[i] + w_ec_m[i]
            k = _thesis_high_speed(dtheta, dv, dt, k, m, algorithm == 0, q, w_ic, acc)
        else:
            # ---------------- exact: per-sample cubic fit of the integrated increments
            for _s in range(m):
                kp = k - 1 if k > 0 else k
                kn = k + 1 if k + 1 < n else k
                frac = (_s + 0.5) / m
                zx = (w_ie[0] + w_ec[0] + frac * w_ic[0]) * dt
                zy = (w_ie[1] + w_ec[1] + frac * w_ic[1]) * dt
                zz = (w_ie[2] + w_ec[2] + frac * w_ic[2]) * dt
                # cubic Theta(s) = a s + b s^2 + c s^3 through the increments k-1, k, k+1
                for i in range(3):
                    dp = dtheta[kp, i]
                    d = dtheta[k, i]
                    dn = dtheta[kn, i]
                    fc[i] = (dn - 2.0 * d + dp) / 6.0
                    fb[i] = 0.5 * (d - dp)
                    fa[i] = 0.5 * (d + dp) - fc[i]
                    up = dv[kp, i]
                    u = dv[k, i]
                    un = dv[kn, i]
                    vc_[i] = (un - 2.0 * u + up) / 6.0
                    vb_[i] = 0.5 * (u - up)
                    va_[i] = 0.5 * (u + up) - vc_[i]
                # rotation vector: dtheta + 1/2 int theta x omega (closed form for the cubic)
                _cross(fa, fb, t1)
                _cross(fa, fc, t2)
                _cross(fb, fc, t3)
                for i in range(3):
                    phi[i] = dtheta[k, i] + 0.5 * (t1[i] / 3.0 + t2[i] / 2.0 + t3[i] / 5.0)
                # velocity increment in the body frame at t_k: int R(theta(s)) V'(s) ds
                for i in range(3):
                    dvb[i] = 0.0
                for gi in range(3):
                    sg = _GL_S[gi]
                    wg = _GL_W[gi]
                    for i in range(3):
                        th[i] = fa[i] * sg + fb[i] * sg * sg + fc[i] * sg * sg * sg
                        fv[i] = va_[i] + 2.0 * vb_[i] * sg + 3.0 * vc_[i] * sg * sg
                    _rodrigues_apply(th, fv, t1)
                    for i in range(3):
                        dvb[i] += wg * t1[i]
                _dcm(q, Cb)
                c0 = Cb[0, 0] * dvb[0] + Cb[0, 1] * dvb[1] + Cb[0, 2] * dvb[2]
                c1 = Cb[1, 0] * dvb[0] + Cb[1, 1] * dvb[1] + Cb[1, 2] * dvb[2]
                c2 = Cb[2, 0] * dvb[0] + Cb[2, 1] * dvb[1] + Cb[2, 2] * dvb[2]
                acc[0] += c0 - 0.5 * (zy * c2 - zz * c1)
                acc[1] += c1 - 0.5 * (zz * c0 - zx * c2)
                acc[2] += c2 - 0.5 * (zx * c1 - zy * c0)
                # attitude: body rotation on the right, c-frame rotation on the left
                _qexact(phi[0], phi[1], phi[2], qa)
                _qmul(q, qa, qt)
                _qexact(-zx, -zy, -zz, qb)
                _qmul(qb, qt, q)
                _normalize(q)
                k += 1

        # ---------------- low-speed loop: velocity, vertical channel, position
        e_h = h - h_ref[j]
        om0 = 2.0 * w_ie_m[0] + w_ec_m[0]
        om1 = 2.0 * w_ie_m[1] + w_ec_m[1]
        om2 = 2.0 * w_ie_m[2] + w_ec_m[2]
        # predicted mid-interval velocity for the Coriolis term
        pv0 = v[0] + 0.5 * (acc[0] + (g_m[0] - (om1 * v[2] - om2 * v[1])) * T)
        pv1 = v[1] + 0.5 * (acc[1] + (g_m[1] - (om2 * v[0] - om0 * v[2])) * T)
        pv2 = v[2] + 0.5 * (acc[2] + (g_m[2] - (om0 * v[1] - om1 * v[0])) * T)
        cor0 = om1 * pv2 - om2 * pv1
        cor1 = om2 * pv0 - om0 * pv2
        cor2 = om0 * pv1 - om1 * pv0
        vx_old = v[0]
        vy_old = v[1]
        vz_old = v[2]
        h_old = h
        v[0] += acc[0] + (g_m[0] - cor0) * T
        v[1] += acc[1] + (g_m[1] - cor1) * T
        v[2] += acc[2] + (g_m[2] - cor2 + k2 * e_h + x3) * T
        x3 += k3 * e_h * T
        h += (-0.5 * (vz_old + v[2]) - k1 * e_h) * T
        # position: C_e_c with the transport rate of the mean velocity
        # (ca, sa, r_n, r_e: of this C_e_c, from the last _rates call)
        mvx = 0.5 * (vx_old + v[0])
        mvy = 0.5 * (vy_old + v[1])
        v_n = ca * mvx - sa * mvy
        v_e = sa * mvx + ca * mvy
        h_mid = 0.5 * (h_old + h)
        om_n = v_e / (r_e + h_mid)
        om_e = -v_n / (r_n + h_mid)
        _rotate_C_e_c(C, (ca * om_n + sa * om_e) * T, (-sa * om_n + ca * om_e) * T, 0.0)
        # new slow quantities
        for i in range(3):
            w_ie_p[i] = w_ie[i]
            w_ec_p[i] = w_ec[i]
            g_p[i] = g[i]
        ca, sa, r_n, r_e = _rates(C, v[0], v[1], h, ep, w_ie, w_ec, g)
        if (j + 1) % navs_per_output == 0:
            _store((j + 1) // navs_per_output, q, v, C, h, q_out, v_out, C_out, h_out)
    return q_out, v_out, C_out, h_out
