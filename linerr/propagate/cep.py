"""Circular error probable of a zero-mean elliptical (bivariate Gaussian) horizontal error.

Definition used: CEP is the radius ``r`` of the circle centred on the true position that contains
the horizontal error with probability 1/2, for a zero-mean Gaussian with 2x2 covariance ``P``
(eigenvalues ``l1 >= l2``). With the error whitened in polar coordinates,

    P(|x| <= r) = 1 - (1 / 2 pi) int_0^{2 pi} exp(-r^2 / (2 (l1 cos^2 t + l2 sin^2 t))) dt,

exact for any ellipticity (``l2 = 0`` included). ``CEP = sqrt(l1) c(l2 / l1)``; the function
``c(u)`` on ``[0, 1]`` is solved once (bisection on the midpoint rule of the periodic integral,
spectrally accurate) and held as a Chebyshev fit in the axis ratio ``sqrt(u)`` (``c`` is not
analytic in ``u`` at 0), accurate to ~1e-13 relative, so CEP histories
cost a polynomial evaluation. ``c(1) = sqrt(2 ln 2) = 1.1774`` (circular), ``c(0) = 0.6745``
(the median of a half-normal, a line error). :func:`cep_circular_approx` gives the common
approximation ``0.5887 (sigma_1 + sigma_2)`` for comparison (good to a few per cent for axis
ratios above about 0.3, poor for very elongated ellipses: 0.5887 instead of 0.6745 on a line).
"""

from __future__ import annotations

from functools import lru_cache
from typing import Any

import numpy as np
from numpy.polynomial import chebyshev as cheb
from numpy.typing import ArrayLike, NDArray

from linerr.errors import LinerrError

__all__ = [
    "N_THETA",
    "cep",
    "cep_circular_approx",
    "cep_coefficients",
    "cep_from_covariance",
    "probability_within",
]

FloatArray = NDArray[np.float64]

_N_THETA = 512  # trapezoid nodes over [0, pi/2] (the integrand has quarter symmetry)
_DEGREE = 100  # Chebyshev degree of c(sqrt(u))


def probability_within(radius: ArrayLike, l1: ArrayLike, l2: ArrayLike) -> FloatArray:
    """Probability that a zero-mean Gaussian 2-D error lies within ``radius``.

    Parameters
    ----------
    radius : array_like
        Circle radius (same unit as the square roots of the variances).
    l1, l2 : array_like
        Principal variances (>= 0, not both 0), broadcast with ``radius``.

    Returns
    -------
    ndarray
        ``P(|x| <= radius)``.
    """
    r = np.asarray(radius, dtype=float)[..., None]
    return _within(r, *_nodes(l1, l2))


def _nodes(l1: ArrayLike, l2: ArrayLike) -> tuple[NDArray[np.bool_], FloatArray]:
    """The radius-free part of :func:`probability_within`: where the variance along each node
    direction, ``s = l1 cos^2 t + l2 sin^2 t``, is positive, and ``2 s`` there (1 elsewhere)."""
    a = np.asarray(l1, dtype=float)[..., None]
    b = np.asarray(l2, dtype=float)[..., None]
    t = (np.arange(_N_THETA) + 0.5) * (0.5 * np.pi / _N_THETA)
    s = a * np.cos(t) ** 2 + b * np.sin(t) ** 2
    positive = s > 0.0
    return positive, 2.0 * np.where(positive, s, 1.0)


def _within(r: FloatArray, positive: NDArray[np.bool_], den: FloatArray) -> FloatArray:
    """:func:`probability_within` at radii ``r`` (..., 1) from :func:`_nodes`."""
    with np.errstate(divide="ignore", over="ignore", invalid="ignore"):
        ex = np.where(positive, np.exp(-(r**2) / den), 0.0)
    out: FloatArray = 1.0 - ex.mean(axis=-1)
    return out


