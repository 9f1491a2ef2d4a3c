"""Numerical health checks of the propagation and the simulator.

The linear propagation (:mod:`linerr.propagate`) and the nonlinear simulator (:mod:`linerr.nav`)
call these on their results; a violation raises :class:`~linerr.errors.NumericalHealthError`
whose message names the quantity, the time (s) of the first violation and the size of the
violation against the stated tolerance. The checks are vectorized over time and cost a small
fraction of the work they check.

Tolerances (dimensionless):

- covariance ``P`` (any units per state): symmetric to :data:`COVARIANCE_SYMMETRY_TOL` and positive
  semidefinite to :data:`COVARIANCE_PSD_TOL`, both relative to ``sqrt(P_ii P_jj)``, i.e. checked on
  the correlation matrix ``D^-1 P D^-1`` (``D = sqrt(diag P)``, zero-variance states left out), so
  states in rad and in m are judged alike; every entry finite and every diagonal entry >= 0.
  Positive semidefiniteness is decided by a Cholesky factorization of ``sym(R) + tol I``
  (compiled, one pass over the history), which succeeds exactly when the smallest eigenvalue of
  ``sym(R)`` is above ``-tol``; only a failing matrix is handed to ``eigvalsh`` for the message.
  This costs about a tenth of an ``eigvalsh`` on every matrix. The propagation's covariance
  histories take the Cholesky test on every :data:`HISTORY_PSD_STRIDE`-th output step and the
  last (finiteness, variances and symmetry on every step): a recursion
  ``P_{k+1} = Phi P_k Phi^T + Q_k`` that loses positive semidefiniteness by more than rounding
  keeps the negative direction for many steps, and the test is most of the checks' cost.
- unit quaternion: ``| |q| - 1 | <=`` :data:`QUATERNION_NORM_TOL`.
- direction cosine matrix: ``max |C^T C - I| <=`` :data:`DCM_ORTHONORMALITY_TOL` and
  ``det C > 0``.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from linerr._native import kernel
from linerr.errors import NumericalHealthError

__all__ = [
    "COVARIANCE_PSD_TOL",
    "COVARIANCE_SYMMETRY_TOL",
    "DCM_ORTHONORMALITY_TOL",
    "HISTORY_PSD_STRIDE",
    "QUATERNION_NORM_TOL",
    "check_covariance",
    "check_dcm",
    "check_finite",
    "check_unit_quaternion",
]

FloatArray = NDArray[np.float64]

COVARIANCE_SYMMETRY_TOL = 1e-9
"""Largest allowed ``|P_ij - P_ji| / sqrt(P_ii P_jj)`` (1)."""

COVARIANCE_PSD_TOL = 1e-6
"""Most negative allowed eigenvalue of the correlation matrix ``D^-1 P D^-1`` (1)."""

HISTORY_PSD_STRIDE = 10
"""Output steps between the positive-semidefiniteness tests of a propagated covariance history
(``psd_stride`` of :func:`check_covariance` in :mod:`linerr.propagate`): 10 s at the default
1 Hz output; the other checks run on every step."""

QUATERNION_NORM_TOL = 1e-9
"""Largest allowed ``| |q| - 1 |`` (1)."""

DCM_ORTHONORMALITY_TOL = 1e-9
"""Largest allowed entry of ``|C^T C - I|`` (1)."""


def _times(time: Any, n: int) -> FloatArray:
    if time is None:
        return np.arange(n, dtype=float)
    t = np.asarray(time, dtype=float).reshape(-1)
    if t.size != n:
        return np.arange(n, dtype=float)
    return t


def _fail(quantity: str, t: float, detail: str) -> NumericalHealthError:
    return NumericalHealthError(f"numerical health: {quantity} at t = {t:.6g} s: {detail}")


def check_finite(values: Any, quantity: str, time: Any = None) -> None:
    """Raise if any entry of a time-first array is NaN or infinite.

    Parameters
    ----------
    values : array_like, shape (n, ...)
        Time-first history.
    quantity : str
        Name used in the message (e.g. ``"state transition Phi"``).
    time : array_like, shape (n,), optional
        Times (s) of the rows; the row index is reported when omitted.

    Raises
    ------
    NumericalHealthError
        Naming the quantity and the first time with a non-finite entry.
    """
    arr = np.asarray(values, dtype=float)
    if arr.ndim == 0:
        arr = arr.reshape(1)
    bad = ~np.isfinite(arr.reshape(arr.shape[0], -1)).all(axis=1)
    if bad.any():
        k = int(np.argmax(bad))
        raise _fail(quantity, float(_times(time, arr.shape[0])[k]), "non-finite value (NaN or inf)")


def check_covariance(
    P: Any,
    quantity: str = "covariance",
    time: Any = None,
    *,
    symmetry_tol: float = COVARIANCE_SYMMETRY_TOL,
    psd_tol: float = COVARIANCE_PSD_TOL,
    psd_stride: int = 1,
) -> None:
    """Check that covariance matrices are finite, symmetric and positive semidefinite.

    Parameters
    ----------
    P : array_like, shape (n, m, m) or (m, m)
        Covariance history (time first), any units per state.
    quantity : str
        Name used in the message.
    time : array_like, shape (n,), optional
        Times, s.
    symmetry_tol, psd_tol : float
        Tolerances on the correlation matrix (see the module docstring).
    psd_stride : int
        Check positive semidefiniteness on every ``psd_stride``-th matrix and the last (1:
        every matrix); finiteness, variances and symmetry are checked on every matrix.

    Raises
    ------
    NumericalHealthError
        Non-finite entry, negative variance, asymmetry or a negative eigenvalue beyond the
        tolerance, naming the quantity, the first bad time and the size.
    """
    arr = np.asarray(P, dtype=float)
    if arr.ndim == 2:
        arr = arr[None]
    if arr.ndim != 3 or arr.shape[1] != arr.shape[2]:
        raise ValueError(f"{quantity}: expected (n, m, m) matrices, got shape {arr.shape}")
    n = arr.shape[0]
    if n == 0:
        return
    t = _times(time, n)
    stride = max(1, int(psd_stride))
    first = kernel("scan_covariance")(np.ascontiguousarray(arr), symmetry_tol, psd_tol, stride)
    k_bad, k_neg, i_neg, k_asym, asym, k_psd = first
    if k_bad >= 0:
        raise _fail(quantity, float(t[k_bad]), "non-finite value (NaN or inf)")
    if k_neg >= 0:
        raise _fail(
            quantity,
            float(t[k_neg]),
            f"negative variance P[{i_neg},{i_neg}] = {arr[k_neg, i_neg, i_neg]:.3e}",
        )
    if k_asym >= 0:
        raise _fail(
            quantity,
            float(t[k_asym]),
            f"not symmetric: max |P_ij - P_ji| / sqrt(P_ii P_jj) = {asym:.3e} > {symmetry_tol:g}",
        )
    if k_psd >= 0:
        # the Cholesky attempt failed here: the smallest eigenvalue states by how much
        low = float(np.linalg.eigvalsh(_correlation(arr[k_psd]))[0])
        if low < -psd_tol:
            raise _fail(
                quantity,
                float(t[k_psd]),
                f"not positive semidefinite: smallest correlation eigenvalue {low:.3e} "
                f"< -{psd_tol:g}",
            )
        # a rounding-level boundary case of the Cholesky test: decide by the eigenvalues
        lam = np.linalg.eigvalsh(np.stack([_correlation(a) for a in arr[k_psd + 1 :: stride]]))
        bad = np.flatnonzero(lam[:, 0] < -psd_tol) if lam.size else np.zeros(0, dtype=int)
        if bad.size:
            k = k_psd + 1 + int(bad[0]) * stride
            raise _fail(
                quantity,
                float(t[k]),
                f"not positive semidefinite: smallest correlation eigenvalue "
                f"{lam[bad[0], 0]:.3e} < -{psd_tol:g}",
            )


def _correlation(P: FloatArray) -> FloatArray:
    """Symmetric part of ``D^-1 P D^-1`` (zero-variance states left at 0)."""
    d = np.sqrt(np.clip(np.diagonal(P), 0.0, None))
    inv = np.where(d > 0.0, 1.0 / np.where(d > 0.0, d, 1.0), 0.0)
    R = P * inv[:, None] * inv[None, :]
    return np.asarray(0.5 * (R + R.T))


def check_unit_quaternion(
    q: Any, quantity: str = "quaternion", time: Any = None, *, tol: float = QUATERNION_NORM_TOL
) -> None:
    """Check that quaternions have unit norm.

    Parameters
    ----------
    q : array_like, shape (n, 4) or (4,)
        Quaternions, scalar first.
    quantity : str
        Name used in the message.
    time : array_like, shape (n,), optional
        Times, s.
    tol : float
        Largest allowed ``| |q| - 1 |``.

    Raises
    ------
    NumericalHealthError
        Naming the quantity, the first bad time and the norm.
    """
    arr = np.asarray(q, dtype=float).reshape(-1, 4)
    t = _times(time, arr.shape[0])
    check_finite(arr, quantity, t)
    dev = np.abs(np.linalg.norm(arr, axis=1) - 1.0)
    if (dev > tol).any():
        k = int(np.argmax(dev > tol))
        raise _fail(
            quantity,
            float(t[k]),
            f"norm {np.linalg.norm(arr[k]):.12g} differs from 1 by more than {tol:g}",
        )


def check_dcm(
    C: Any, quantity: str = "DCM", time: Any = None, *, tol: float = DCM_ORTHONORMALITY_TOL
) -> None:
    """Check that direction cosine matrices are orthonormal and proper (det = +1).

    Parameters
    ----------
    C : array_like, shape (n, 3, 3) or (3, 3)
        Matrices.
    quantity : str
        Name used in the message.
    time : array_like, shape (n,), optional
        Times, s.
    tol : float
        Largest allowed entry of ``|C^T C - I|``.

    Raises
    ------
    NumericalHealthError
        Naming the quantity, the first bad time and the deviation.
    """
    arr = np.ascontiguousarray(np.asarray(C, dtype=float).reshape(-1, 3, 3))
    t = _times(time, arr.shape[0])
    k_bad, k_dev, dev, k_det, det = kernel("scan_dcm")(arr, tol)
    if k_bad >= 0:
        raise _fail(quantity, float(t[k_bad]), "non-finite value (NaN or inf)")
    if k_dev >= 0:
        raise _fail(
            quantity, float(t[k_dev]), f"not orthonormal: max |C^T C - I| = {dev:.3e} > {tol:g}"
        )
    if k_det >= 0:
        raise _fail(quantity, float(t[k_det]), f"improper rotation: det = {det:.6g}")
