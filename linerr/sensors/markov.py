"""Exact samples of stationary first-order Gauss-Markov sequences (the simulator's side).

A first-order Gauss-Markov process ``b' = -b / tau + w`` with white ``w`` of density
``q = 2 sigma^2 / tau`` is stationary with variance ``sigma^2``. Sampled at instants whose
decorrelation increments are ``d_k`` (``dt / tau`` in time; distance over correlation distance for
a process in distance, :mod:`linerr.gravity`), it is exactly the AR(1) sequence

    b_0 = sigma n_0,    b_{k+1} = beta_k b_k + sigma sqrt(1 - beta_k^2) n_{k+1},
    beta_k = exp(-d_k),

with ``n_k`` independent standard normals: every ``b_k`` is N(0, sigma^2) and
``E[b_j b_k] = sigma^2 exp(-(d_j + ... + d_{k-1}))``. ``beta_k = 1`` (no motion of a process in
distance) keeps the value. The linear model's side is :mod:`linerr.propagate.markov`; the two share
no code.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from linerr._native import kernel
from linerr.errors import LinerrError

__all__ = ["markov_samples"]

Array = NDArray[np.float64]


def markov_samples(sigma: ArrayLike, beta: ArrayLike, normals: ArrayLike) -> Array:
    """Stationary first-order Gauss-Markov samples, exact at the sample instants.

    Parameters
    ----------
    sigma : array_like, shape (m,)
        One-sigma value of each of the m processes (any unit; >= 0).
    beta : array_like, shape (N, m)
        ``exp(-d_k)``: correlation from sample k to k + 1 (row N - 1 is not used), in [0, 1].
    normals : array_like, shape (N, m)
        Independent standard normals.

    Returns
    -------
    ndarray, shape (N, m)
        ``b_k`` of each process, in the unit of `sigma`.

    Raises
    ------
    LinerrError
        Mismatched shapes, a negative sigma or a correlation outside [0, 1].
    """
    s = np.ascontiguousarray(sigma, dtype=float)
    b = np.ascontiguousarray(beta, dtype=float)
    z = np.ascontiguousarray(normals, dtype=float)
    if z.ndim != 2 or b.shape != z.shape or s.shape != (z.shape[1],):
        raise LinerrError(
            f"markov_samples: sigma {s.shape}, beta {b.shape} and normals {z.shape} must be "
            f"(m,), (N, m) and (N, m)"
        )
    if np.any(s < 0.0) or not np.all(np.isfinite(s)):
        raise LinerrError(f"markov_samples: sigma must be finite and >= 0, got {s.tolist()}")
    if np.any(~(b >= 0.0) | ~(b <= 1.0)):
        raise LinerrError("markov_samples: beta = exp(-d) must lie in [0, 1]")
    if z.shape[0] == 0:
        return np.zeros(z.shape)
    return np.asarray(kernel("markov_ar1")(s, b, z))
