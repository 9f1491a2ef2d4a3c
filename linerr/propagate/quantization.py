"""The linear model of quantization with the remainder carried, from a random start.

A quantizer that carries its remainder outputs ``floor(u + s_k) - floor(u)`` pulses in total
after ``k`` samples (``s_k`` the accumulated pre-quantization signal in pulses, ``u`` the initial
remainder), so the error of the *accumulated* output is ``e_k = w (u - frac(u + s_k))``: bounded
by one pulse ``w`` and not accumulated; it is the quantization of the integrated signal, not a
white noise on the rate. A real counter starts at an unknown point of its first pulse: ``u``
uniform on ``[0, 1)`` (the simulator draws it, :meth:`linerr.sensors.Draw.phase`). Then, with
``f = frac(s_k)``, ``e_k / w`` is ``-f`` or ``1 - f`` with probabilities ``1 - f`` and ``f``: zero
mean at every instant, variance ``f (1 - f)`` (``1/6`` on average over ``f``).

**Exact form.** ``e_k = d(s_k) - d(0)`` with the sawtooth ``d(s) = w (1/2 - frac(u + s))``, whose
Fourier series ``d(s) = (w / pi) sum_n sin(2 pi n (u + s)) / n`` has, for ``u`` uniform,
uncorrelated coefficients: ``sin(2 pi n u)`` and ``cos(2 pi n u)`` of variance ``1/2``, none
correlated across ``n``. The navigator's error is linear in the increment errors
``e_k - e_{k-1}``, so its covariance is

    P = sum_n (w^2 / (2 pi^2 n^2)) (x_cn x_cn^T + x_sn x_sn^T)

with ``x_cn``, ``x_sn`` the linear model's responses to the per-unit increment sequences
``cos(2 pi n s_k) - cos(2 pi n s_{k-1})`` and ``sin(...) - sin(...)`` (``s_{-1} = 0``), propagated
like any sensor input (:func:`linerr.propagate.propagate`). The modes ``n <= QUANTIZATION_MODES``
are taken exactly; ``s_k`` is the truth's accumulated increment on the sensor axis in pulses
(:attr:`linerr.sensors.ErrorInputs.quantization_pulses`; the other errors shift it by a few pulses
over a flight, a phase the statistics do not depend on). This carries every effect: the offset
``c = w (u - 1/2)`` the slow dynamics see once the axis moves (a tilt driving a Schuler
oscillation, tens of metres on the thesis mission), the coherent error of an axis that is turned
while it does not move (a bank and back, a heading change), and the bounded error at the current
instant.

**The tail** ``n > QUANTIZATION_MODES`` (a fraction ``1 - (6 / pi^2) sum_{n <= N} 1/n^2`` of the
variance, 7.6 % for N = 8) continues the spectrum: the modes taken are scaled by
``1 / (1 - tail)``, exact in both limits (an axis that moves many pulses, where every mode's
share is its ``1/n^2`` weight, and an axis that stands still, where every mode is zero).

**Without the truth's pulses** the covariance uses the approximate split ``e_k = c + d_k``,
by summation by parts ``sum_k M_k (e_k - e_{k-1}) = M_1 c + M_K d_K - sum_k dM_k d_k``
(``M_k`` the per-sample rotation of the input into c, ``dM_k = M_{k+1} - M_k``): ``c`` a random
constant of variance ``w^2 / 12`` (an initial attitude error ``psi(0) = -C_c_b(0) e_i c`` for a
gyro, a velocity error ``C_c_b(0) e_i c`` for an accelerometer), ``d_K`` an instantaneous error of
variance ``w^2 / 12`` along the current sensor axis, and the last sum a white noise of per-sample
variance ``w^2 / 12`` through ``dM_k`` (right for an axis that moves many pulses a sample while
it turns; wrong for one turned while it stands still, which the modes get right).

A start at ``u = 0`` makes ``c = -w/2`` in every run: the -1/2 pulse mean offset of the thesis's
quantizer read literally, whose deterministic response is :func:`quantization_offset` at
``-w/2``.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from linerr._native import kernel, readonly_contiguous
from linerr.errormodel.layout import N_STATES
from linerr.errormodel.model import ErrorModel
from linerr.errors import LinerrError
from linerr.propagate.responses import state_responses

__all__ = [
    "OFFSET_VARIANCE",
    "QUANTIZATION_MODES",
    "quantization_covariance",
    "quantization_covariance_arrays",
    "quantization_covariances",
    "quantization_offset",
    "quantization_response",
    "tail_fraction",
]

FloatArray = NDArray[np.float64]

OFFSET_VARIANCE = 1.0 / 12.0
"""Variance of the random-start offset ``u - 1/2`` (pulse^2), ``u`` uniform on ``[0, 1)``."""

QUANTIZATION_MODES = 8
"""Fourier modes of the quantization sawtooth taken exactly (two response columns each)."""


def tail_fraction(n_modes: int) -> float:
    """Fraction of the sawtooth's variance in the modes above ``n_modes``:
    ``1 - (6 / pi^2) sum_{n <= n_modes} 1 / n^2``."""
    n = np.arange(1, int(n_modes) + 1, dtype=float)
    return float(max(1.0 - 6.0 / np.pi**2 * np.sum(1.0 / n**2), 0.0))


def quantization_offset(
    model: ErrorModel, sensors: Sequence[str], axes: Sequence[int]
) -> tuple[FloatArray, FloatArray]:
    """State and output responses to a unit quantization offset on each given sensor axis.

    Parameters
    ----------
    model : ErrorModel
    sensors : sequence of str
        ``"gyro"`` or ``"accel"`` per offset.
    axes : sequence of int
        Body axis (0, 1, 2) per offset.

    Returns
    -------
    X : ndarray, shape (K+1, 11, n)
        Error state per unit offset (rad for a gyro, m/s for an accelerometer).
    Y : ndarray, shape (K+1, 14, n)
        :data:`linerr.errormodel.LINEAR_OUTPUTS` per unit offset.
    """
    n = len(sensors)
    X0 = np.zeros((N_STATES, n))
    for j, (sensor, axis) in enumerate(zip(sensors, axes, strict=True)):
        r0, sign = (0, -1.0) if sensor == "gyro" else (3, 1.0)
        X0[r0 : r0 + 3, j] = sign * model.C_c_b[0, :, int(axis)]
    K = model.n_steps
    zeros = np.zeros((K, model.G0.shape[2], n))
    return state_responses(model, zeros, zeros, X0)


def _approximate(
    model: ErrorModel, sensor: str, axis: int, w2: float, i_n: int, i_e: int
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The ``c + d_k`` split at variance ``w2`` per part (module docstring): offset, white
    rotation-coupled part and instantaneous part."""
    gyro = sensor == "gyro"
    M = model.Mg if gyro else model.Ma
    dM = np.zeros_like(M)
    dM[:-1] = M[1:] - M[:-1]
    var = np.zeros(3)
    var[int(axis)] = w2
    K = model.n_steps
    Q0 = np.zeros((K, 3, 3))
    Q1 = np.zeros((K, 3, 3))
    Q2 = np.zeros((K, 3, 3))
    kernel("covariance_moments")(
        dM, var, model.samples_per_step, 1.0 / model.sensor_rate, Q0, Q1, Q2
    )
    r0 = 0 if gyro else 3
    K1, n_out = K + 1, model.H.shape[1]
    P, v, c = np.empty((K1, N_STATES, N_STATES)), np.empty((K1, n_out)), np.empty(K1)
    kernel("propagate_covariance")(model.Phi, model.F, model.H, Q0, Q1, Q2, r0, i_n, i_e, P, v, c)
    X, Y = quantization_offset(model, [sensor], [axis])
    x, y = X[:, :, 0], Y[:, :, 0]
    col = model.C_c_b[:, :, int(axis)]
    u = np.einsum("koj,kj->ko", model.H[:, :, r0 : r0 + 3], col)
    P = P + w2 * np.einsum("ki,kj->kij", x, x)
    P[:, r0 : r0 + 3, r0 : r0 + 3] += w2 * np.einsum("ki,kj->kij", col, col)
    var_out = v + w2 * (y**2 + u**2)
    cross = c + w2 * (y[:, i_n] * y[:, i_e] + u[:, i_n] * u[:, i_e])
    return P, var_out, cross


