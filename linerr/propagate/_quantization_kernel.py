"""Compiled kernel of the quantizers' random-start covariance (numba).

One pass over the propagation steps does what :func:`linerr.propagate.quantization` describes for
every quantization source at once: the Fourier modes' per-sample increments of the step, their
input moments, the propagation of every mode's response and the weighted sum of the responses'
outer products. Nothing of size (modes x samples) or (modes x steps) is stored: per step the
kernel holds the modes' state and the moments of that step only.

Shapes: ``K`` propagation steps of ``m`` sensor samples (``N = K m``), ``n_src`` sources of
``C = 2 n_modes`` columns each (cosine modes, then sine), 11 states, 14 outputs.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray

from linerr.propagate._kernels import output_step, state_step, step_vectors

__all__ = ["cos_sin_2pi", "mode_covariances"]

Array = NDArray[np.float64]


# Taylor coefficients (-1)^n / (2n+1)! of the sine and (-1)^n / (2n)! of the cosine, n = 1..8
_S1, _S2, _S3, _S4, _S5, _S6, _S7, _S8 = (
    (-1.0) ** n / math.factorial(2 * n + 1) for n in range(1, 9)
)
_C1, _C2, _C3, _C4, _C5, _C6, _C7, _C8 = ((-1.0) ** n / math.factorial(2 * n) for n in range(1, 9))


@njit(cache=True, nogil=True, inline="always", error_model="numpy")
def cos_sin_2pi(f: float) -> tuple[float, float]:
    """``cos(2 pi f)`` and ``sin(2 pi f)`` for ``f`` in ``[0, 1)``, to 2e-16 absolute.

    ``f`` is reduced exactly to ``r = f - q / 4`` with ``|r| <= 1/8`` (Sterbenz), so the only
    rounding before the series is ``x = 2 pi r`` with ``|x| <= pi / 4``, where the Taylor series
    to ``x^17`` (sine) and ``x^16`` (cosine) leaves a remainder below 5e-17; the quadrant
    ``q mod 4`` swaps and signs the pair without a branch, so a loop of these vectorizes. Taking
    ``cos(2 pi f)`` from the library instead rounds ``2 pi f`` (up to 7e-16 at ``f`` near 1)
    and is 6 times slower here (``benchmarks/bench_linear.py``: ``quantizer_phases_*``).
    """
    q = math.floor(4.0 * f + 0.5)
    x = 2.0 * math.pi * (f - 0.25 * q)
    z = x * x
    s = x * (
        1.0
        + z
        * (_S1 + z * (_S2 + z * (_S3 + z * (_S4 + z * (_S5 + z * (_S6 + z * (_S7 + z * _S8)))))))
    )
    c = 1.0 + z * (
        _C1 + z * (_C2 + z * (_C3 + z * (_C4 + z * (_C5 + z * (_C6 + z * (_C7 + z * _C8))))))
    )
    k = int(q)
    odd = (k & 1) == 1
    a = s if odd else c
    b = c if odd else s
    return a * (1.0 - 2.0 * float(((k + 1) >> 1) & 1)), b * (1.0 - 2.0 * float((k >> 1) & 1))


@njit(cache=True, nogil=True, inline="always", error_model="numpy")
def _mode_increments(
    pulses: Array, src: int, j0: int, m: int, nm: int, prev: Array, h: Array, U: Array
) -> None:
    """``U[i, n] = cos(2 pi (n+1) s_j) - cos(2 pi (n+1) s_{j-1})``, ``U[i, nm + n]`` the same of
    ``sin``, for the samples ``j = j0 + i`` of one step of source ``src``.

    The harmonics come from the angle-addition recurrence on the reduced phase (no trigonometry
    of the large accumulated phases: a loiter turns an axis through 2e6 pulses), one harmonic
    for all the step's samples at a time (``h`` (4, m) scratch: the first harmonic's cosine and
    sine, then the current one's), so the samples' recurrences run side by side. ``prev``
    (n_src, 2 nm) carries each source's harmonics of the previous sample from step to step (1
    for the cosines and 0 for the sines before the first: ``s_{-1} = 0``).
    """
    for i in range(m):
        s = pulses[src, j0 + i]
        h[0, i], h[1, i] = cos_sin_2pi(s - math.floor(s))
        h[2, i] = h[0, i]
        h[3, i] = h[1, i]
    for n in range(nm):
        if n:
            for i in range(m):
                c = h[2, i]
                sn = h[3, i]
                h[2, i] = c * h[0, i] - sn * h[1, i]
                h[3, i] = sn * h[0, i] + c * h[1, i]
        U[0, n] = h[2, 0] - prev[src, n]
        U[0, nm + n] = h[3, 0] - prev[src, nm + n]
        for i in range(1, m):
            U[i, n] = h[2, i] - h[2, i - 1]
            U[i, nm + n] = h[3, i] - h[3, i - 1]
        prev[src, n] = h[2, m - 1]
        prev[src, nm + n] = h[3, m - 1]


@njit(cache=True, nogil=True, inline="always", error_model="numpy")
def _mode_moments(U: Array, VT: Array, m: int, nv: int, A: Array) -> None:
    """``A[v, c] = sum_i U[i, c] V[i, v]`` (i ascending) for ``v < nv``: the step's moments of
    every mode column of one source (the dot products of :func:`input_moments`, in its order).

    The columns are the inner, vectorized loop; four samples go through one local sum,
    ``((((A + u0 x0) + u1 x1) + u2 x2) + u3 x3)``, the same additions in the same order as four
    updates but with one load and store of ``A`` instead of four.
    """
    C = U.shape[1]
    for v in range(nv):
        for c in range(C):
            A[v, c] = 0.0
    i = 0
    while i + 3 < m:
        for v in range(nv):
            x0 = VT[v, i]
            x1 = VT[v, i + 1]
            x2 = VT[v, i + 2]
            x3 = VT[v, i + 3]
            for c in range(C):
                a = A[v, c] + U[i, c] * x0
                a = a + U[i + 1, c] * x1
                a = a + U[i + 2, c] * x2
                A[v, c] = a + U[i + 3, c] * x3
        i += 4
    while i < m:
        for v in range(nv):
            x = VT[v, i]
            for c in range(C):
                A[v, c] += U[i, c] * x
        i += 1


@njit(cache=True, nogil=True, inline="always", error_model="numpy")
def _weighted_outer(
    X: Array, Y: Array, c0: int, root_w: Array, i_n: int, i_e: int, Z: Array, P: Array, var: Array
) -> float:
    """``P = sum_c w_c x_c x_c^T`` over columns ``c0 .. c0 + C`` of the states ``X`` (11, .),
    ``var_i = sum_c w_c Y_ic^2`` of the outputs, and the return value ``sum_c w_c Y_nc Y_ec``.

    The columns are scaled by ``sqrt(w_c)`` first (``Z`` (C, 11) scratch), so every product is
    of two scaled entries and ``P`` is symmetric to the last bit.
    """
    n = X.shape[0]
    C = root_w.size
    for a in range(n):
        for c in range(C):
            Z[a, c] = root_w[c] * X[a, c0 + c]
    for a in range(n):
        for b in range(a, n):
            acc = 0.0
            for c in range(C):
                acc += Z[a, c] * Z[b, c]
            P[a, b] = acc
            P[b, a] = acc
    for i in range(Y.shape[0]):
        acc = 0.0
        for c in range(C):
            y = root_w[c] * Y[i, c0 + c]
            acc += y * y
        var[i] = acc
    acc = 0.0
    for c in range(C):
        acc += (root_w[c] * Y[i_n, c0 + c]) * (root_w[c] * Y[i_e, c0 + c])
    return acc


@njit(cache=True, nogil=True, error_model="numpy")
def mode_covariances(
    Mg: Array,
    Ma: Array,
    dvc: Array,
    fbar: Array,
    Phi: Array,
    G0: Array,
    G1: Array,
    H: Array,
    pulses: Array,
    axis: NDArray[np.intp],
    is_gyro: NDArray[np.bool_],
    weight: Array,
    X0: Array,
    m: int,
    dt: float,
    i_n: int,
    i_e: int,
    P: Array,
    var: Array,
    cross: Array,
) -> None:
    """Covariance of every quantization source with a random start, from its exact modes.

    Parameters
    ----------
    Mg, Ma, dvc, fbar, Phi, G0, G1, H : ndarray
        The error model's sample frames, velocity increments, mean specific force and step
        matrices (:class:`linerr.errormodel.ErrorModel`).
    pulses : ndarray, shape (n_src, N)
        Accumulated pre-quantization signal on each source's axis after each sample, pulses.
    axis : ndarray of intp, shape (n_src,)
        Body axis of each source.
    is_gyro : ndarray of bool, shape (n_src,)
        Gyro (attitude input) or accelerometer (velocity input) source.
    weight : ndarray, shape (n_src, C)
        Variance weight of each mode column (pulse weight^2 times the mode's spectral share).
    X0 : ndarray, shape (11, n_src C)
        Initial error state per unit coefficient of each mode column.
    m : int
        Sensor samples per step.
    dt : float
        Sensor interval, s.
    i_n, i_e : int
        Rows of the north and east position outputs.
    P : ndarray, shape (n_src, K+1, 11, 11)
        Output: state covariance of each source, SI^2.
    var : ndarray, shape (n_src, K+1, n_out)
        Output: output variances.
    cross : ndarray, shape (n_src, K+1)
        Output: north-east position covariance, m^2.

    The caller allocates the outputs (numpy's large arrays get huge pages, a kernel's own do
    not); every entry is written.
    """
    K = Phi.shape[0]
    n = Phi.shape[1]
    n_in = G0.shape[2]
    n_out = H.shape[1]
    n_src, C = weight.shape
    nm = C // 2
    S = n_src * C
    Vg = np.empty((3, m, 12))
    Va = np.empty((3, m, 6))
    VgT = np.empty((3, 12, m))
    VaT = np.empty((3, 6, m))
    D = np.empty((m, 3))
    Dp = np.empty((m, 3))
    tau = np.empty(m)
    for i in range(m):
        tau[i] = (m - i - 0.5) * dt
    U = np.empty((m, C))
    h = np.empty((4, m))
    A = np.empty((12, C))
    Z = np.empty((n, C))
    root_w = np.empty((n_src, C))
    for r in range(n_src):
        for c in range(C):
            root_w[r, c] = math.sqrt(weight[r, c])
    prev = np.empty((n_src, C))
    for r in range(n_src):
        for c in range(nm):
            prev[r, c] = 1.0
            prev[r, nm + c] = 0.0
    Xk = np.empty((n, S))
    Xn = np.empty((n, S))
    Yk = np.empty((n_out, S))
    m0 = np.empty((n_in, S))
    m1 = np.empty((n_in, S))
    for i in range(n):
        for s in range(S):
            Xk[i, s] = X0[i, s]
    for k in range(K + 1):
        for i in range(n_out):
            for s in range(S):
                Yk[i, s] = 0.0
        output_step(H[k], Xk, Yk)
        for r in range(n_src):
            cross[r, k] = _weighted_outer(Xk, Yk, r * C, root_w[r], i_n, i_e, Z, P[r, k], var[r, k])
        if k == K:
            break
        step_vectors(Mg, Ma, dvc, fbar, k, m, dt, tau, D, Dp, Vg, Va)
        for ax in range(3):
            for i in range(m):
                for v in range(12):
                    VgT[ax, v, i] = Vg[ax, i, v]
                for v in range(6):
                    VaT[ax, v, i] = Va[ax, i, v]
        for i in range(n_in):
            for s in range(S):
                m0[i, s] = 0.0
                m1[i, s] = 0.0
        for r in range(n_src):
            _mode_increments(pulses, r, k * m, m, nm, prev, h, U)
            c0 = r * C
            if is_gyro[r]:
                _mode_moments(U, VgT[axis[r]], m, 12, A)
                for q in range(6):
                    for c in range(C):
                        m0[q, c0 + c] = A[q, c]
                        m1[q, c0 + c] = A[6 + q, c]
            else:
                _mode_moments(U, VaT[axis[r]], m, 6, A)
                for q in range(3):
                    for c in range(C):
                        m0[3 + q, c0 + c] = A[q, c]
                        m1[3 + q, c0 + c] = A[3 + q, c]
        for i in range(n):
            for s in range(S):
                Xn[i, s] = 0.0
        state_step(Phi[k], G0[k], G1[k], Xk, m0, m1, Xn)
        Xk, Xn = Xn, Xk
