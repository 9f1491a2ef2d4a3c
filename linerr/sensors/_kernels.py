"""Compiled per-sample sensor chains (numba): one fused pass over the increments per triad.

The chains are those documented in :mod:`linerr.sensors.corrupt`; every array is float64, rows
are samples, and a zero coefficient means the term is off. ``noise`` is ``(N, 3)`` standard
normals or an empty ``(0, 3)`` array; ``wdot`` and ``markov`` (the Gauss-Markov bias of every
sample, SI rate, added to the constant bias) likewise. ``rem0`` is the quantizer's initial
remainder per axis (a fraction of a pulse in ``[0, 1)``). Each kernel writes its output
increments into ``out`` (N, 3) (which may be a row of a block of runs) and returns it with the
sum of the increments it read (``dth`` for the gyros, ``dv`` for the accelerometers): finite
exactly when every one of them is (or when a sum of huge ones overflows), so it is the inputs'
finiteness check without a pass of its own. :func:`markov_ar1` samples the
Gauss-Markov processes (:func:`linerr.sensors.markov.markov_samples`).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray

Array = NDArray[np.float64]


@njit(cache=True, nogil=True, inline="always", error_model="numpy")
def _row3(a: Array, i: int) -> tuple[float, float, float]:  # pragma: no cover - compiled
    """Row ``i`` of a (3, 3) array as a tuple (held in registers through the loop)."""
    return a[i, 0], a[i, 1], a[i, 2]


@njit(cache=True, nogil=True, inline="always", error_model="numpy")
def _add_row_dot(v, row, x):  # pragma: no cover - compiled
    """``v + row[0] x[0] + row[1] x[1] + row[2] x[2]``, added in that order."""
    v += row[0] * x[0]
    v += row[1] * x[1]
    v += row[2] * x[2]
    return v


@njit(cache=True, nogil=True, inline="always", error_model="numpy")
def _lag(x, first, b0, b1, beta, x_prev, z_prev):  # pragma: no cover - compiled
    """One sample of a first-order lag (steady state at the first sample): the output and
    the new ``x_prev``, ``z_prev``."""
    if first:
        x_prev = x
        z_prev = x
    z = b0 * x + b1 * x_prev + beta * z_prev
    return z, x, z


@njit(cache=True, nogil=True, inline="always", error_model="numpy")
def _quantize(v, rem, weight, inv_weight):  # pragma: no cover - compiled
    """The pulses of ``v`` with the remainder carried (``weight`` 0: not quantized): the
    quantized value and the new remainder. ``np.floor`` keeps the pulses a float (the same
    number as an integer pulse count, without two conversions on the carried chain)."""
    if weight > 0.0:
        rem += v * inv_weight
        pulses = np.floor(rem)
        rem -= pulses
        v = pulses * weight
    return v, rem


@njit(cache=True, nogil=True, inline="always", error_model="numpy")
def _gyro_drift(drift, has_dk, D, E, K, a, w, has_wdot, J, wd):  # pragma: no cover - compiled
    """``drift + sum_j (D_j a_j + E_j a_j^2 + K_j w_j + J_j wdot_j)`` for one output axis (rows
    as tuples), in the order j = 0, 1, 2."""
    for j in range(3):
        if has_dk:
            drift += D[j] * a[j] + E[j] * a[j] * a[j] + K[j] * w[j]
        if has_wdot:
            drift += J[j] * wd[j]
    return drift


@njit(cache=True, nogil=True, inline="always", error_model="numpy")
def _reciprocals(dt, weight):  # pragma: no cover - compiled
    """``1 / dt`` and the inverse pulse weights (0 where an axis is not quantized)."""
    inv_weight = np.zeros(3)
    for i in range(3):
        if weight[i] > 0.0:
            inv_weight[i] = 1.0 / weight[i]
    return 1.0 / dt, inv_weight


@njit(cache=True, nogil=True, inline="always", error_model="numpy")
def _is_lagged(b0, b1, beta, i):  # pragma: no cover - compiled
    """Whether axis ``i`` has a lag (the identity filter is skipped)."""
    return b0[i] != 1.0 or beta[i] != 0.0 or b1[i] != 0.0


# The kernels keep every per-axis state (lag memory, quantizer remainder) and coefficient in
# scalars and tuples, written out per axis, so that the compiler holds them in registers: state
# in small arrays went through memory on every sample, and passing arrays to the inlined
# helpers costs reference counting per call. The arithmetic, and its order, is that of the
# chain in :mod:`linerr.sensors.corrupt` (tests/sensors/test_corrupt.py compares it with a
# per-sample reference bit for bit).


@njit(cache=True, nogil=True, error_model="numpy")
def gyro_kernel(
    dth,
    dv,
    dt,
    mis,
    lag_b0,
    lag_b1,
    lag_beta,
    bias,
    D,
    E,
    K,
    J,
    wdot,
    arw,
    noise,
    weight,
    rem0,
    sf,
    markov,
    out,
):  # pragma: no cover - compiled
    n = dth.shape[0]
    sqdt = math.sqrt(dt)
    # reciprocals: a multiplication in the loop instead of a division (to within an ulp)
    inv_dt, inv_weight = _reciprocals(dt, weight)
    # terms that are off are skipped, not multiplied by zero: the same numbers (adding a zero
    # product leaves a finite sum unchanged), fewer operations and no division by dt when unused
    has_noise = noise.shape[0] == n
    has_wdot = wdot.shape[0] == n and J.any()
    has_markov = markov.shape[0] == n
    has_mis = mis.any()
    has_dk = D.any() or E.any() or K.any()
    lag0 = _is_lagged(lag_b0, lag_b1, lag_beta, 0)
    lag1 = _is_lagged(lag_b0, lag_b1, lag_beta, 1)
    lag2 = _is_lagged(lag_b0, lag_b1, lag_beta, 2)
    m0, m1, m2 = _row3(mis, 0), _row3(mis, 1), _row3(mis, 2)
    D0, D1, D2 = _row3(D, 0), _row3(D, 1), _row3(D, 2)
    E0, E1, E2 = _row3(E, 0), _row3(E, 1), _row3(E, 2)
    K0, K1, K2 = _row3(K, 0), _row3(K, 1), _row3(K, 2)
    J0, J1, J2 = _row3(J, 0), _row3(J, 1), _row3(J, 2)
    r0, r1, r2 = rem0[0], rem0[1], rem0[2]
    xp0 = xp1 = xp2 = zp0 = zp1 = zp2 = 0.0
    a = w = wd = (0.0, 0.0, 0.0)
    total = 0.0  # of the input increments: finite exactly when every one is (or on overflow)
    for k in range(n):
        d = (dth[k, 0], dth[k, 1], dth[k, 2])
        total += d[0]
        total += d[1]
        total += d[2]
        x0, x1, x2 = d
        if has_mis:
            x0 = _add_row_dot(x0, m0, d)
            x1 = _add_row_dot(x1, m1, d)
            x2 = _add_row_dot(x2, m2, d)
        first = k == 0
        if lag0:
            x0, xp0, zp0 = _lag(x0, first, lag_b0[0], lag_b1[0], lag_beta[0], xp0, zp0)
        if lag1:
            x1, xp1, zp1 = _lag(x1, first, lag_b0[1], lag_b1[1], lag_beta[1], xp1, zp1)
        if lag2:
            x2, xp2, zp2 = _lag(x2, first, lag_b0[2], lag_b1[2], lag_beta[2], xp2, zp2)
        if has_dk:
            a = (dv[k, 0] * inv_dt, dv[k, 1] * inv_dt, dv[k, 2] * inv_dt)
            w = (d[0] * inv_dt, d[1] * inv_dt, d[2] * inv_dt)
        if has_wdot:
            wd = (wdot[k, 0], wdot[k, 1], wdot[k, 2])
        g0, g1, g2 = bias[0], bias[1], bias[2]
        if has_markov:
            g0 += markov[k, 0]
            g1 += markov[k, 1]
            g2 += markov[k, 2]
        if has_dk or has_wdot:
            g0 = _gyro_drift(g0, has_dk, D0, E0, K0, a, w, has_wdot, J0, wd)
            g1 = _gyro_drift(g1, has_dk, D1, E1, K1, a, w, has_wdot, J1, wd)
            g2 = _gyro_drift(g2, has_dk, D2, E2, K2, a, w, has_wdot, J2, wd)
        x0 += g0 * dt
        x1 += g1 * dt
        x2 += g2 * dt
        if has_noise:
            x0 += noise[k, 0] * arw[0] * sqdt
            x1 += noise[k, 1] * arw[1] * sqdt
            x2 += noise[k, 2] * arw[2] * sqdt
        x0, r0 = _quantize(x0, r0, weight[0], inv_weight[0])
        x1, r1 = _quantize(x1, r1, weight[1], inv_weight[1])
        x2, r2 = _quantize(x2, r2, weight[2], inv_weight[2])
        out[k, 0] = x0 * (1.0 + sf[0])
        out[k, 1] = x1 * (1.0 + sf[1])
        out[k, 2] = x2 * (1.0 + sf[2])
    return out, total


@njit(cache=True, nogil=True, inline="always", error_model="numpy")
def _accel_quadratic(v, nl, cc, a, ai, dt):  # pragma: no cover - compiled
    """``v + (nl A_i^2 + sum_j cc_j A_i A_j) dt`` for one output axis (``ai`` = ``a[i]``)."""
    quad = nl * ai * ai
    quad += cc[0] * ai * a[0]
    quad += cc[1] * ai * a[1]
    quad += cc[2] * ai * a[2]
    return v + quad * dt


@njit(cache=True, nogil=True, error_model="numpy")
def accel_kernel(
    dv,
    dt,
    limit,
    mis,
    lag_b0,
    lag_b1,
    lag_beta,
    bias,
    vrw,
    noise,
    nl,
    cc,
    weight,
    rem0,
    sf,
    markov,
    out,
):  # pragma: no cover - compiled
    n = dv.shape[0]
    sqdt = math.sqrt(dt)
    # reciprocals: a multiplication in the loop instead of a division (to within an ulp)
    inv_dt, inv_weight = _reciprocals(dt, weight)
    has_noise = noise.shape[0] == n
    has_markov = markov.shape[0] == n
    has_mis = mis.any()
    has_quad = nl.any() or cc.any()
    b0, b1, b2 = limit[0] * dt, limit[1] * dt, limit[2] * dt
    lag0 = _is_lagged(lag_b0, lag_b1, lag_beta, 0)
    lag1 = _is_lagged(lag_b0, lag_b1, lag_beta, 1)
    lag2 = _is_lagged(lag_b0, lag_b1, lag_beta, 2)
    m0, m1, m2 = _row3(mis, 0), _row3(mis, 1), _row3(mis, 2)
    c0, c1, c2 = _row3(cc, 0), _row3(cc, 1), _row3(cc, 2)
    r0, r1, r2 = rem0[0], rem0[1], rem0[2]
    xp0 = xp1 = xp2 = zp0 = zp1 = zp2 = 0.0
    total = 0.0  # of the input increments: finite exactly when every one is (or on overflow)
    for k in range(n):
        total += dv[k, 0]
        total += dv[k, 1]
        total += dv[k, 2]
        u = (
            min(max(dv[k, 0], -b0), b0),
            min(max(dv[k, 1], -b1), b1),
            min(max(dv[k, 2], -b2), b2),
        )
        x0, x1, x2 = u
        if has_mis:
            x0 = _add_row_dot(x0, m0, u)
            x1 = _add_row_dot(x1, m1, u)
            x2 = _add_row_dot(x2, m2, u)
        first = k == 0
        if lag0:
            x0, xp0, zp0 = _lag(x0, first, lag_b0[0], lag_b1[0], lag_beta[0], xp0, zp0)
        if lag1:
            x1, xp1, zp1 = _lag(x1, first, lag_b0[1], lag_b1[1], lag_beta[1], xp1, zp1)
        if lag2:
            x2, xp2, zp2 = _lag(x2, first, lag_b0[2], lag_b1[2], lag_beta[2], xp2, zp2)
        x0 += bias[0] * dt
        x1 += bias[1] * dt
        x2 += bias[2] * dt
        if has_markov:
            x0 += markov[k, 0] * dt
            x1 += markov[k, 1] * dt
            x2 += markov[k, 2] * dt
        if has_noise:
            x0 += noise[k, 0] * vrw[0] * sqdt
            x1 += noise[k, 1] * vrw[1] * sqdt
            x2 += noise[k, 2] * vrw[2] * sqdt
        if has_quad:
            a = (x0 * inv_dt, x1 * inv_dt, x2 * inv_dt)
            x0 = _accel_quadratic(x0, nl[0], c0, a, a[0], dt)
            x1 = _accel_quadratic(x1, nl[1], c1, a, a[1], dt)
            x2 = _accel_quadratic(x2, nl[2], c2, a, a[2], dt)
        x0, r0 = _quantize(x0, r0, weight[0], inv_weight[0])
        x1, r1 = _quantize(x1, r1, weight[1], inv_weight[1])
        x2, r2 = _quantize(x2, r2, weight[2], inv_weight[2])
        out[k, 0] = x0 * (1.0 + sf[0])
        out[k, 1] = x1 * (1.0 + sf[1])
        out[k, 2] = x2 * (1.0 + sf[2])
    return out, total


@njit(cache=True, nogil=True, error_model="numpy")
def markov_ar1(sigma: Array, beta: Array, normals: Array) -> Array:  # pragma: no cover - compiled
    n, m = normals.shape
    out = np.empty((n, m))
    for i in range(m):
        b = sigma[i] * normals[0, i]
        out[0, i] = b
        for k in range(1, n):
            bk = beta[k - 1, i]
            b = bk * b + sigma[i] * np.sqrt(max(1.0 - bk * bk, 0.0)) * normals[k, i]
            out[k, i] = b
    return out