def _responses(
    model: ErrorModel,
    sensor: str | Sequence[str],
    axis: Any,
    rows: FloatArray,
    X0: FloatArray | None = None,
) -> tuple[FloatArray, FloatArray]:
    """Responses (K+1, 11, R) and (K+1, 14, R) to per-sample increment-error rows (R, N), each
    on its sensor axis (one for all, or one per row), integrated as the sensor inputs of
    :func:`linerr.propagate.propagate`, from initial states ``X0`` (11, R) (default zero)."""
    R = rows.shape[0]
    K = model.n_steps
    sensors = [sensor] * R if isinstance(sensor, str) else list(sensor)
    axes = np.broadcast_to(np.asarray(axis, dtype=np.intp), (R,))
    m0 = np.zeros((K, 6, R))
    m1 = np.zeros((K, 6, R))
    kernel("input_moments")(
        model.Mg,
        model.Ma,
        model.dv_c,
        model.f_mean_c,
        readonly_contiguous(rows),
        readonly_contiguous(axes, np.intp),
        np.array([x == "gyro" for x in sensors], dtype=np.bool_),
        np.arange(R, dtype=np.intp),
        model.samples_per_step,
        1.0 / model.sensor_rate,
        m0,
        m1,
    )
    start = np.zeros((N_STATES, R)) if X0 is None else np.ascontiguousarray(X0, dtype=float)
    return state_responses(model, m0, m1, start)