@lru_cache(maxsize=1)
def _fit() -> FloatArray:
    """Chebyshev coefficients of ``c`` in the axis ratio ``rho = sqrt(u)`` (``x = 2 rho - 1``).

    The bisection stops where no bracket moves any more (the midpoint of two adjacent floats is
    one of them), at most 60 halvings: the same brackets as 60 halvings, in about 53; the node
    terms are computed once (they do not depend on the radius)."""
    x = np.cos(np.pi * (np.arange(_DEGREE + 1) + 0.5) / (_DEGREE + 1))
    u = (0.5 * (x + 1.0)) ** 2
    lo = np.full_like(u, 0.5)
    hi = np.full_like(u, 1.5)
    nodes = _nodes(np.ones_like(u), u)
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        below = _within(mid[..., None], *nodes) < 0.5
        lo_next = np.where(below, mid, lo)
        hi_next = np.where(below, hi, mid)
        if np.array_equal(lo_next, lo) and np.array_equal(hi_next, hi):
            break
        lo, hi = lo_next, hi_next
    c = 0.5 * (lo + hi)
    coef: FloatArray = np.asarray(cheb.chebfit(x, c, _DEGREE), dtype=np.float64)
    return coef


N_THETA = _N_THETA
"""Midpoint nodes over [0, pi/2] of :func:`probability_within`."""


def cep_coefficients() -> FloatArray:
    """The Chebyshev coefficients of ``c(rho)``, ``rho = sqrt(l2 / l1)``, in ``x = 2 rho - 1``
    (a copy): ``CEP = sqrt(l1) chebval(x, coefficients)``. Other evaluators of the same CEP (the
    report's what-if page) use these, so they agree with :func:`cep` to rounding."""
    return np.array(_fit(), dtype=np.float64)


def cep(l1: ArrayLike, l2: ArrayLike) -> Any:
    """Exact CEP of a zero-mean elliptical Gaussian from its principal variances.

    Parameters
    ----------
    l1, l2 : array_like
        Principal variances (any order, >= 0), broadcast together.

    Returns
    -------
    ndarray or float
        CEP, in the unit of ``sqrt(l1)``; 0 where both variances are 0.
    """
    a = np.asarray(l1, dtype=float)
    b = np.asarray(l2, dtype=float)
    if np.any(a < 0) or np.any(b < 0):
        raise LinerrError("cep: variances must be >= 0")
    big = np.maximum(a, b)
    small = np.minimum(a, b)
    with np.errstate(divide="ignore", invalid="ignore"):
        u = np.where(big > 0.0, small / np.where(big > 0.0, big, 1.0), 1.0)
    out = np.sqrt(big) * cheb.chebval(2.0 * np.sqrt(u) - 1.0, _fit())
    return out[()] if out.ndim == 0 else out


def cep_from_covariance(P: ArrayLike) -> Any:
    """Exact CEP from 2x2 horizontal covariances (..., 2, 2)."""
    M = np.asarray(P, dtype=float)
    if M.shape[-2:] != (2, 2):
        raise LinerrError(f"cep_from_covariance: P must have shape (..., 2, 2); got {M.shape}")
    a, b, c = M[..., 0, 0], M[..., 1, 1], 0.5 * (M[..., 0, 1] + M[..., 1, 0])
    mean = 0.5 * (a + b)
    rad = np.sqrt(np.maximum(0.25 * (a - b) ** 2 + c**2, 0.0))
    return cep(np.maximum(mean + rad, 0.0), np.maximum(mean - rad, 0.0))


def cep_circular_approx(l1: ArrayLike, l2: ArrayLike) -> Any:
    """The usual approximation ``CEP ~ 0.5887 (sigma_1 + sigma_2)``.

    Parameters
    ----------
    l1, l2 : array_like
        Principal variances.

    Returns
    -------
    ndarray or float
    """
    out = 0.5887 * (np.sqrt(np.asarray(l1, dtype=float)) + np.sqrt(np.asarray(l2, dtype=float)))
    return out[()] if np.ndim(out) == 0 else out
