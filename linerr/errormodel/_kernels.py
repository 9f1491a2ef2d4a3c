"""Compiled sample-rate helpers of the error model (numba)."""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray

__all__ = ["sample_frames", "series_matrices"]


@njit(cache=True, nogil=True, error_model="numpy")
def sample_frames(
    quat_nb: NDArray[np.float64],
    wander: NDArray[np.float64],
    dtheta: NDArray[np.float64],
    dv: NDArray[np.float64],
    Mg: NDArray[np.float64],
    Ma: NDArray[np.float64],
    dvc: NDArray[np.float64],
) -> None:
    """Per-sample body-to-c rotations for gyro and accelerometer error increments.

    The results go into arrays the caller allocates, every entry written: numpy asks for
    transparent huge pages on large arrays and a kernel's own allocation does not, and on the
    benchmark machine faulting in fresh 4 KiB pages costs as much as the fill itself
    (``linerr.errormodel.model.build_error_model``).

    Parameters
    ----------
    quat_nb : ndarray, shape (N+1, 4)
        Truth ``q_nb`` at the sample instants (scalar first).
    wander : ndarray, shape (N+1,)
        Truth wander angle, rad.
    dtheta, dv : ndarray, shape (N, 3)
        Exact gyro (rad) and accelerometer (m/s) increments.
    Mg : ndarray, shape (N, 3, 3)
        Output: ``C_c_b(t_j) J_l(dtheta_j)``: maps a body-frame gyro increment error of
        interval j to the c-frame attitude error it leaves (``J_l`` the left Jacobian of the
        rotation vector).
    Ma : ndarray, shape (N, 3, 3)
        Output: ``C_c_b(t_j) exp([dtheta_j / 2 x])``: the mid-interval attitude used to transform
        velocity increments.
    dvc : ndarray, shape (N, 3)
        Output: truth velocity increments in c, ``Ma @ dv``, m/s.
    """
    n = dtheta.shape[0]
    C = np.empty((3, 3))
    for j in range(n):
        w, x, y, z = quat_nb[j, 0], quat_nb[j, 1], quat_nb[j, 2], quat_nb[j, 3]
        nrm = 1.0 / math.sqrt(w * w + x * x + y * y + z * z)
        w *= nrm
        x *= nrm
        y *= nrm
        z *= nrm
        n00 = w * w + x * x - y * y - z * z
        n01 = 2.0 * (x * y - w * z)
        n02 = 2.0 * (x * z + w * y)
        n10 = 2.0 * (x * y + w * z)
        n11 = w * w - x * x + y * y - z * z
        n12 = 2.0 * (y * z - w * x)
        n20 = 2.0 * (x * z - w * y)
        n21 = 2.0 * (y * z + w * x)
        n22 = w * w - x * x - y * y + z * z
        ca = math.cos(wander[j])
        sa = math.sin(wander[j])
        # C_c_n = [[ca, sa, 0], [-sa, ca, 0], [0, 0, 1]]
        C[0, 0] = ca * n00 + sa * n10
        C[0, 1] = ca * n01 + sa * n11
        C[0, 2] = ca * n02 + sa * n12
        C[1, 0] = -sa * n00 + ca * n10
        C[1, 1] = -sa * n01 + ca * n11
        C[1, 2] = -sa * n02 + ca * n12
        C[2, 0] = n20
        C[2, 1] = n21
        C[2, 2] = n22
        sx, sy, sz = dtheta[j, 0], dtheta[j, 1], dtheta[j, 2]
        t2 = sx * sx + sy * sy + sz * sz
        # left Jacobian J = I + a K + b K^2 ; half-rotation R = I + c K + d K^2
        if t2 < 1e-8:
            a = 0.5 - t2 / 24.0
            b = 1.0 / 6.0 - t2 / 120.0
            c = 0.5 - t2 / 48.0
            d = 0.125 - t2 / 384.0
        else:
            t = math.sqrt(t2)
            a = (1.0 - math.cos(t)) / t2
            b = (t - math.sin(t)) / (t2 * t)
            c = math.sin(0.5 * t) / t
            d = (1.0 - math.cos(0.5 * t)) / t2
        k01 = -sz
        k02 = sy
        k10 = sz
        k12 = -sx
        k20 = -sy
        k21 = sx
        # K^2 = s s^T - t2 I
        q00 = sx * sx - t2
        q11 = sy * sy - t2
        q22 = sz * sz - t2
        q01 = sx * sy
        q02 = sx * sz
        q12 = sy * sz
        J00 = 1.0 + b * q00
        J11 = 1.0 + b * q11
        J22 = 1.0 + b * q22
        J01 = a * k01 + b * q01
        J02 = a * k02 + b * q02
        J10 = a * k10 + b * q01
        J12 = a * k12 + b * q12
        J20 = a * k20 + b * q02
        J21 = a * k21 + b * q12
        R00 = 1.0 + d * q00
        R11 = 1.0 + d * q11
        R22 = 1.0 + d * q22
        R01 = c * k01 + d * q01
        R02 = c * k02 + d * q02
        R10 = c * k10 + d * q01
        R12 = c * k12 + d * q12
        R20 = c * k20 + d * q02
        R21 = c * k21 + d * q12
        for i in range(3):
            c0, c1, c2 = C[i, 0], C[i, 1], C[i, 2]
            Mg[j, i, 0] = c0 * J00 + c1 * J10 + c2 * J20
            Mg[j, i, 1] = c0 * J01 + c1 * J11 + c2 * J21
            Mg[j, i, 2] = c0 * J02 + c1 * J12 + c2 * J22
            r0 = c0 * R00 + c1 * R10 + c2 * R20
            r1 = c0 * R01 + c1 * R11 + c2 * R21
            r2 = c0 * R02 + c1 * R12 + c2 * R22
            Ma[j, i, 0] = r0
            Ma[j, i, 1] = r1
            Ma[j, i, 2] = r2
            dvc[j, i] = r0 * dv[j, 0] + r1 * dv[j, 1] + r2 * dv[j, 2]