def quantization_response(
    model: ErrorModel, sensor: str, axis: int, weight: float, pulses: FloatArray, phase: float
) -> tuple[FloatArray, FloatArray]:
    """Deterministic response to one quantizer started at a given phase.

    Given the start ``u`` the error sequence is known, ``e_k = w (floor(u + s_k) - s_k)``
    (``floor(u) = 0``), and the navigator's error is the linear response to its increments: what
    the simulator gives for that start (the check of the linear branch; the covariance is its
    spread over ``u``).

    Parameters
    ----------
    model : ErrorModel
    sensor : str
        ``"gyro"`` or ``"accel"``.
    axis : int
        Body axis.
    weight : float
        Pulse weight, rad or m/s.
    pulses : ndarray, shape (N,)
        Accumulated true signal on the axis in pulses
        (:attr:`linerr.sensors.ErrorInputs.quantization_pulses`).
    phase : float
        Initial remainder ``u`` in ``[0, 1)`` (:meth:`linerr.sensors.Draw.phase`).

    Returns
    -------
    X : ndarray, shape (K+1, 11)
    Y : ndarray, shape (K+1, 14)
        Error state and :data:`linerr.errormodel.LINEAR_OUTPUTS`, SI.
    """
    s = np.asarray(pulses, dtype=float)[: model.n_samples]
    e = float(weight) * (np.floor(float(phase) + s) - s)
    rows = np.diff(np.concatenate([[0.0], e]))[None, :]
    X, Y = _responses(model, sensor, axis, rows)
    return X[:, :, 0], Y[:, :, 0]


def quantization_covariances(
    model: ErrorModel,
    sensors: Sequence[str],
    axes: Sequence[int],
    weights: Sequence[float],
    i_n: int,
    i_e: int,
    pulses: Sequence[FloatArray] | None = None,
    n_modes: int = QUANTIZATION_MODES,
    initial: Sequence[FloatArray | None] | None = None,
) -> list[tuple[FloatArray, FloatArray, FloatArray]]:
    """Covariance of each quantization source with a random start (module docstring): the
    sources of :func:`quantization_covariance_arrays` one by one.

    Returns
    -------
    list of (P, var, cross)
        Per source: state covariance (K+1, 11, 11), SI^2; output variances (K+1, 14); north-east
        position covariance (K+1,), m^2.
    """
    P, var, cross = quantization_covariance_arrays(
        model, sensors, axes, weights, i_n, i_e, pulses, n_modes, initial
    )
    return [(P[i], var[i], cross[i]) for i in range(len(sensors))]


