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
def _thesis_sample(
    q0: float,
    q1: float,
    q2: float,
    q3: float,
    wx: float,
    wy: float,
    wz: float,
    d0: float,
    d1: float,
    d2: float,
    p0: float,
    p1: float,
    p2: float,
    u0: float,
    u1: float,
    u2: float,
    dt: float,
    coning: bool,
) -> tuple[float, float, float, float, float, float, float]:
    """One sample of the thesis's high-speed loop: the new ``q_cb`` and the c-frame velocity
    increment of the sample.

    ``d`` is the sample's gyro increment, ``p`` the previous one (for the coning term), ``u``
    its velocity increment and ``w`` the held ``w_ic^c``. The arithmetic is that of
    :func:`_dcm`, :func:`_q3`, :func:`_qmul` and :func:`_normalize`, on scalars so that the
    state stays in registers, with the divisions taken off the dependency chain (see
    :func:`_qmul_q3_t`) and the midpoint's normalization applied to its matrix: equal to the
    array form to rounding (``tests/nav/test_mechanization.py``).
    """
    c00, c01, c02, c10, c11, c12, c20, c21, c22 = _dcm_t(q0, q1, q2, q3)
    sx = d0 - (c00 * wx + c10 * wy + c20 * wz) * dt
    sy = d1 - (c01 * wx + c11 * wy + c21 * wz) * dt
    sz = d2 - (c02 * wx + c12 * wy + c22 * wz) * dt
    # staggered matrix: the attitude midway through the interval, from the first half of the
    # corrected increment; it transforms dv and re-projects w_ic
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
    a0 = c00 * u0 + c01 * u1 + c02 * u2
    a1 = c10 * u0 + c11 * u1 + c12 * u2
    a2 = c20 * u0 + c21 * u1 + c22 * u2
    sx = d0 - (c00 * wx + c10 * wy + c20 * wz) * dt
    sy = d1 - (c01 * wx + c11 * wy + c21 * wz) * dt
    sz = d2 - (c02 * wx + c12 * wy + c22 * wz) * dt
    if coning:
        # two-sample coning term (1/12) dtheta_{k-1} x dtheta_k
        sx += (p1 * d2 - p2 * d1) * _INV12
        sy += (p2 * d0 - p0 * d2) * _INV12
        sz += (p0 * d1 - p1 * d0) * _INV12
    q0, q1, q2, q3 = _qmul_q3_t(q0, q1, q2, q3, sx, sy, sz)
    return q0, q1, q2, q3, a0, a1, a2


@njit(cache=True, nogil=True, inline="always", error_model="numpy")
def _gather_lanes(
    dtheta: NDArray[np.float64],
    dv: NDArray[np.float64],
    k: int,
    m: int,
    sd: NDArray[np.float64],
    su: NDArray[np.float64],
) -> None:
    """Samples ``k .. k + m - 1`` of every lane into lane-minor scratch: ``sd[s + 1]`` and
    ``su[s]`` (3, R) the gyro and velocity increments of sample ``k + s``, ``sd[0]`` the gyro
    increment before them (sample ``k``'s own at ``k = 0``; the coning term is off there)."""
    for r in range(dtheta.shape[0]):
        kp = k - 1 if k > 0 else 0
        for c in range(3):
            sd[0, c, r] = dtheta[r, kp, c]
        for s in range(m):
            for c in range(3):
                sd[s + 1, c, r] = dtheta[r, k + s, c]
                su[s, c, r] = dv[r, k + s, c]


