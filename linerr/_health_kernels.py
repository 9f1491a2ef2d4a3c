"""Compiled scans of the numerical health checks (:mod:`linerr.health`): numba kernels,
ahead of time through :mod:`linerr._native`."""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray

__all__ = ["scan_covariance", "scan_dcm"]

FloatArray = NDArray[np.float64]


@njit(cache=True, nogil=True, error_model="numpy")
def scan_covariance(
    P: FloatArray, symmetry_tol: float, psd_tol: float, stride: int
) -> tuple[int, int, int, int, float, int]:  # pragma: no cover - compiled
    """One pass over ``P`` (n, m, m): the first matrix of every kind of violation (-1: none).

    Returns ``(k_nonfinite, k_negative_variance, i_negative, k_asymmetric, asymmetry,
    k_not_psd)``. Finiteness, variances and symmetry are checked on every matrix; positive
    semidefiniteness on every ``stride``-th matrix and the last, by a Cholesky factorization
    of ``sym(R) + psd_tol I`` (``R`` the correlation matrix), which succeeds exactly when the
    smallest eigenvalue of ``sym(R)`` exceeds ``-psd_tol``.
    """
    n = P.shape[0]
    m = P.shape[1]
    k_neg = -1
    i_neg = -1
    k_asym = -1
    asym_val = 0.0
    k_psd = -1
    inv = np.empty(m)
    S = np.empty((m, m))
    tiny = 2.2250738585072014e-308
    for k in range(n):
        for i in range(m):
            for j in range(m):
                if not math.isfinite(P[k, i, j]):
                    return k, -1, -1, -1, 0.0, -1
        scale = 0.0
        for i in range(m):
            scale = max(scale, abs(P[k, i, i]))
        for i in range(m):
            p = P[k, i, i]
            if k_neg < 0 and p < -psd_tol * max(scale, tiny):
                k_neg = k
                i_neg = i
            inv[i] = 1.0 / math.sqrt(p) if p > 0.0 else 0.0
        worst = 0.0
        for i in range(m):
            for j in range(i + 1, m):
                a = P[k, i, j] * inv[i] * inv[j]
                b = P[k, j, i] * inv[j] * inv[i]
                worst = max(worst, abs(a - b))
        if k_asym < 0 and worst > symmetry_tol:
            k_asym = k
            asym_val = worst
        if k_psd >= 0 or not (k % stride == 0 or k == n - 1):
            continue
        for i in range(m):
            for j in range(i + 1):
                a = 0.5 * (P[k, i, j] * inv[i] * inv[j] + P[k, j, i] * inv[j] * inv[i])
                S[i, j] = a + psd_tol if i == j else a
        # in-place Cholesky (lower triangle)
        for j in range(m):
            d = S[j, j]
            for c in range(j):
                d -= S[j, c] * S[j, c]
            if not d > 0.0:
                k_psd = k
                break
            d = math.sqrt(d)
            S[j, j] = d
            for i in range(j + 1, m):
                e = S[i, j]
                for c in range(j):
                    e -= S[i, c] * S[j, c]
                S[i, j] = e / d
    return -1, k_neg, i_neg, k_asym, asym_val, k_psd


@njit(cache=True, nogil=True, error_model="numpy")
def scan_dcm(
    C: FloatArray, tol: float
) -> tuple[int, int, float, int, float]:  # pragma: no cover - compiled
    """One pass over ``C`` (n, 3, 3): the first non-finite matrix, the first with
    ``max |C^T C - I| > tol`` (and that deviation), the first with ``det <= 0`` (and it);
    -1 where none."""
    n = C.shape[0]
    k_dev = -1
    dev_val = 0.0
    k_det = -1
    det_val = 0.0
    for k in range(n):
        for i in range(3):
            for j in range(3):
                if not math.isfinite(C[k, i, j]):
                    return k, -1, 0.0, -1, 0.0
        if k_dev < 0:
            worst = 0.0
            for i in range(3):
                for j in range(3):
                    g = C[k, 0, i] * C[k, 0, j] + C[k, 1, i] * C[k, 1, j] + C[k, 2, i] * C[k, 2, j]
                    worst = max(worst, abs(g - (1.0 if i == j else 0.0)))
            if worst > tol:
                k_dev = k
                dev_val = worst
        if k_det < 0:
            d = (
                C[k, 0, 0] * (C[k, 1, 1] * C[k, 2, 2] - C[k, 1, 2] * C[k, 2, 1])
                - C[k, 0, 1] * (C[k, 1, 0] * C[k, 2, 2] - C[k, 1, 2] * C[k, 2, 0])
                + C[k, 0, 2] * (C[k, 1, 0] * C[k, 2, 1] - C[k, 1, 1] * C[k, 2, 0])
            )
            if d <= 0.0:
                k_det = k
                det_val = d
    return -1, k_dev, dev_val, k_det, det_val
