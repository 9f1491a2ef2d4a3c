"""Compiled kernels of the linear propagation (numba).

Shapes: ``K`` propagation steps of ``m`` sensor samples, ``S`` sources, 11 states, 6 input rows
(psi and dv).
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numpy.typing import NDArray

__all__ = [
    "covariance_moments",
    "first_order_hold_lag",
    "input_moments",
    "output_step",
    "propagate_covariance",
    "propagate_responses",
    "state_step",
    "step_vectors",
]

Array = NDArray[np.float64]


@njit(cache=True, nogil=True, inline="always", error_model="numpy")
def _dot12(per_unit: Array, r: int, j0: int, V: Array, m: int, acc: Array) -> None:
    """``acc[:12] = sum_i per_unit[r, j0 + i] V[i, :12]`` (i ascending) in registers."""
    a0 = a1 = a2 = a3 = a4 = a5 = 0.0
    b0 = b1 = b2 = b3 = b4 = b5 = 0.0
    for i in range(m):
        u = per_unit[r, j0 + i]
        a0 += u * V[i, 0]
        a1 += u * V[i, 1]
        a2 += u * V[i, 2]
        a3 += u * V[i, 3]
        a4 += u * V[i, 4]
        a5 += u * V[i, 5]
        b0 += u * V[i, 6]
        b1 += u * V[i, 7]
        b2 += u * V[i, 8]
        b3 += u * V[i, 9]
        b4 += u * V[i, 10]
        b5 += u * V[i, 11]
    acc[0] = a0
    acc[1] = a1
    acc[2] = a2
    acc[3] = a3
    acc[4] = a4
    acc[5] = a5
    acc[6] = b0
    acc[7] = b1
    acc[8] = b2
    acc[9] = b3
    acc[10] = b4
    acc[11] = b5


@njit(cache=True, nogil=True, inline="always", error_model="numpy")
def _dot6(per_unit: Array, r: int, j0: int, V: Array, m: int, acc: Array) -> None:
    """``acc[:6] = sum_i per_unit[r, j0 + i] V[i, :6]`` (i ascending) in registers."""
    a0 = a1 = a2 = a3 = a4 = a5 = 0.0
    for i in range(m):
        u = per_unit[r, j0 + i]
        a0 += u * V[i, 0]
        a1 += u * V[i, 1]
        a2 += u * V[i, 2]
        a3 += u * V[i, 3]
        a4 += u * V[i, 4]
        a5 += u * V[i, 5]
    acc[0] = a0
    acc[1] = a1
    acc[2] = a2
    acc[3] = a3
    acc[4] = a4
    acc[5] = a5


@njit(cache=True, nogil=True, inline="always", error_model="numpy")
def step_vectors(
    Mg: Array,
    Ma: Array,
    dvc: Array,
    fbar: Array,
    k: int,
    m: int,
    dt: float,
    tau: Array,
    D: Array,
    Dp: Array,
    Vg: Array,
    Va: Array,
) -> None:
    """The per-sample vectors of step ``k`` that every source's input moments are dot products
    with (:func:`input_moments`): ``Vg`` (3, m, 12) per gyro axis, ``Va`` (3, m, 6) per
    accelerometer axis, from the scratch sums ``D``, ``Dp`` (m, 3) and the times ``tau`` (m,)
    from mid-sample to the step end, s."""
    f0 = fbar[k, 0] * dt
    f1 = fbar[k, 1] * dt
    f2 = fbar[k, 2] * dt
    s0 = 0.0
    s1 = 0.0
    s2 = 0.0
    t0 = 0.0
    t1 = 0.0
    t2 = 0.0
    for i in range(m - 1, -1, -1):
        j = k * m + i
        d0 = dvc[j, 0] - f0
        d1 = dvc[j, 1] - f1
        d2 = dvc[j, 2] - f2
        D[i, 0] = s0 + 0.5 * d0
        D[i, 1] = s1 + 0.5 * d1
        D[i, 2] = s2 + 0.5 * d2
        Dp[i, 0] = t0 + 0.5 * tau[i] * d0
        Dp[i, 1] = t1 + 0.5 * tau[i] * d1
        Dp[i, 2] = t2 + 0.5 * tau[i] * d2
        s0 += d0
        s1 += d1
        s2 += d2
        t0 += tau[i] * d0
        t1 += tau[i] * d1
        t2 += tau[i] * d2
    for ax in range(3):
        for i in range(m):
            j = k * m + i
            g0 = Mg[j, 0, ax]
            g1 = Mg[j, 1, ax]
            g2 = Mg[j, 2, ax]
            ti = tau[i]
            Vg[ax, i, 0] = -g0
            Vg[ax, i, 1] = -g1
            Vg[ax, i, 2] = -g2
            Vg[ax, i, 3] = g1 * D[i, 2] - g2 * D[i, 1]
            Vg[ax, i, 4] = g2 * D[i, 0] - g0 * D[i, 2]
            Vg[ax, i, 5] = g0 * D[i, 1] - g1 * D[i, 0]
            Vg[ax, i, 6] = -ti * g0
            Vg[ax, i, 7] = -ti * g1
            Vg[ax, i, 8] = -ti * g2
            Vg[ax, i, 9] = g1 * Dp[i, 2] - g2 * Dp[i, 1]
            Vg[ax, i, 10] = g2 * Dp[i, 0] - g0 * Dp[i, 2]
            Vg[ax, i, 11] = g0 * Dp[i, 1] - g1 * Dp[i, 0]
            a0 = Ma[j, 0, ax]
            a1 = Ma[j, 1, ax]
            a2 = Ma[j, 2, ax]
            Va[ax, i, 0] = a0
            Va[ax, i, 1] = a1
            Va[ax, i, 2] = a2
            Va[ax, i, 3] = ti * a0
            Va[ax, i, 4] = ti * a1
            Va[ax, i, 5] = ti * a2


@njit(cache=True, nogil=True, error_model="numpy")
def input_moments(
    Mg: Array,
    Ma: Array,
    dvc: Array,
    fbar: Array,
    per_unit: Array,
    axis: NDArray[np.intp],
    is_gyro: NDArray[np.bool_],
    col: NDArray[np.intp],
    m: int,
    dt: float,
    m0: Array,
    m1: Array,
) -> None:
    """Add the time moments of every constant source's per-unit inputs to ``m0``, ``m1``.

    Source ``r`` acts on body axis ``axis[r]`` of its sensor with per-unit increment error
    ``u_j = per_unit[r, j]`` at sample j and fills column ``col[r]`` of ``m0, m1`` (K, 6, S).

    Gyro source, with ``g_j = Mg_j[:, axis]``: attitude input ``b_j = -u_j g_j``; the attitude at
    mid-interval ``p_j = sum_{i<j} b_i + b_j / 2`` couples into velocity as
    ``w_j = -p_j x d_j``, ``d_j = dvc_j - fbar_k dt`` (the part the mean-force coupling in ``F``
    misses). Summing by parts, ``sum_j w_j = sum_i u_i g_i x D_i`` and
    ``sum_j tau_j w_j = sum_i u_i g_i x D'_i`` with ``D_i = d_i / 2 + sum_{j>i} d_j`` and
    ``D'_i = tau_i d_i / 2 + sum_{j>i} tau_j d_j``, so every source is a dot product of its
    ``u`` with per-axis sample vectors computed once per step.
    Accelerometer source: ``b_j = u_j Ma_j[:, axis]`` into dv.
    ``m0 += b``, ``m1 += tau_j b`` with ``tau_j`` the time from mid-sample to the step end.
    """
    K = m0.shape[0]
    n_src = per_unit.shape[0]
    # every entry of these is written before it is read: np.empty, not np.zeros (one
    # allocation implementation less to compile)
    Vg = np.empty((3, m, 12))
    Va = np.empty((3, m, 6))
    D = np.empty((m, 3))
    Dp = np.empty((m, 3))
    tau = np.empty(m)
    for i in range(m):
        tau[i] = (m - i - 0.5) * dt
    acc = np.empty(12)
    for k in range(K):
        step_vectors(Mg, Ma, dvc, fbar, k, m, dt, tau, D, Dp, Vg, Va)
        for r in range(n_src):
            ax = axis[r]
            s = col[r]
            if is_gyro[r]:
                _dot12(per_unit, r, k * m, Vg[ax], m, acc)
                for q in range(6):
                    m0[k, q, s] += acc[q]
                    m1[k, q, s] += acc[6 + q]
            else:
                _dot6(per_unit, r, k * m, Va[ax], m, acc)
                for q in range(3):
                    m0[k, 3 + q, s] += acc[q]
                    m1[k, 3 + q, s] += acc[3 + q]


@njit(cache=True, nogil=True, inline="always", error_model="numpy")
def output_step(Hk: Array, Xk: Array, Yk: Array) -> None:
    """``Yk += Hk Xk`` for every column (``Yk`` zero on entry: the outputs of one step)."""
    n_out, n = Hk.shape
    S = Xk.shape[1]
    for i in range(n_out):
        for j in range(n):
            h = Hk[i, j]
            if h != 0.0:
                for s in range(S):
                    Yk[i, s] += h * Xk[j, s]


@njit(cache=True, nogil=True, inline="always", error_model="numpy")
def state_step(
    Phik: Array, G0k: Array, G1k: Array, Xk: Array, m0k: Array, m1k: Array, Xn: Array
) -> None:
    """``Xn += Phik Xk + G0k m0k + G1k m1k`` for every column (``Xn`` zero on entry)."""
    n = Phik.shape[0]
    n_in = G0k.shape[1]
    S = Xk.shape[1]
    for i in range(n):
        for j in range(n):
            p = Phik[i, j]
            if p != 0.0:
                for s in range(S):
                    Xn[i, s] += p * Xk[j, s]
        for j in range(n_in):
            g0 = G0k[i, j]
            g1 = G1k[i, j]
            if g0 != 0.0 or g1 != 0.0:
                for s in range(S):
                    Xn[i, s] += g0 * m0k[j, s] + g1 * m1k[j, s]


@njit(cache=True, nogil=True, error_model="numpy")
def propagate_responses(
    Phi: Array, G0: Array, G1: Array, H: Array, m0: Array, m1: Array, X0: Array, X: Array, Y: Array
) -> None:
    """``X_{k+1} = Phi_k X_k + G0_k m0_k + G1_k m1_k`` and ``Y_k = H_k X_k`` for all sources.

    ``X`` (K+1, 11, S) and ``Y`` (K+1, n_out, S) are outputs the caller allocates (numpy's
    large arrays get huge pages, a kernel's own do not); every entry is written.
    """
    K = Phi.shape[0]
    n = Phi.shape[1]
    n_out = H.shape[1]
    S = X0.shape[1]
    for i in range(n):  # element by element: a slice assignment compiles numba's
        for s in range(S):  # broadcast-error messages (string formatting, ~4 s on a fresh cache)
            X[0, i, s] = X0[i, s]
    for k in range(K + 1):
        for i in range(n_out):
            for s in range(S):
                Y[k, i, s] = 0.0
        output_step(H[k], X[k], Y[k])
        if k == K:
            break
        for i in range(n):
            for s in range(S):
                X[k + 1, i, s] = 0.0
        state_step(Phi[k], G0[k], G1[k], X[k], m0[k], m1[k], X[k + 1])


@njit(cache=True, nogil=True, error_model="numpy")
def covariance_moments(
    M: Array, var: Array, m: int, dt: float, Q0: Array, Q1: Array, Q2: Array
) -> None:
    """Zeroth, first and second moments of a white increment noise's covariance input (3x3).

    Sample j adds ``A_j = M_j D M_j^T`` (``D = diag(var)``, per-sample variances per body axis)
    to ``Q0[k]`` (K, 3, 3), ``tau_j A_j`` to ``Q1[k]`` and ``tau_j^2 A_j`` to ``Q2[k]``
    (``tau_j``: time from the sample to the step end, s).
    """
    K = Q0.shape[0]
    s0 = np.empty((3, 3))
    s1 = np.empty((3, 3))
    s2 = np.empty((3, 3))
    for k in range(K):
        # the step's sums in local storage, then one write (same order of additions)
        for r in range(3):
            for c in range(3):
                s0[r, c] = Q0[k, r, c]
                s1[r, c] = Q1[k, r, c]
                s2[r, c] = Q2[k, r, c]
        for i in range(m):
            j = k * m + i
            tau = (m - i - 0.5) * dt
            for r in range(3):
                for c in range(3):
                    acc = 0.0
                    for a in range(3):
                        acc += M[j, r, a] * var[a] * M[j, c, a]
                    s0[r, c] += acc
                    s1[r, c] += tau * acc
                    s2[r, c] += tau * tau * acc
        for r in range(3):
            for c in range(3):
                Q0[k, r, c] = s0[r, c]
                Q1[k, r, c] = s1[r, c]
                Q2[k, r, c] = s2[r, c]


@njit(cache=True, nogil=True, error_model="numpy")
def propagate_covariance(
    Phi: Array,
    F: Array,
    H: Array,
    Q0: Array,
    Q1: Array,
    Q2: Array,
    row0: int,
    i_n: int,
    i_e: int,
    P: Array,
    var: Array,
    cross: Array,
) -> None:
    """``P_{k+1} = Phi P Phi^T + Q_k`` from ``P_0 = 0`` with a noise entering rows
    ``row0:row0+3``: ``Q_k = E Q0_k E^T + F E Q1_k E^T + E Q1_k E^T F^T + F E Q2_k E^T F^T``
    (E selects the block). This is ``sum_j (I + tau_j F) E A_j E^T (I + tau_j F)^T``, a sum of
    positive semidefinite terms, so ``P`` stays positive semidefinite (the first-order form
    without the ``Q2`` term is indefinite in the first steps, where the velocity block of
    ``Q_k`` would be missing).

    The outputs are arrays the caller allocates (numpy's large arrays get huge pages, a
    kernel's own do not); every entry is written:

    - ``P`` (K+1, 11, 11): the state covariance;
    - ``var`` (K+1, n_out): the output variances ``diag(H P H^T)``;
    - ``cross`` (K+1,): the output covariance between rows ``i_n`` and ``i_e``.
    """
    K = Phi.shape[0]
    n = Phi.shape[1]
    n_out = H.shape[1]
    for i in range(n):
        for j in range(n):
            P[0, i, j] = 0.0
    T1 = np.empty((n, n))
    T2 = np.empty((n_out, n))
    FQ = np.empty((n, 3))
    FQ2 = np.empty((n, 3))
    for k in range(K + 1):
        Pk = P[k]
        for i in range(n_out):
            for j in range(n):
                T2[i, j] = 0.0
            for q in range(n):
                h = H[k, i, q]
                if h != 0.0:
                    for j in range(n):
                        T2[i, j] += h * Pk[q, j]
        for i in range(n_out):
            acc = 0.0
            for q in range(n):
                acc += T2[i, q] * H[k, i, q]
            var[k, i] = acc
        acc = 0.0
        for q in range(n):
            acc += T2[i_n, q] * H[k, i_e, q]
        cross[k] = acc
        if k == K:
            break
        for i in range(n):
            for j in range(n):
                T1[i, j] = 0.0
            for q in range(n):
                ph = Phi[k, i, q]
                if ph != 0.0:
                    for j in range(n):
                        T1[i, j] += ph * Pk[q, j]
        for i in range(n):
            for c in range(3):
                acc = 0.0
                for q in range(3):
                    acc += F[k, i, row0 + q] * Q1[k, q, c]
                FQ[i, c] = acc
                acc = 0.0
                for q in range(3):
                    acc += F[k, i, row0 + q] * Q2[k, q, c]
                FQ2[i, c] = acc
        Pn = P[k + 1]
        for i in range(n):
            for j in range(i, n):
                acc = 0.0
                for q in range(n):
                    acc += T1[i, q] * Phi[k, j, q]
                for c in range(3):
                    acc += FQ2[i, c] * F[k, j, row0 + c]
                if row0 <= j < row0 + 3:
                    acc += FQ[i, j - row0]
                if row0 <= i < row0 + 3:
                    acc += FQ[j, i - row0]
                    if row0 <= j < row0 + 3:
                        acc += Q0[k, i - row0, j - row0]
                Pn[i, j] = acc
                Pn[j, i] = acc


@njit(cache=True, nogil=True, error_model="numpy")
def first_order_hold_lag(x: Array, a0: float, a1: float, beta: float, y0: float) -> Array:
    """``y_k = a0 x_k + a1 x_{k-1} + beta y_{k-1}``, ``y_0 = y0``: a first-order lag of a signal
    linear between its samples (:func:`linerr.baro.lag_coefficients`)."""
    y = np.empty_like(x)
    y[0] = y0
    for k in range(1, x.size):
        y[k] = a0 * x[k] + a1 * x[k - 1] + beta * y[k - 1]
    return y
