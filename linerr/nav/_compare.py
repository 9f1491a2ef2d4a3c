"""Compiled comparison of the navigator with the truth, epoch by epoch (numba).

:func:`compare_kernel` computes in one pass what :func:`linerr.nav.simulate.navigation_errors`
composes from the numpy functions of :mod:`linerr.frames`, :mod:`linerr.attitude` and
:mod:`linerr.earth` (about a hundred array passes): the navigator's latitude, longitude and wander
angle from ``C_e_c``, its attitude ``q_nb = q_nc(alpha) (x) q_cb`` and Euler angles, its NED
velocity, and the errors against the truth. The arithmetic is theirs, operation for operation,
so the numbers are the same to rounding (``tests/nav/test_compare.py``).

The kernel covers the regular case. An epoch where those functions take a special branch (the
navigator exactly at a pole, an attitude within ``GIMBAL_LOCK_TOL`` of gimbal lock, an error
quaternion with a zero scalar part, a non-finite or zero quaternion) is flagged instead, and the
caller then runs the numpy composition, which handles every case. The same flag screens the
navigator's state for the health checks (finite velocity and altitude, ``|q| - 1`` within half
of ``QUATERNION_NORM_TOL``): a flagged run goes through the exact checks of
:mod:`linerr.health`, which decide and word the error.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from linerr.attitude import _SMALL_RATIO, GIMBAL_LOCK_TOL
from linerr.health import QUATERNION_NORM_TOL
from linerr.outputs import EULER_PITCH_LIMIT, OUTPUT_NAMES

__all__ = ["NAV_FIELDS", "compare_kernel"]

_TWO_PI = 2.0 * math.pi

NAV_FIELDS = ("lat", "lon", "wander", "vel_n", "euler")
"""Navigator outputs of :func:`compare_kernel`, in its ``nav`` rows: lat, lon, wander, vel_n
(3 rows), euler (3 rows)."""
# the rows of the errors array, named after linerr.outputs.OUTPUT_NAMES
_ROW = {name: i for i, name in enumerate(OUTPUT_NAMES)}
_ROLL, _PITCH, _YAW = _ROW["roll"], _ROW["pitch"], _ROW["yaw"]
_VN, _VE, _VU = _ROW["v_north"], _ROW["v_east"], _ROW["v_up"]
_LAT, _LON, _ALT, _HPOS = _ROW["lat"], _ROW["lon"], _ROW["alt"], _ROW["horizontal_position"]
_ATT_N, _ATT_E, _ATT_D = _ROW["att_n"], _ROW["att_e"], _ROW["att_d"]
_N_ROWS = len(OUTPUT_NAMES)


@njit(cache=True, nogil=True, inline="always", error_model="numpy")
def _wrap_pi(x: float) -> float:
    """``pi - mod(pi - x, 2 pi)`` moved off ``-pi`` (:func:`linerr.frames._wrap`)."""
    out = math.pi - np.mod(math.pi - x, _TWO_PI)
    if out <= -math.pi:
        out += _TWO_PI
    return out


@njit(cache=True, nogil=True, inline="always", error_model="numpy")
def _wrap_angle(x: float) -> float:
    """:func:`linerr.attitude.wrap_angle`: unchanged inside ``(-pi, pi]``."""
    if x > -math.pi and x <= math.pi:
        return x
    return _wrap_pi(x)


@njit(cache=True, nogil=True, error_model="numpy")
def compare_kernel(
    q,
    v,
    C,
    h,
    t_lat,
    t_lon,
    t_alt,
    t_vel,
    t_eul,
    t_quat,
    t_ecef,
    t_C_e_n,
    a,
    e2,
):  # pragma: no cover - compiled
    """Errors and navigator outputs of ``n`` epochs.

    Returns
    -------
    errors : ndarray, shape (len(OUTPUT_NAMES), n)
        Rows in :data:`linerr.nav.result.OUTPUT_NAMES` order, SI.
    nav : ndarray, shape (9, n)
        :data:`NAV_FIELDS` rows.
    special : bool
        Some epoch needs a branch this kernel does not take, or the health checks (see the
        module docstring).
    """
    n = q.shape[0]
    err = np.empty((_N_ROWS, n))
    nav = np.empty((9, n))
    special = False
    for k in range(n):
        # ---- screen of the health checks (linerr.health): a non-finite state or a quaternion
        # norm off by half the tolerance hands the epoch to the exact checks
        qn = math.sqrt(q[k, 0] ** 2 + q[k, 1] ** 2 + q[k, 2] ** 2 + q[k, 3] ** 2)
        if not (
            abs(qn - 1.0) <= 0.5 * QUATERNION_NORM_TOL
            and math.isfinite(v[k, 0] + v[k, 1] + v[k, 2])
            and math.isfinite(h[k])
        ):
            special = True
            break
        # ---- position and wander angle from C_e_c (frames.lat_lon_wander_from_C_e_c)
        c02 = C[k, 0, 2]
        c12 = C[k, 1, 2]
        c22 = C[k, 2, 2]
        cos_lat = math.hypot(c02, c12)
        if not cos_lat > 0.0:
            special = True
            break
        lat = math.atan2(-c22, cos_lat)
        lon = math.atan2(-c12, -c02)
        if -c22 >= 0.0:
            diff = math.atan2(-(C[k, 1, 0] + C[k, 0, 1]), C[k, 1, 1] - C[k, 0, 0])
            alpha = _wrap_pi(lon - diff)
        else:
            summ = math.atan2(C[k, 1, 0] - C[k, 0, 1], C[k, 0, 0] + C[k, 1, 1])
            alpha = _wrap_pi(summ - lon)
        lon = _wrap_pi(lon)
        # ---- attitude: q_nb = q_nc(alpha) (x) q_cb (attitude.quat_multiply)
        hc = math.cos(0.5 * alpha)
        hs = math.sin(0.5 * alpha)
        qw, qx, qy, qz = q[k, 0], q[k, 1], q[k, 2], q[k, 3]
        nw = hc * qw - hs * qz
        nx = hc * qx - hs * qy
        ny = hc * qy + hs * qx
        nz = hc * qz + hs * qw
        # ---- Euler angles (attitude.dcm_from_quat, then euler_from_dcm)
        norm = math.sqrt(((nx * nx + ny * ny) + nz * nz) + nw * nw)
        if not (norm > 0.0 and math.isfinite(norm)):
            special = True
            break
        w_ = nw / norm
        x_ = nx / norm
        y_ = ny / norm
        z_ = nz / norm
        x2, y2, z2, w2 = x_ * x_, y_ * y_, z_ * z_, w_ * w_
        xy, zw, xz, yw, yz, xw = x_ * y_, z_ * w_, x_ * z_, y_ * w_, y_ * z_, x_ * w_
        m00 = x2 - y2 - z2 + w2
        m10 = 2.0 * (xy + zw)
        m20 = 2.0 * (xz - yw)
        m01 = 2.0 * (xy - zw)
        m11 = -x2 + y2 - z2 + w2
        m21 = 2.0 * (yz + xw)
        m02 = 2.0 * (xz + yw)
        m12 = 2.0 * (yz - xw)
        m22 = -x2 - y2 + z2 + w2
        if math.hypot(m21, m22) <= GIMBAL_LOCK_TOL:
            special = True
            break
        pitch = math.atan2(-m20, math.hypot(m00, m10))
        roll = math.atan2(m21, m22)
        sr = math.sin(roll)
        cr = math.cos(roll)
        yaw = math.atan2(m02 * sr - m01 * cr, m11 * cr - m12 * sr)
        roll = _wrap_angle(roll)
        yaw = _wrap_angle(yaw)
        # ---- NED velocity: C_n_c(alpha) v_c
        ca = math.cos(alpha)
        sa = math.sin(alpha)
        vn = ca * v[k, 0] + -sa * v[k, 1]
        ve = sa * v[k, 0] + ca * v[k, 1]
        vd = v[k, 2]
        # ---- attitude error: rotvec(q_true (x) conj(q_nb)) (attitude.rotvec_from_quat)
        pw, px, py, pz = t_quat[k, 0], t_quat[k, 1], t_quat[k, 2], t_quat[k, 3]
        cw, cx, cy, cz = nw, -nx, -ny, -nz
        ew = pw * cw - px * cx - py * cy - pz * cz
        ex = pw * cx + px * cw + py * cz - pz * cy
        ey = pw * cy - px * cz + py * cw + pz * cx
        ez = pw * cz + px * cy - py * cx + pz * cw
        enorm = math.sqrt(ew * ew + ex * ex + ey * ey + ez * ez)
        if not (enorm > 0.0 and math.isfinite(enorm)) or ew == 0.0:
            special = True
            break
        if ew < 0.0:
            ew, ex, ey, ez = -ew, -ex, -ey, -ez
        s = math.sqrt(ex * ex + ey * ey + ez * ez)
        t = s / ew
        if t < _SMALL_RATIO:
            t2 = t * t
            series = 1.0 + t2 * (-1.0 / 3.0 + t2 * (1.0 / 5.0 + t2 * (-1.0 / 7.0 + t2 / 9.0)))
            kf = 2.0 * series / ew
        else:
            kf = 2.0 * math.atan2(s, ew) / s
        # ---- pole-safe ground distance (earth.geodetic_to_ecef, polesafe)
        sl = math.sin(lat)
        r_e = a / math.sqrt(1.0 - e2 * sl**2)
        hk = h[k]
        rc = (r_e + hk) * math.cos(lat)
        d0 = rc * math.cos(lon) - t_ecef[k, 0]
        d1 = rc * math.sin(lon) - t_ecef[k, 1]
        d2 = (r_e * (1.0 - e2) + hk) * sl - t_ecef[k, 2]
        north = t_C_e_n[k, 0, 0] * d0 + t_C_e_n[k, 1, 0] * d1 + t_C_e_n[k, 2, 0] * d2
        east = t_C_e_n[k, 0, 1] * d0 + t_C_e_n[k, 1, 1] * d1 + t_C_e_n[k, 2, 1] * d2
        # ---- errors
        if abs(t_eul[k, 1]) > EULER_PITCH_LIMIT:
            err[_ROLL, k] = np.nan
            err[_PITCH, k] = np.nan
            err[_YAW, k] = np.nan
        else:
            err[_ROLL, k] = _wrap_angle(roll - t_eul[k, 0])
            err[_PITCH, k] = _wrap_angle(pitch - t_eul[k, 1])
            err[_YAW, k] = _wrap_angle(yaw - t_eul[k, 2])
        err[_VN, k] = vn - t_vel[k, 0]
        err[_VE, k] = ve - t_vel[k, 1]
        err[_VU, k] = -(vd - t_vel[k, 2])
        err[_LAT, k] = lat - t_lat[k]
        err[_LON, k] = _wrap_angle(lon - t_lon[k])
        err[_ALT, k] = hk - t_alt[k]
        err[_HPOS, k] = math.hypot(north, east)
        err[_ATT_N, k] = kf * ex
        err[_ATT_E, k] = kf * ey
        err[_ATT_D, k] = kf * ez
        nav[0, k] = lat
        nav[1, k] = lon
        nav[2, k] = alpha
        nav[3, k] = vn
        nav[4, k] = ve
        nav[5, k] = vd
        nav[6, k] = roll
        nav[7, k] = pitch
        nav[8, k] = yaw
    return err, nav, special