@njit(cache=True, nogil=True, inline="always", error_model="numpy")
def _thesis_high_speed(
    sd: NDArray[np.float64],
    su: NDArray[np.float64],
    m: int,
    coning_from: int,
    dt: float,
    q: NDArray[np.float64],
    w_ic: NDArray[np.float64],
    acc: NDArray[np.float64],
) -> None:
    """The thesis's high-speed loop over ``m`` samples of every lane (:func:`_thesis_sample`).

    Lanes are independent runs, last in every array so that the compiler computes several
    runs' samples in one vector instruction (the loop is a chain of dependent products: one run
    leaves most of the core idle). ``sd`` (m + 1, 3, R), ``su`` (m, 3, R): the samples
    (:func:`_gather_lanes`); ``q`` (4, R) ``q_cb``, advanced in place; ``w_ic`` (3, R);
    ``acc`` (3, R) gets the c-frame velocity increments added. The coning term is on from
    sample ``coning_from`` of the ``m``. Every lane's numbers are the same as alone: the same
    operations in the same order.
    """
    R = q.shape[1]
    for s in range(m):
        coning = s >= coning_from
        for r in range(R):
            q0, q1, q2, q3, a0, a1, a2 = _thesis_sample(
                q[0, r],
                q[1, r],
                q[2, r],
                q[3, r],
                w_ic[0, r],
                w_ic[1, r],
                w_ic[2, r],
                sd[s + 1, 0, r],
                sd[s + 1, 1, r],
                sd[s + 1, 2, r],
                sd[s, 0, r],
                sd[s, 1, r],
                sd[s, 2, r],
                su[s, 0, r],
                su[s, 1, r],
                su[s, 2, r],
                dt,
                coning,
            )
            q[0, r] = q0
            q[1, r] = q1
            q[2, r] = q2
            q[3, r] = q3
            acc[0, r] += a0
            acc[1, r] += a1
            acc[2, r] += a2


@njit(cache=True, nogil=True, inline="always", error_model="numpy")
def _thesis_high_speed_one(
    dtheta: NDArray[np.float64],
    dv: NDArray[np.float64],
    k: int,
    m: int,
    coning_from: int,
    dt: float,
    q: NDArray[np.float64],
    w_ic: NDArray[np.float64],
    acc: NDArray[np.float64],
) -> None:
    """:func:`_thesis_high_speed` for one run, read straight from its increments (N, 3) with
    the state in registers: the same numbers, without the lane copies (``q`` (4,), ``w_ic``,
    ``acc`` (3,))."""
    q0, q1, q2, q3 = q[0], q[1], q[2], q[3]
    wx, wy, wz = w_ic[0], w_ic[1], w_ic[2]
    a0, a1, a2 = acc[0], acc[1], acc[2]
    kp = k - 1 if k > 0 else 0
    for s in range(m):
        q0, q1, q2, q3, b0, b1, b2 = _thesis_sample(
            q0, q1, q2, q3, wx, wy, wz,
            dtheta[k + s, 0], dtheta[k + s, 1], dtheta[k + s, 2],
            dtheta[kp, 0], dtheta[kp, 1], dtheta[kp, 2],
            dv[k + s, 0], dv[k + s, 1], dv[k + s, 2],
            dt, s >= coning_from,
        )  # fmt: skip
        a0 += b0
        a1 += b1
        a2 += b2
        kp = k + s
    q[0], q[1], q[2], q[3] = q0, q1, q2, q3
    acc[0], acc[1], acc[2] = a0, a1, a2


@njit(cache=True, nogil=True, inline="always", error_model="numpy")
def _exact_high_speed(
    dtheta: NDArray[np.float64],
    dv: NDArray[np.float64],
    dt: float,
    k: int,
    m: int,
    w_ie: NDArray[np.float64],
    w_ec: NDArray[np.float64],
    slope: NDArray[np.float64],
    q: NDArray[np.float64],
    acc: NDArray[np.float64],
    work: NDArray[np.float64],
) -> int:
    """The exact algorithm's samples ``k .. k + m - 1`` of one run (``dtheta``, ``dv`` (N, 3)):
    advances ``q`` (4,) and adds the c-frame velocity increments to ``acc``; returns the next
    ``k``. ``slope`` is the change of ``w_ic^c`` over the interval, ``work`` (20, 4) scratch."""
    n = dtheta.shape[0]
    fa, fb, fc = work[0, :3], work[1, :3], work[2, :3]
    va_, vb_, vc_ = work[3, :3], work[4, :3], work[5, :3]
    t1, t2, t3 = work[6, :3], work[7, :3], work[8, :3]
    phi, th, fv, dvb = work[9, :3], work[10, :3], work[11, :3], work[12, :3]
    qa, qb, qt, Cb = work[13], work[14], work[15], work[16:19, :3]
    for _s in range(m):
        kp = k - 1 if k > 0 else k
        kn = k + 1 if k + 1 < n else k
        frac = (_s + 0.5) / m
        zx = (w_ie[0] + w_ec[0] + frac * slope[0]) * dt
        zy = (w_ie[1] + w_ec[1] + frac * slope[1]) * dt
        zz = (w_ie[2] + w_ec[2] + frac * slope[2]) * dt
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
    return k


