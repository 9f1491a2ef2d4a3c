"""The fused sensor kernels against a per-sample reference of the chain, bit for bit.

The kernels (:mod:`linerr.sensors._kernels`) keep their state in registers and write every axis
out; the reference below is the chain of :mod:`linerr.sensors.corrupt` as plain Python, one
sample and one axis at a time, in the kernels' documented order of arithmetic. Random
configurations switch every term on and off (misalignment, lag on some axes, bias, g, g^2,
rate and angular-acceleration drift, random walk, quantization on some axes, limiter,
nonlinearity, cross-coupling, bias instability), so a change to the order of an addition, a
skipped term or a state carried wrongly shows as a difference in the last bit.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from linerr._native import kernel

N_SAMPLES = 400
DT = 0.02


def _lag_reference(x, k, b0, b1, beta, state):
    if k == 0:
        state[:] = x, x
    z = b0 * x + b1 * state[0] + beta * state[1]
    state[:] = x, z
    return z


def _quantize_reference(v, rem, weight, i):
    if weight[i] > 0.0:
        rem[i] += v * (1.0 / weight[i])
        pulses = math.floor(rem[i])
        rem[i] -= pulses
        v = pulses * weight[i]
    return v


def _is_lagged(b0, b1, beta, i):
    return b0[i] != 1.0 or beta[i] != 0.0 or b1[i] != 0.0


def gyro_reference(dth, dv, dt, mis, b0, b1, beta, bias, D, E, K, J, wdot, arw, noise, weight,
                   rem0, sf, markov):  # fmt: skip
    n = len(dth)
    out = np.empty_like(dth)
    rem = list(rem0)
    lag_state = [[0.0, 0.0] for _ in range(3)]
    total = 0.0
    for k in range(n):
        x = [0.0, 0.0, 0.0]
        for i in range(3):
            total += dth[k, i]
            v = dth[k, i]
            if mis.any():
                for j in range(3):
                    v += mis[i, j] * dth[k, j]
            x[i] = v
        for i in range(3):
            if _is_lagged(b0, b1, beta, i):
                x[i] = _lag_reference(x[i], k, b0[i], b1[i], beta[i], lag_state[i])
        a = dv[k] * (1.0 / dt)
        w = dth[k] * (1.0 / dt)
        for i in range(3):
            drift = bias[i]
            if len(markov) == n:
                drift += markov[k, i]
            for j in range(3):
                if D.any() or E.any() or K.any():
                    drift += D[i, j] * a[j] + E[i, j] * a[j] * a[j] + K[i, j] * w[j]
                if len(wdot) == n and J.any():
                    drift += J[i, j] * wdot[k, j]
            v = x[i] + drift * dt
            if len(noise) == n:
                v += noise[k, i] * arw[i] * math.sqrt(dt)
            out[k, i] = _quantize_reference(v, rem, weight, i) * (1.0 + sf[i])
    return out, total


def accel_reference(dv, dt, limit, mis, b0, b1, beta, bias, vrw, noise, nl, cc, weight, rem0,
                    sf, markov):  # fmt: skip
    n = len(dv)
    out = np.empty_like(dv)
    rem = list(rem0)
    lag_state = [[0.0, 0.0] for _ in range(3)]
    total = 0.0
    for k in range(n):
        u = [min(max(dv[k, i], -limit[i] * dt), limit[i] * dt) for i in range(3)]
        x = [0.0, 0.0, 0.0]
        for i in range(3):
            total += dv[k, i]
            v = u[i]
            if mis.any():
                for j in range(3):
                    v += mis[i, j] * u[j]
            x[i] = v
        for i in range(3):
            if _is_lagged(b0, b1, beta, i):
                x[i] = _lag_reference(x[i], k, b0[i], b1[i], beta[i], lag_state[i])
            x[i] += bias[i] * dt
            if len(markov) == n:
                x[i] += markov[k, i] * dt
            if len(noise) == n:
                x[i] += noise[k, i] * vrw[i] * math.sqrt(dt)
        a = [x[i] * (1.0 / dt) for i in range(3)]
        for i in range(3):
            v = x[i]
            if nl.any() or cc.any():
                quad = nl[i] * a[i] * a[i]
                for j in range(3):
                    quad += cc[i, j] * a[i] * a[j]
                v += quad * dt
            out[k, i] = _quantize_reference(v, rem, weight, i) * (1.0 + sf[i])
    return out, total


def _configuration(rng: np.random.Generator, n: int, dt: float) -> tuple[tuple, tuple]:
    """Random gyro and accelerometer kernel arguments, each term on with probability 0.6."""
    on = rng.random(12) < 0.6
    dth = rng.normal(size=(n, 3)) * 1e-2
    dv = rng.normal(size=(n, 3)) * 0.5
    dv[rng.integers(0, n, 10)] *= 100.0  # beyond the 10 g limiter
    mis = rng.normal(size=(3, 3)) * 1e-3 * on[0]
    tau = rng.random(3) * 0.05 * on[1] * (rng.random(3) < 0.7)  # lag on some axes
    lagged = tau > 0
    beta = np.where(lagged, np.exp(-dt / np.where(lagged, tau, 1.0)), 0.0)
    c = np.where(lagged, tau / dt * (1.0 - beta), 0.0)
    b0, b1 = np.where(lagged, 1.0 - c, 1.0), np.where(lagged, c - beta, 0.0)
    bias = rng.normal(size=3) * 1e-4 * on[2]
    D, E, K, J = (rng.normal(size=(3, 3)) * 1e-5 * on[3 + i] for i in range(4))
    wdot = rng.normal(size=(n, 3)) if on[7] else np.empty((0, 3))
    walk = np.abs(rng.normal(size=3)) * 1e-4
    noise = rng.normal(size=(n, 3)) if on[8] else np.empty((0, 3))
    weight = np.abs(rng.normal(size=3)) * 1e-5 * (rng.random(3) < 0.8) * on[9]
    rem0 = rng.random(3)
    sf = rng.normal(size=3) * 1e-4
    markov = rng.normal(size=(n, 3)) * 1e-5 if on[10] else np.empty((0, 3))
    limit = np.full(3, 98.0665) if on[11] else np.full(3, np.inf)
    nl = rng.normal(size=3) * 1e-5 * on[3]
    cc = rng.normal(size=(3, 3)) * 1e-5 * on[4]
    gyro = (dth, dv, dt, mis, b0, b1, beta, bias, D, E, K, J, wdot, walk, noise, weight, rem0,
            sf, markov)  # fmt: skip
    accel = (dv, dt, limit, mis, b0, b1, beta, bias, walk, noise, nl, cc, weight, rem0, sf, markov)
    return gyro, accel


def _assert_kernels_are_the_reference(gyro: tuple, accel: tuple) -> None:
    """Both kernels, written into given arrays, equal their references bit for bit."""
    for name, reference, args in (
        ("gyro_kernel", gyro_reference, gyro),
        ("accel_kernel", accel_reference, accel),
    ):
        into = np.full_like(args[0], np.nan)
        out, total = kernel(name)(*args, into)
        assert np.shares_memory(out, into), name  # written in place
        want, want_total = reference(*args)
        np.testing.assert_array_equal(out, want, err_msg=name)
        assert total == want_total, name


@pytest.mark.parametrize("seed", range(24))
def test_kernels_equal_the_per_sample_chain_bit_for_bit(seed: int) -> None:
    gyro, accel = _configuration(np.random.default_rng(seed), N_SAMPLES, DT)
    _assert_kernels_are_the_reference(gyro, accel)


def test_every_term_on_equals_the_reference() -> None:
    """All terms at once, every axis lagged and quantized (the random cases may miss it)."""
    rng = np.random.default_rng(99)
    gyro, accel = _configuration(rng, N_SAMPLES, DT)
    dth, dv = gyro[0], gyro[1]
    lag = (np.full(3, 0.99), np.full(3, 0.008), np.full(3, 0.002))
    full = (np.abs(rng.normal(size=3)) + 0.5) * 1e-5
    mats = [rng.normal(size=(3, 3)) * 1e-5 for _ in range(6)]
    vec = [rng.normal(size=(N_SAMPLES, 3)) for _ in range(3)]
    gyro = (dth, dv, DT, mats[0], *lag, gyro[7] + 1e-4, *mats[1:5], vec[0], gyro[13], vec[1],
            full, gyro[16], gyro[17], vec[2] * 1e-5)  # fmt: skip
    accel = (dv, DT, np.full(3, 98.0665), mats[0], *lag, accel[7] + 1e-4, accel[8], vec[1],
             np.full(3, 1e-5), mats[5], full, accel[13], accel[14], vec[2] * 1e-5)  # fmt: skip
    _assert_kernels_are_the_reference(gyro, accel)
