"""The structural increments' array form (numpy-style passes): the references the compiled
station kernels of linerr.structure._kernels are tested against."""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


@njit(cache=False, nogil=True)
def rotate_by_rotvec(v: FloatArray, x: FloatArray) -> FloatArray:  # pragma: no cover - compiled
    """``exp([v_k x]) x_k`` for every row ``k`` (Rodrigues, without forming the matrices).

    Parameters
    ----------
    v : ndarray, shape (n, 3)
        Rotation vectors, rad.
    x : ndarray, shape (n, 3)
        Vectors to rotate (any unit).

    Returns
    -------
    ndarray, shape (n, 3)
        ``x + a (v x x) + b (v x (v x x))`` with ``a = sin(t) / t``,
        ``b = (1 - cos t) / t^2``, ``t = |v|`` (series below 1e-8 rad).
    """
    n = v.shape[0]
    out = np.empty((n, 3))
    for k in range(n):
        v0, v1, v2 = v[k, 0], v[k, 1], v[k, 2]
        x0, x1, x2 = x[k, 0], x[k, 1], x[k, 2]
        th = math.sqrt(v0 * v0 + v1 * v1 + v2 * v2)
        if th < 1e-8:
            a = 1.0 - th * th / 6.0
            b = 0.5 - th * th / 24.0
        else:
            a = math.sin(th) / th
            b = (1.0 - math.cos(th)) / (th * th)
        c0 = v1 * x2 - v2 * x1
        c1 = v2 * x0 - v0 * x2
        c2 = v0 * x1 - v1 * x0
        d0 = v1 * c2 - v2 * c1
        d1 = v2 * c0 - v0 * c2
        d2 = v0 * c1 - v1 * c0
        out[k, 0] = x0 + a * c0 + b * d0
        out[k, 1] = x1 + a * c1 + b * d1
        out[k, 2] = x2 + a * c2 + b * d2
    return out


@njit(cache=False, nogil=True)
def _cross_rows(a: FloatArray, b: FloatArray) -> FloatArray:  # pragma: no cover - compiled
    n = a.shape[0]
    out = np.empty((n, 3))
    for k in range(n):
        a0, a1, a2 = a[k, 0], a[k, 1], a[k, 2]
        b0, b1, b2 = b[k, 0], b[k, 1], b[k, 2]
        out[k, 0] = a1 * b2 - a2 * b1
        out[k, 1] = a2 * b0 - a0 * b2
        out[k, 2] = a0 * b1 - a1 * b0
    return out


def cross(a: FloatArray, b: FloatArray) -> FloatArray:
    """Row-wise cross product of ``(n, 3)`` arrays (either may be a single ``(3,)`` vector).

    The same products and differences as :func:`numpy.cross` (bit-identical), in one compiled
    pass without its temporaries.
    """
    a2 = np.asarray(a, dtype=np.float64)
    b2 = np.asarray(b, dtype=np.float64)
    shape = np.broadcast_shapes(a2.shape, b2.shape)
    if len(shape) != 2 or shape[1] != 3:
        return np.asarray(np.cross(a2, b2), dtype=np.float64)
    return _cross_rows(np.broadcast_to(a2, shape), np.broadcast_to(b2, shape))
