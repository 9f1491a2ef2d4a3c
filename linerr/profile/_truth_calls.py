"""The trajectory's calls of the compiled truth kernel (:mod:`linerr.profile._kernels`, ahead of
time through :mod:`linerr._native`): its three modes and the arrays it ignores in each."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from linerr._native import kernel

__all__ = ["INCREMENTS", "RATES", "SAMPLES", "truth_increments", "truth_rates", "truth_samples"]

Array = NDArray[np.float64]
IntArray = NDArray[np.intp]

RATES = 0  # truth_points modes: body rate and specific force at the given times,
SAMPLES = 1  # the same with velocity, roll, pitch and heading (for sample_fields),
INCREMENTS = 2  # their integrals over the sensor intervals

_NO_BREAKS = np.zeros(0)  # the arguments truth_points ignores outside INCREMENTS (writable
_NO_TABLE = np.zeros((1, 1))  # arrays of the same types as there: one compiled kernel)
_NO_BOUNDS = np.zeros(1)
_NO_OUT = np.zeros((0, 3))


def truth_rates(
    t: Array, ch: Array, nch: IntArray, edges: Array, pos: Array, m: int, earth: Array
) -> tuple[Array, Array]:
    """``omega_ib^b`` (rad/s) and ``f^b`` (m/s^2) at the times ``t`` (any order, writable and
    contiguous), (n, 3) each (views of one (n, 6) array)."""
    res = np.empty((t.shape[0], 6))
    kernel("truth_points")(
        RATES, t, _NO_BREAKS, _NO_TABLE, _NO_TABLE, _NO_BOUNDS, 0, False,
        ch, nch, edges, pos, m, earth, res, _NO_OUT,
    )  # fmt: skip
    return res[:, 0:3], res[:, 3:6]


def truth_samples(
    t: Array,
    ch: Array,
    nch: IntArray,
    edges: Array,
    pos: Array,
    m: int,
    earth: Array,
    leg: Array,
) -> Array:
    """A trajectory's sample fields at ``t`` (writable and contiguous), (n, 20), columns as
    ``sample_fields`` (:mod:`linerr.profile._kernels`)."""
    out = np.empty((t.shape[0], 20))
    kernel("truth_points")(
        SAMPLES, t, _NO_BREAKS, _NO_TABLE, _NO_TABLE, _NO_BOUNDS, 0, False,
        ch, nch, edges, pos, m, earth, out, _NO_OUT,
    )  # fmt: skip
    kernel("sample_fields")(t, out, edges, pos, m, leg)
    return out


def truth_increments(
    t: Array,
    brk: Array,
    xs: Array,
    ws: Array,
    bounds: Array,
    nodes: int,
    adaptive: bool,
    ch: Array,
    nch: IntArray,
    edges: Array,
    pos: Array,
    m: int,
    earth: Array,
) -> tuple[Array, Array]:
    """Gauss-Legendre integrals of ``omega_ib^b`` and ``f^b`` over ``[t[k], t[k+1]]`` (``t``
    increasing, writable and contiguous), split at the breakpoints ``brk``: the
    ``INCREMENTS`` mode of ``truth_points``, which says what ``brk``, ``xs``, ``ws``,
    ``bounds``, ``nodes`` and ``adaptive`` are. Returns two (n - 1, 3) arrays."""
    n_int = max(t.shape[0] - 1, 0)
    dth = np.empty((n_int, 3))
    dv = np.empty((n_int, 3))
    kernel("truth_points")(
        INCREMENTS, t, brk, xs, ws, bounds, nodes, adaptive,
        ch, nch, edges, pos, m, earth, dth, dv,
    )  # fmt: skip
    return dth, dv