def quantization_covariance_arrays(
    model: ErrorModel,
    sensors: Sequence[str],
    axes: Sequence[int],
    weights: Sequence[float],
    i_n: int,
    i_e: int,
    pulses: Sequence[FloatArray] | None = None,
    n_modes: int = QUANTIZATION_MODES,
    initial: Sequence[FloatArray | None] | None = None,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Covariance of every quantization source with a random start (module docstring), stacked.

    Parameters
    ----------
    model : ErrorModel
    sensors : sequence of str
        ``"gyro"`` or ``"accel"`` per source.
    axes : sequence of int
        Body axis (0, 1, 2) per source.
    weights : sequence of float
        Pulse weight ``w`` per source, rad (gyro) or m/s (accelerometer).
    i_n, i_e : int
        Rows of the north and east position outputs.
    pulses : sequence of ndarray (N,), optional
        Accumulated pre-quantization signal on each source's axis after each sample, pulses
        (:attr:`linerr.sensors.ErrorInputs.quantization_pulses`); without them every source is
        carried by the approximate split.
    n_modes : int
        Fourier modes taken exactly when ``pulses`` are given (all sources in one propagation).
    initial : sequence of (ndarray (11, 2 n_modes) or None), optional
        Per source, the initial error state per unit coefficient of each mode (cosine modes, then
        sine): the alignment's share of the quantizer
        (:func:`linerr.propagate.alignment.quantization_initial_states`). Needs ``pulses``.

    Returns
    -------
    P : ndarray, shape (n_src, K+1, 11, 11)
        State covariance of each source, SI^2.
    var : ndarray, shape (n_src, K+1, 14)
        Output variances.
    cross : ndarray, shape (n_src, K+1)
        North-east position covariance, m^2.
    """
    n_src = len(sensors)
    if initial is not None and any(x is not None for x in initial) and pulses is None:
        raise LinerrError(
            "quantization_covariances: initial= (an alignment's share of the quantizer) needs "
            "pulses= (the flight's modes)"
        )
    if n_src == 0:
        K1 = model.n_steps + 1
        n_out = model.H.shape[1]
        return np.zeros((0, K1, N_STATES, N_STATES)), np.zeros((0, K1, n_out)), np.zeros((0, K1))
    if pulses is None or n_modes < 1:
        parts = [
            _approximate(model, sensors[i], axes[i], weights[i] ** 2 * OFFSET_VARIANCE, i_n, i_e)
            for i in range(n_src)
        ]
        P, var, cross = (np.stack(a) for a in zip(*parts, strict=True))
        return P, var, cross
    N = model.n_samples
    nm = int(n_modes)
    per = 2 * nm
    X0 = np.zeros((N_STATES, n_src * per))
    for i, x0 in enumerate(initial or ()):
        if x0 is not None:
            x0 = np.asarray(x0, dtype=float)
            if x0.shape != (N_STATES, per):
                raise LinerrError(
                    f"quantization_covariances: initial[{i}] has shape {x0.shape}; need "
                    f"({N_STATES}, {per})"
                )
            X0[:, i * per : (i + 1) * per] = x0
    n = np.arange(1, nm + 1, dtype=float)
    # the modes above n_modes: the spectrum continued (each mode's share is its 1/n^2 weight in
    # both limits, an axis that moves many pulses and one that is turned while it stands still)
    q = np.tile(1.0 / (2.0 * np.pi**2 * n**2), 2) / (1.0 - tail_fraction(nm))
    weight = np.array([float(w) ** 2 * q for w in weights])
    K1, n_out = model.n_steps + 1, model.H.shape[1]
    P = np.empty((n_src, K1, N_STATES, N_STATES))
    var = np.empty((n_src, K1, n_out))
    cross = np.empty((n_src, K1))
    kernel("mode_covariances")(
        model.Mg,
        model.Ma,
        model.dv_c,
        model.f_mean_c,
        model.Phi,
        model.G0,
        model.G1,
        model.H,
        readonly_contiguous(np.stack([np.asarray(p, dtype=float)[:N] for p in pulses])),
        readonly_contiguous(np.asarray(axes), np.intp),
        np.array([x == "gyro" for x in sensors], dtype=np.bool_),
        readonly_contiguous(weight),
        readonly_contiguous(X0),
        model.samples_per_step,
        1.0 / model.sensor_rate,
        int(i_n),
        int(i_e),
        P,
        var,
        cross,
    )
    return P, var, cross


def quantization_covariance(
    model: ErrorModel,
    sensor: str,
    axis: int,
    weight: float,
    i_n: int,
    i_e: int,
    pulses: FloatArray | None = None,
    n_modes: int = QUANTIZATION_MODES,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Covariance of one quantization source: :func:`quantization_covariances` for one.

    Returns
    -------
    P : ndarray, shape (K+1, 11, 11)
        State covariance, SI^2.
    var : ndarray, shape (K+1, 14)
        Output variances.
    cross : ndarray, shape (K+1,)
        North-east position covariance, m^2.
    """
    return quantization_covariances(
        model,
        [sensor],
        [axis],
        [weight],
        i_n,
        i_e,
        None if pulses is None else [pulses],
        n_modes,
    )[0]
