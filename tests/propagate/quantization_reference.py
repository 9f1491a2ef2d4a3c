"""The quantizers' mode covariance in array form (numpy passes): the reference the fused kernel
:func:`linerr.propagate._quantization_kernel.mode_covariances` is tested against.

It is the composition the library used before the kernel: every mode's per-sample increments
as rows (``cos(2 pi n s_k) - cos(2 pi n s_{k-1})``, then the sines), their responses as sensor
inputs (``linerr.propagate.quantization._responses``: the generic input moments and response
propagation, which the deterministic quantizer response still uses), and the weighted sums of
the responses' outer products by matrix products.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from linerr.propagate.quantization import _responses, tail_fraction

FloatArray = NDArray[np.float64]


def mode_rows(pulses: Sequence[FloatArray], N: int, n_modes: int) -> FloatArray:
    """Per-sample increments (2 n_modes per source, N) of ``cos(2 pi n s_k)`` then
    ``sin(2 pi n s_k)`` (``s_{-1} = 0``), one block of rows per source, from numpy's cos and sin
    of the reduced phase and the angle-addition recurrence."""
    rows = np.empty((2 * n_modes * len(pulses), N))
    for i, p in enumerate(pulses):
        s = np.asarray(p, dtype=float)[:N]
        theta = 2.0 * np.pi * (s - np.floor(s))
        c1, s1 = np.cos(theta), np.sin(theta)
        c, sn = c1.copy(), s1.copy()
        block = rows[2 * n_modes * i : 2 * n_modes * (i + 1)]
        for k in range(n_modes):
            if k:
                c, sn = c * c1 - sn * s1, sn * c1 + c * s1
            block[k] = np.diff(c, prepend=1.0)
            block[n_modes + k] = np.diff(sn, prepend=0.0)
    return rows


def mode_covariances(
    model: Any,
    sensors: Sequence[str],
    axes: Sequence[int],
    weights: Sequence[float],
    i_n: int,
    i_e: int,
    pulses: Sequence[FloatArray],
    n_modes: int,
    X0: FloatArray,
) -> list[tuple[FloatArray, FloatArray, FloatArray]]:
    """Per source ``(P, var, cross)`` as :func:`linerr.propagate.quantization_covariances`
    returns them, ``X0`` (11, n_src 2 n_modes) the initial states of the mode columns."""
    per = 2 * n_modes
    n_src = len(sensors)
    rows = mode_rows(pulses, model.n_samples, n_modes)
    X, Y = _responses(
        model, [s for s in sensors for _ in range(per)], np.repeat(np.asarray(axes), per), rows, X0
    )
    n = np.arange(1, n_modes + 1, dtype=float)
    q = np.tile(1.0 / (2.0 * np.pi**2 * n**2), 2) / (1.0 - tail_fraction(n_modes))
    out = []
    for i in range(n_src):
        cols = slice(i * per, (i + 1) * per)
        w2q = float(weights[i]) ** 2 * q
        Xi, Yi = X[:, :, cols], Y[:, :, cols]
        P = np.matmul(Xi * w2q, np.swapaxes(Xi, 1, 2))
        out.append((P, (Yi**2) @ w2q, (Yi[:, i_n, :] * Yi[:, i_e, :]) @ w2q))
    return out
