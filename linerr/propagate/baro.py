"""Responses of the error state to the baro reference-altitude errors (:mod:`linerr.baro`).

The reference error ``dh_ref(t)`` (per unit of each baro coefficient:
:func:`linerr.baro.reference_error_per_unit`) enters the vertical loop as
``x' = F x + B dh_ref`` with ``B`` nonzero in three rows: altitude ``+k1``, the down velocity
error ``-k2`` (``dv_up' = ... + k2 dh_ref``) and the third loop state ``-k3``. Over a step of
length ``T`` with ``dh_ref`` linear between its values ``a`` and ``b`` at the step ends (the
inputs are smooth: constant, altitude, climb rate), the exact discrete input is
``T (phi1 - phi2) B a + T phi2 B b`` with ``phi1 = sum_p A^p / (p+1)!``,
``phi2 = sum_p A^p / (p+2)!``, ``A = F T``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from linerr.baro import BARO_KINDS, BaroErrors, lag_coefficients, reference_error_per_unit
from linerr.errormodel.layout import N_STATES
from linerr.errormodel.model import ErrorModel

__all__ = ["BaroInputs", "baro_inputs", "baro_responses", "lagged_rate"]

FloatArray = NDArray[np.float64]

_SERIES = 10  # terms of the phi series; |F T| < 0.1 on a 1-s step, 10 terms are exact in float64
_ALT, _VDOWN, _X3 = 9, 5, 10


@dataclass(frozen=True)
class BaroInputs:
    """The baro sources of one analysis and their reference errors per unit.

    Attributes
    ----------
    names : tuple of str
        Sources that are on (:data:`linerr.baro.BARO_SOURCES` order).
    kinds : tuple of str
        ``"constant"`` (bias, scale factor) or ``"lag"``.
    tolerance, sign : ndarray, shape (n,)
        Tolerance (SI: m, ratio, s) and the sign of the deterministic value.
    per_unit : ndarray, shape (n, K+1)
        Reference-altitude error per unit coefficient at the model's instants, m per SI unit
        (the lag's: ``-L(dh/dt)`` at the nominal lag, :func:`lagged_rate`).
    """

    names: tuple[str, ...]
    kinds: tuple[str, ...]
    tolerance: FloatArray
    sign: FloatArray
    per_unit: FloatArray


def baro_inputs(trajectory: Any, model: ErrorModel, baro: BaroErrors | None) -> BaroInputs | None:
    """The baro sources that are on, with their per-unit reference errors along the model.

    Parameters
    ----------
    trajectory : Trajectory
        The trajectory the model was built on.
    model : ErrorModel
    baro : BaroErrors or None

    Returns
    -------
    BaroInputs or None
        None when no baro term is on.
    """
    if baro is None or not baro.tolerances:
        return None
    bounds = np.arange(model.n_steps + 1) * model.samples_per_step
    alt = np.asarray(trajectory.alt, dtype=float)[bounds]
    climb = -np.asarray(trajectory.vel_n, dtype=float)[:, 2]
    per = reference_error_per_unit(alt, climb[bounds], baro.reference_altitude)
    tol = baro.tolerances
    if "baro.lag.alt" in tol:
        per["baro.lag.alt"] = -lagged_rate(climb, baro.lag, 1.0 / float(trajectory.sensor_rate))[
            bounds
        ]
    names = tuple(tol)
    return BaroInputs(
        names=names,
        kinds=tuple(BARO_KINDS[n] for n in names),
        tolerance=np.array([tol[n] for n in names]),
        sign=np.array([baro.signs[n] for n in names]),
        per_unit=np.array([per[n] for n in names]),
    )


def lagged_rate(rate: FloatArray, tau: float, interval: float) -> FloatArray:
    """``L(dh/dt)``: the altitude rate through the baro's first-order lag, from steady state.

    Parameters
    ----------
    rate : ndarray, shape (n,)
        True altitude rate at uniformly spaced samples, m/s.
    tau : float
        Lag time constant, s (> 0).
    interval : float
        Sample spacing, s.

    Returns
    -------
    ndarray, shape (n,)
        m/s. ``-tau`` times it is the lag's reference-altitude error (:mod:`linerr.baro`); the
        recursion is the simulator's (first-order hold), here at the sensor rate.
    """
    from linerr._native import kernel

    x = np.ascontiguousarray(rate, dtype=float)
    a0, a1, beta = lag_coefficients(float(tau), float(interval))
    return np.asarray(kernel("first_order_hold_lag")(x, a0, a1, beta, float(x[0])))


def _phi12(A: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Batched ``phi1``, ``phi2`` of (K, n, n) matrices."""
    eye = np.broadcast_to(np.eye(A.shape[-1]), A.shape)
    phi1 = np.array(eye)
    phi2 = 0.5 * np.array(eye)
    term = np.array(eye)
    fact1, fact2 = 1.0, 2.0
    for p in range(1, _SERIES):
        term = term @ A
        fact1 *= p + 1
        fact2 *= p + 2
        phi1 += term / fact1
        phi2 += term / fact2
    return phi1, phi2


def baro_responses(model: ErrorModel, inputs: BaroInputs) -> FloatArray:
    """State response to a unit value of each baro source.

    Parameters
    ----------
    model : ErrorModel
    inputs : BaroInputs

    Returns
    -------
    ndarray, shape (K+1, 11, n)
        Error state per unit coefficient (the navigator starts at truth: zero at ``time[0]``).
    """
    vc = model.vertical
    B = np.zeros(N_STATES)
    B[_ALT], B[_VDOWN], B[_X3] = vc.k1, -vc.k2, -vc.k3
    T = model.step
    phi1, phi2 = _phi12(model.F * T)
    Ga = T * np.einsum("kij,j->ki", phi1 - phi2, B)
    Gb = T * np.einsum("kij,j->ki", phi2, B)
    K = model.n_steps
    n = len(inputs.names)
    X = np.zeros((K + 1, N_STATES, n))
    d = inputs.per_unit
    for k in range(K):
        X[k + 1] = model.Phi[k] @ X[k] + np.outer(Ga[k], d[:, k]) + np.outer(Gb[k], d[:, k + 1])
    return X