@njit(cache=True, nogil=True, error_model="numpy")
def series_matrices(
    A: NDArray[np.float64],
    w_phi: NDArray[np.float64],
    w_g0: NDArray[np.float64],
    w_g1: NDArray[np.float64],
    Phi: NDArray[np.float64],
    G0: NDArray[np.float64],
    TG1: NDArray[np.float64],
) -> None:
    """``Phi = sum_p w_phi[p] A^p`` and the first ``nc`` columns of ``G0 = sum_p w_g0[p] A^p``
    and ``T G1 = sum_p w_g1[p] A^p`` for every step (``linerr.errormodel.model._series``).

    Parameters
    ----------
    A : ndarray, shape (K, n, n)
        ``F T`` of every step (dimensionless).
    w_phi, w_g0, w_g1 : ndarray, shape (order + 1,)
        Series weights; ``w_phi[0:2] = 1``, ``w_g0[0] = 1, w_g0[1] = 0``, ``w_g1[0] = 0,
        w_g1[1] = 1`` (the first two terms are formed directly).
    Phi : ndarray, shape (K, n, n)
        Output, every entry written.
    G0, TG1 : ndarray, shape (K, n, nc)
        Outputs, every entry written; ``nc`` input columns are formed (psi and dv).

    Notes
    -----
    The powers are products with ``A``'s nonzeros only (32-34 of the 121 entries of the
    thesis model's ``F``), column by column in row order; the sums' terms are those of the
    dense products less the zero ones, so the result equals numpy's dense batched products to
    rounding (1e-16 of the matrices' scale, ``tests/errormodel``). The powers are held
    transposed (``PT[j, i] = (A^p)[i, j]``) in rows padded with zeros to a multiple of four,
    so each nonzero adds a contiguous row of whole vectors while every entry keeps the same
    sum in the same order.
    """
    K = A.shape[0]
    n = A.shape[1]
    nc = G0.shape[2]
    order = w_phi.size - 1
    w = (n + 3) // 4 * 4  # rows padded with zeros to whole 4-wide vectors
    PT = np.zeros((n, w))
    QT = np.zeros((n, w))
    PhiT = np.zeros((n, w))
    G0T = np.zeros((nc, w))
    G1T = np.zeros((nc, w))
    rows = np.empty(n * n, dtype=np.intp)
    cols = np.empty(n * n, dtype=np.intp)
    vals = np.empty(n * n)
    for k in range(K):
        nnz = 0
        for j in range(n):  # A's nonzeros column by column, rows ascending
            for r in range(n):
                a = A[k, r, j]
                if a != 0.0:
                    rows[nnz] = r
                    cols[nnz] = j
                    vals[nnz] = a
                    nnz += 1
        for j in range(n):
            for i in range(n):
                a = A[k, i, j]
                PT[j, i] = a
                PhiT[j, i] = (1.0 if i == j else 0.0) + a
        for j in range(nc):
            for i in range(n):
                G0T[j, i] = 1.0 if i == j else 0.0
                G1T[j, i] = A[k, i, j]
        for p in range(2, order + 1):
            for j in range(n):
                for i in range(w):
                    QT[j, i] = 0.0
            for z in range(nnz):
                r = rows[z]
                j = cols[z]
                a = vals[z]
                for i in range(w):
                    QT[j, i] += PT[r, i] * a
            fp = w_phi[p]
            g0 = w_g0[p]
            g1 = w_g1[p]
            for j in range(n):
                for i in range(w):
                    q = QT[j, i]
                    PT[j, i] = q
                    PhiT[j, i] += q * fp
            for j in range(nc):
                for i in range(w):
                    q = QT[j, i]
                    G0T[j, i] += q * g0
                    G1T[j, i] += q * g1
        for i in range(n):
            for j in range(n):
                Phi[k, i, j] = PhiT[j, i]
            for j in range(nc):
                G0[k, i, j] = G0T[j, i]
                TG1[k, i, j] = G1T[j, i]
