"""Compiled per-sample sensor chains (numba): one fused pass over the increments per triad.

The chains are those documented in :mod:`linerr.sensors.corrupt`; every array is float64, rows
are samples, and a zero coefficient means the term is off. ``noise`` is ``(N, 3)`` standard
normals or an empty ``(0, 3)`` array; ``wdot`` and ``markov`` (the Gauss-Markov bias of every
sample, SI rate, added to the constant bias) likewise. ``rem0`` is the quantizer's initial
remainder per axis (a fraction of a pulse in ``[0, 1)``). Each kernel returns its output
increments and the sum of the increments it read (``dth`` for the gyros, ``dv`` for the
accelerometers): finite exactly when every one of them is (or when a sum of huge ones overflows),
so it is the inputs' finiteness check without a pass of its own. :func:`markov_ar1` samples the
Gauss-Markov processes (:func:`linerr.sensors.markov.markov_samples`).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray

Array = NDArray[np.float64]


@njit(cache=True, nogil=True, inline="always", error_model="numpy")
def _lag(x, i, first, b0, b1, beta, x_prev, z_prev):  # pragma: no cover - compiled
    """One sample of the first-order lag of axis ``i`` (steady state at the first sample)."""
    if first:
        x_prev[i] = x
        z_prev[i] = x
    z = b0[i] * x + b1[i] * x_prev[i] + beta[i] * z_prev[i]
    x_prev[i] = x
    z_prev[i] = z
    return z


@njit(cache=True, nogil=True, inline="always", error_model="numpy")
def _reciprocals(dt, weight):  # pragma: no cover - compiled
    """``1 / dt`` and the inverse pulse weights (0 where an axis is not quantized)."""
    inv_weight = np.zeros(3)
    for i in range(3):
        if weight[i] > 0.0:
            inv_weight[i] = 1.0 / weight[i]
    return 1.0 / dt, inv_weight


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
):  # pragma: no cover - compiled
    n = dth.shape[0]
    out = np.empty_like(dth)
    x = np.zeros(3)
    acc = np.zeros(3)
    rate = np.zeros(3)
    x_prev = np.zeros(3)
    z_prev = np.zeros(3)
    rem = rem0.copy()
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
    lagged = (lag_b0 != 1.0) | (lag_beta != 0.0) | (lag_b1 != 0.0)
    any_lag = lagged.any()
    total = 0.0  # of the input increments: finite exactly when every one is (or on overflow)
    for k in range(n):
        for i in range(3):
            v = dth[k, i]
            total += v
            if has_mis:
                for j in range(3):
                    v += mis[i, j] * dth[k, j]
            x[i] = v
        if any_lag:
            for i in range(3):
                if lagged[i]:
                    x[i] = _lag(x[i], i, k == 0, lag_b0, lag_b1, lag_beta, x_prev, z_prev)
        if has_dk:
            for j in range(3):
                acc[j] = dv[k, j] * inv_dt
                rate[j] = dth[k, j] * inv_dt
        for i in range(3):
            drift = bias[i]
            if has_markov:
                drift += markov[k, i]
            if has_dk or has_wdot:
                for j in range(3):
                    if has_dk:
                        drift += D[i, j] * acc[j] + E[i, j] * acc[j] * acc[j] + K[i, j] * rate[j]
                    if has_wdot:
                        drift += J[i, j] * wdot[k, j]
            v = x[i] + drift * dt
            if has_noise:
                v += noise[k, i] * arw[i] * sqdt
            if weight[i] > 0.0:
                rem[i] += v * inv_weight[i]
                pulses = math.floor(rem[i])
                rem[i] -= pulses
                v = pulses * weight[i]
            out[k, i] = v * (1.0 + sf[i])
    return out, total


@njit(cache=True, nogil=True, error_model="numpy")
def accel_kernel(
    dv, dt, limit, mis, lag_b0, lag_b1, lag_beta, bias, vrw, noise, nl, cc, weight, rem0, sf, markov
):  # pragma: no cover - compiled
    n = dv.shape[0]
    out = np.empty_like(dv)
    u = np.zeros(3)
    x = np.zeros(3)
    acc = np.zeros(3)
    x_prev = np.zeros(3)
    z_prev = np.zeros(3)
    rem = rem0.copy()
    sqdt = math.sqrt(dt)
    # reciprocals: a multiplication in the loop instead of a division (to within an ulp)
    inv_dt, inv_weight = _reciprocals(dt, weight)
    has_noise = noise.shape[0] == n
    has_markov = markov.shape[0] == n
    has_mis = mis.any()
    has_quad = nl.any() or cc.any()
    bound = limit * dt
    lagged = (lag_b0 != 1.0) | (lag_beta != 0.0) | (lag_b1 != 0.0)
    total = 0.0  # of the input increments: finite exactly when every one is (or on overflow)
    for k in range(n):
        for i in range(3):
            total += dv[k, i]
            u[i] = min(max(dv[k, i], -bound[i]), bound[i])
        for i in range(3):
            v = u[i]
            if has_mis:
                for j in range(3):
                    v += mis[i, j] * u[j]
            x[i] = v
        for i in range(3):
            if lagged[i]:
                x[i] = _lag(x[i], i, k == 0, lag_b0, lag_b1, lag_beta, x_prev, z_prev)
            x[i] += bias[i] * dt
            if has_markov:
                x[i] += markov[k, i] * dt
            if has_noise:
                x[i] += noise[k, i] * vrw[i] * sqdt
        if has_quad:
            for i in range(3):
                acc[i] = x[i] * inv_dt
        for i in range(3):
            v = x[i]
            if has_quad:
                quad = nl[i] * acc[i] * acc[i]
                for j in range(3):
                    quad += cc[i, j] * acc[i] * acc[j]
                v += quad * dt
            if weight[i] > 0.0:
                rem[i] += v * inv_weight[i]
                pulses = math.floor(rem[i])
                rem[i] -= pulses
                v = pulses * weight[i]
            out[k, i] = v * (1.0 + sf[i])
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
