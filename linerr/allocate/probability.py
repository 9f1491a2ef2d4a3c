"""What "meets the limit" means in the statistical method: probabilities of zero-mean Gaussians.

Every term is a zero-mean random variable, so the error at each time is a zero-mean Gaussian with
a covariance linear in the squared tolerance ratios ``v = x**2``. Two readings of a limit ``L``:

- one axis (``v_north``, ``v_east``), probability ``p``: ``P(|e| <= L) >= p`` exactly when
  ``L >= z(p) sigma`` with ``z(p) = Phi^-1((1 + p) / 2)`` (:func:`axis_factor`); linear in ``v``
  after squaring.
- horizontal radial error, probability ``p`` (0.5: CEP): ``P(||e|| <= L) >= p``. The exact set of
  covariances meeting it is not convex in ``v``; a convex sufficient condition is on the trace,
  ``L >= kappa(p) sqrt(trace P)``, where ``kappa(p)`` is the largest ratio of the radius holding
  probability ``p`` to ``sqrt(trace P)`` over every ellipticity (:func:`radial_factor`). It is
  exact at the ellipticity attaining that maximum (circular for ``p <= ~0.7``, a line for high
  ``p``) and conservative otherwise; the exact probability at the answer is reported beside it
  (:func:`radial_probability`).
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np
from numpy.typing import ArrayLike, NDArray

from linerr.errors import LinerrError

__all__ = [
    "DEFAULT_POSITION_PROBABILITY",
    "DEFAULT_VELOCITY_PROBABILITY",
    "axis_factor",
    "axis_probability",
    "radial_factor",
    "radial_probability",
]

Array = NDArray[np.float64]

DEFAULT_POSITION_PROBABILITY = 0.5
"""Horizontal limits are read as CEP: "1 nmi/hr" is a 1 nmi/hr CEP rate."""

DEFAULT_VELOCITY_PROBABILITY = math.erf(1.0 / math.sqrt(2.0))
"""Velocity limits are read as one-sigma (rms) per axis: ``P(|e| <= L) = 0.6827`` (the same
float as ``scipy.special.erf`` gives; scipy.special is imported only where a factor is computed,
not to read the options)."""


def _check(p: float, name: str) -> float:
    if isinstance(p, bool) or not isinstance(p, int | float) or not (0.0 < p < 1.0):
        raise LinerrError(f"{name}: a probability must be in (0, 1), got {p!r}")
    return float(p)


def axis_factor(p: float) -> float:
    """``z`` with ``P(|e| <= z sigma) = p`` for a zero-mean Gaussian scalar (dimensionless)."""
    from scipy.special import ndtri

    return float(ndtri(0.5 * (1.0 + _check(p, "velocity probability"))))


def axis_probability(limit: ArrayLike, sigma: ArrayLike) -> Array:
    """``P(|e| <= limit)`` for zero-mean Gaussian ``e`` with standard deviation ``sigma``."""
    from scipy.special import erf

    lim = np.asarray(limit, dtype=np.float64)
    sig = np.asarray(sigma, dtype=np.float64)
    with np.errstate(divide="ignore"):
        out = np.where(sig > 0.0, erf(lim / (math.sqrt(2.0) * np.maximum(sig, 1e-300))), 1.0)
    return np.asarray(out, dtype=np.float64)


def _radius_over_root_trace(p: float, ratio: Array) -> Array:
    """Radius holding probability ``p`` / sqrt(trace), principal variances ``1, ratio``.

    Vectorised bisection on ``ratio`` (80 halvings of [0, 8]: far below 1e-15 relative).
    """
    from linerr.propagate.cep import probability_within

    lo = np.zeros(ratio.shape)
    hi = np.full(ratio.shape, 8.0)  # P(||e|| <= 8 sqrt(l1)) > 1 - 1e-14 for any ratio
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        below = probability_within(mid, 1.0, ratio) < p
        lo = np.where(below, mid, lo)
        hi = np.where(below, hi, mid)
    return np.asarray(hi / np.sqrt(1.0 + ratio), dtype=np.float64)


@lru_cache(maxsize=32)
def radial_factor(p: float) -> float:
    """``kappa(p)``: ``L >= kappa sqrt(trace P)`` guarantees ``P(||e|| <= L) >= p``.

    The maximum over ellipticity (ratio of principal variances in [0, 1]) of the radius holding
    probability ``p``, over ``sqrt(trace P)``: a grid of 41 ratios, then a grid of 41 across the
    best cell's neighbours, raised by 1e-9 relative so the bound stays a bound.

    Parameters
    ----------
    p : float
        Probability, 0 < p < 1 (0.5: CEP, kappa = sqrt(ln 2) = 0.8326).

    Returns
    -------
    float
    """
    p = _check(p, "position probability")
    grid = np.linspace(0.0, 1.0, 41)
    vals = _radius_over_root_trace(p, grid)
    i = int(np.argmax(vals))
    fine = np.linspace(grid[max(i - 1, 0)], grid[min(i + 1, grid.size - 1)], 41)
    best = max(float(vals[i]), float(_radius_over_root_trace(p, fine).max()))
    return best * (1.0 + 1e-9)


def radial_probability(
    limit: ArrayLike, p_nn: ArrayLike, p_ee: ArrayLike, p_ne: ArrayLike
) -> Array:
    """Exact ``P(||e|| <= limit)`` of a zero-mean 2-D Gaussian from its covariance entries.

    Parameters
    ----------
    limit : array_like
        Radius, m.
    p_nn, p_ee, p_ne : array_like
        North and east variances and their covariance, m^2 (broadcast together).

    Returns
    -------
    ndarray
    """
    from linerr.propagate.cep import probability_within

    a = np.asarray(p_nn, dtype=np.float64)
    b = np.asarray(p_ee, dtype=np.float64)
    c = np.asarray(p_ne, dtype=np.float64)
    mid = 0.5 * (a + b)
    rad = np.sqrt(0.25 * (a - b) ** 2 + c * c)
    l1 = np.maximum(mid + rad, 1e-300)
    l2 = np.maximum(mid - rad, 0.0)
    return np.asarray(probability_within(limit, l1, l2), dtype=np.float64)