@njit(cache=True, nogil=True, inline="always", error_model="numpy")
def _low_speed(
    j: int,
    T: float,
    k1: float,
    k2: float,
    k3: float,
    ep: NDArray[np.float64],
    h: float,
    x3: float,
    h_ref: float,
    v: NDArray[np.float64],
    C: NDArray[np.float64],
    acc: NDArray[np.float64],
    w_ie: NDArray[np.float64],
    w_ec: NDArray[np.float64],
    g: NDArray[np.float64],
    w_ie_p: NDArray[np.float64],
    w_ec_p: NDArray[np.float64],
    g_p: NDArray[np.float64],
    w_ie_m: NDArray[np.float64],
    w_ec_m: NDArray[np.float64],
    g_m: NDArray[np.float64],
    geo: NDArray[np.float64],
) -> tuple[float, float]:
    """One low-speed cycle of one run: velocity (``v`` in place, with the summed c-frame
    increments ``acc``), vertical channel, ``C_e_c`` (in place) and the new slow quantities
    (``w_ie``, ``w_ec``, ``g`` and their previous values, ``geo``). Returns ``x3, h``."""
    ca, sa, r_n, r_e = geo[0], geo[1], geo[2], geo[3]
    e_h = h - h_ref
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
    geo[0], geo[1], geo[2], geo[3] = _rates(C, v[0], v[1], h, ep, w_ie, w_ec, g)
    return x3, h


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
    h0: NDArray[np.float64],
    ep: NDArray[np.float64],
    gains: NDArray[np.float64],
    h_ref: NDArray[np.float64],
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Run the navigator over all increments of ``R`` runs at once (lanes).

    The runs share the sensor interval, the loop rates, the algorithm, the earth model and the
    vertical-channel gains; each lane's numbers are those of its run alone (the same operations
    in the same order). Several lanes fill the vector units in the thesis algorithm's
    high-speed loop: 16 runs take about two thirds of the time per run of one (4.2 against
    6.7 ms for the 30-min thesis mission, `benchmarks/bench_nav.py` navigate_16_runs_*).

    Parameters
    ----------
    dtheta, dv : ndarray, shape (R, N, 3)
        Measured gyro (rad) and accelerometer (m/s) increments over each sensor interval.
    dt : float
        Sensor interval, s.
    steps_per_nav : int
        Sensor intervals per low-speed (navigation) cycle.
    navs_per_output : int
        Navigation cycles per stored output.
    algorithm : int
        0 thesis, 1 exact, 2 thesis-literal.
    q0 : ndarray (R, 4)
        Initial ``q_cb``.
    v0 : ndarray (R, 3)
        Initial velocity in c, m/s.
    C0 : ndarray (R, 3, 3)
        Initial ``C_e_c``.
    h0 : ndarray (R,)
        Initial altitude, m.
    ep : ndarray (8,)
        Packed earth model.
    gains : ndarray (3,)
        Vertical-channel gains ``k1, k2, k3``.
    h_ref : ndarray (R, n_nav + 1)
        Reference (baro) altitude at every navigation epoch, m.

    Returns
    -------
    q_out (R, n_out+1, 4), v_out (R, n_out+1, 3), C_out (R, n_out+1, 3, 3), h_out (R, n_out+1)
        Navigator states at the output epochs (the first is t = 0).
    """
    R = dtheta.shape[0]
    n = dtheta.shape[1]
    m = steps_per_nav
    n_nav = n // m
    n_out = n_nav // navs_per_output
    q_out = np.empty((R, n_out + 1, 4))
    v_out = np.empty((R, n_out + 1, 3))
    C_out = np.empty((R, n_out + 1, 3, 3))
    h_out = np.empty((R, n_out + 1))

    q = q0.copy()
    v = v0.copy()
    C = C0.copy()
    h = h0.copy()
    x3 = np.zeros(R)
    k1, k2, k3 = gains[0], gains[1], gains[2]
    T = m * dt

    # per lane: the slow quantities at the last two epochs and centred on the interval
    w_ie = np.zeros((R, 3))
    w_ec = np.zeros((R, 3))
    g = np.zeros((R, 3))
    w_ie_p = np.zeros((R, 3))
    w_ec_p = np.zeros((R, 3))
    g_p = np.zeros((R, 3))
    w_ie_m = np.zeros((R, 3))
    w_ec_m = np.zeros((R, 3))
    g_m = np.zeros((R, 3))
    w_ic = np.zeros((R, 3))
    acc = np.zeros((R, 3))
    geo = np.zeros((R, 4))  # cos(alpha), sin(alpha), R_N, R_E of the lane's C_e_c
    # the high-speed loop's lane-minor copies
    ql = np.zeros((4, R))
    wl = np.zeros((3, R))
    al = np.zeros((3, R))
    sd = np.zeros((m + 1, 3, R))
    su = np.zeros((m, 3, R))
    work = np.zeros((20, 4))  # the exact algorithm's scratch

    for r in range(R):
        _store(0, q[r], v[r], C[r], h[r], q_out[r], v_out[r], C_out[r], h_out[r])
        geo[r, 0], geo[r, 1], geo[r, 2], geo[r, 3] = _rates(
            C[r], v[r, 0], v[r, 1], h[r], ep, w_ie[r], w_ec[r], g[r]
        )
        for i in range(3):
            w_ie_p[r, i] = w_ie[r, i]
            w_ec_p[r, i] = w_ec[r, i]
            g_p[r, i] = g[r, i]

    k = 0
    for j in range(n_nav):
        # slow quantities centred on this low-speed interval (linear extrapolation from the last
        # two epochs), and the slope of w_ic per interval for the per-sample extrapolation
        for r in range(R):
            for i in range(3):
                if j == 0:
                    w_ie_m[r, i] = w_ie[r, i]
                    w_ec_m[r, i] = w_ec[r, i]
                    g_m[r, i] = g[r, i]
                    w_ic[r, i] = 0.0
                else:
                    w_ie_m[r, i] = 1.5 * w_ie[r, i] - 0.5 * w_ie_p[r, i]
                    w_ec_m[r, i] = 1.5 * w_ec[r, i] - 0.5 * w_ec_p[r, i]
                    g_m[r, i] = 1.5 * g[r, i] - 0.5 * g_p[r, i]
                    w_ic[r, i] = (w_ie[r, i] + w_ec[r, i]) - (w_ie_p[r, i] + w_ec_p[r, i])
                acc[r, i] = 0.0
        if algorithm != 1:
            # ---------------- thesis: high-speed loop, w_ic^c held at its mid-interval value
            # coning from the run's second sample; never in thesis-literal
            coning_from = m if algorithm == 2 else (1 if k == 0 else 0)
            if R == 1:
                for i in range(3):
                    w_ic[0, i] = w_ie_m[0, i] + w_ec_m[0, i]
                _thesis_high_speed_one(
                    dtheta[0], dv[0], k, m, coning_from, dt, q[0], w_ic[0], acc[0]
                )
            else:
                for r in range(R):
                    for i in range(4):
                        ql[i, r] = q[r, i]
                    for i in range(3):
                        wl[i, r] = w_ie_m[r, i] + w_ec_m[r, i]
                        al[i, r] = 0.0
                _gather_lanes(dtheta, dv, k, m, sd, su)
                _thesis_high_speed(sd, su, m, coning_from, dt, ql, wl, al)
                for r in range(R):
                    for i in range(4):
                        q[r, i] = ql[i, r]
                    for i in range(3):
                        acc[r, i] = al[i, r]
            k += m
        else:
            # ---------------- exact: per-sample cubic fit of the integrated increments
            k_next = k
            for r in range(R):
                k_next = _exact_high_speed(
                    dtheta[r], dv[r], dt, k, m, w_ie[r], w_ec[r], w_ic[r], q[r], acc[r], work
                )
            k = k_next

        # ---------------- low-speed loop: velocity, vertical channel, position
        for r in range(R):
            x3[r], h[r] = _low_speed(
                j, T, k1, k2, k3, ep, h[r], x3[r], h_ref[r, j], v[r], C[r], acc[r],
                w_ie[r], w_ec[r], g[r], w_ie_p[r], w_ec_p[r], g_p[r],
                w_ie_m[r], w_ec_m[r], g_m[r], geo[r],
            )  # fmt: skip
            if (j + 1) % navs_per_output == 0:
                o = (j + 1) // navs_per_output
                _store(o, q[r], v[r], C[r], h[r], q_out[r], v_out[r], C_out[r], h_out[r])
    return q_out, v_out, C_out, h_out
