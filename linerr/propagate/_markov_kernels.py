"""Compiled covariance recursions of the Gauss-Markov sources (:mod:`linerr.propagate.markov`):
numba kernels, ahead of time through :mod:`linerr._native`."""

from __future__ import annotations

import numpy as np
from numba import njit
from numpy.typing import NDArray

__all__ = ["markov_augmented", "markov_free"]

FloatArray = NDArray[np.float64]


@njit(cache=True, nogil=True, error_model="numpy")
def markov_augmented(
    Phi: FloatArray,
    gam: FloatArray,
    g: FloatArray,
    beta: FloatArray,
    Q_bb: FloatArray,
    Q_yb: FloatArray,
    Q_yy: FloatArray,
) -> tuple[FloatArray, FloatArray]:  # pragma: no cover - compiled
    """``P_{k+1} = A_k P_k A_k^T + Q_k`` of ``[x; b]`` from ``P_0 = 0``: the part of the
    covariance driven by the process noise after t = 0, the error-state block (K+1, n, n) and
    the shaping-state variance (K+1,)."""
    K, n = Phi.shape[0], Phi.shape[1]
    P = np.zeros((K + 1, n, n))
    Pb = np.zeros(K + 1)
    Pxb = np.zeros(n)
    T = np.zeros((n, n))
    u = np.zeros(n)
    for k in range(K):
        pb = Pb[k]
        for i in range(n):
            acc = 0.0
            for q in range(n):
                acc += Phi[k, i, q] * Pxb[q]
            u[i] = acc  # Phi Pxb
            for j in range(n):
                acc = 0.0
                for q in range(n):
                    acc += Phi[k, i, q] * P[k, q, j]
                T[i, j] = acc
        for i in range(n):
            for j in range(i, n):
                acc = 0.0
                for q in range(n):
                    acc += T[i, q] * Phi[k, j, q]
                acc += u[i] * gam[k, j] + gam[k, i] * u[j]
                acc += pb * gam[k, i] * gam[k, j] + Q_yy[k] * g[k, i] * g[k, j]
                P[k + 1, i, j] = acc
                P[k + 1, j, i] = acc
        for i in range(n):
            Pxb[i] = beta[k] * (u[i] + gam[k, i] * pb) + Q_yb[k] * g[k, i]
        Pb[k + 1] = beta[k] * beta[k] * pb + Q_bb[k]
    return P, Pb


@njit(cache=True, nogil=True, error_model="numpy")
def markov_free(
    Phi: FloatArray, gam: FloatArray, beta: FloatArray, r0: FloatArray, driven: bool
) -> FloatArray:  # pragma: no cover - compiled
    """Error state (K+1, n) from ``x_0 = r0`` per unit of a variable: driven by the process's
    conditional mean ``E[b_k | b_0] = b_0 prod beta`` (``driven``, per unit ``b_0``) or free."""
    K, n = Phi.shape[0], Phi.shape[1]
    r = np.zeros((K + 1, n))
    r[0] = r0
    rho = 1.0
    for k in range(K):
        for i in range(n):
            acc = 0.0
            for q in range(n):
                acc += Phi[k, i, q] * r[k, q]
            if driven:
                acc += gam[k, i] * rho
            r[k + 1, i] = acc
        rho *= beta[k]
    return r
