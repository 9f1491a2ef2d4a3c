"""The linear error model's treatment of structural bending.

First order: the bending increments that are linear in the modal coordinates
(:attr:`SensorIncrements.dtheta_first`, ``dv_first``) are known additive increment errors, so
they enter the linear model's input channel as six extra deterministic sources
``structure.gyro.{x,y,z}`` and ``structure.accel.{x,y,z}`` with unit weight.

Second order: the products of two vibration quantities. The kinematic products inside the
sensed increments (``dtheta_second``, ``dv_second``: the slope turning the rigid rate and force
beyond first order, ``beta x beta_dot / 2``) are the second-order part of the instrument frame's
own rotation ``exp(beta)``; the navigator integrates them consistently (its attitude follows the
instrument frame), whereas the first-order attitude kinematics of the linear model cannot absorb
them, so adding them as inputs would create error that is not there (measured: 0.3 ft/s of
spurious east velocity on the thesis mission). The second-order input is therefore the
rectification by the navigation algorithm (:func:`rectification_increments`). Within one
sensor interval the true rotation vector is ``dtheta + 1/2 int(theta x omega)`` (coning) and the
true body-referenced velocity increment is ``dv + 1/2 dtheta x dv + 1/2 int(theta x f + v x
omega)`` (sculling), with ``theta(t)`` and ``v(t)`` integrated from the start of the interval.
The thesis mechanization applies ``(1/12) dtheta_(k-1) x dtheta_k`` and the staggered
half-rotation ``1/2 dtheta x dv``; what it does not apply is an increment error it makes, and
the vibration part of that error (sensed minus rigid) is the added input.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from linerr._native import kernel
from linerr.errors import LinerrError
from linerr.structure.response import (
    ModalResponse,
    SensorIncrements,
    _simpson_weights,
    sensed_rates,
)

__all__ = [
    "RECTIFICATION_ALGORITHMS",
    "STRUCTURE_SOURCES",
    "rectification_increments",
    "structural_inputs",
    "structural_linear_response",
]

FloatArray = NDArray[np.float64]

RECTIFICATION_ALGORITHMS: tuple[str, ...] = ("thesis", "thesis-literal", "exact")
"""Algorithms whose coning/sculling compensation :func:`rectification_increments` models."""

STRUCTURE_SOURCES: tuple[str, ...] = tuple(
    f"structure.{s}.{a}" for s in ("gyro", "accel") for a in "xyz"
)
"""Names of the six structural input sources of the linear model."""


def _algorithm_error(
    w: FloatArray, f: FloatArray, m: int, h: float, algorithm: str
) -> tuple[FloatArray, FloatArray]:
    n = (w.shape[0] - 1) // m
    if algorithm == "exact":
        return np.zeros((n, 3)), np.zeros((n, 3))
    # theta and v from the start of each interval (trapezoidal, on its fine nodes), the coning
    # and sculling integrals and the interval's rate integral (Simpson), in one compiled pass
    coning, scul, dth = (np.empty((n, 3)) for _ in range(3))
    kernel("interval_rectification")(
        np.ascontiguousarray(w, dtype=float),
        np.ascontiguousarray(f, dtype=float),
        _simpson_weights(m, h),
        h,
        coning,
        scul,
        dth,
    )
    applied = np.zeros((n, 3))
    if algorithm == "thesis":
        applied[1:] = np.cross(dth[:-1], dth[1:]) / 12.0
    return applied - coning, -scul


def rectification_increments(
    response: ModalResponse,
    station: float,
    *,
    coupling: str = "kinematic",
    lever_arm: bool = True,
    algorithm: str = "thesis",
) -> tuple[FloatArray, FloatArray]:
    """Increment errors the navigation algorithm makes on the vibration (coning, sculling).

    Parameters
    ----------
    response : ModalResponse
    station : float
        m aft of the nose.
    coupling : {"kinematic", "additive"}
    lever_arm : bool
    algorithm : {"thesis", "thesis-literal", "exact"}
        The mechanization's compensation (``exact``: none missing, zero input).

    Returns
    -------
    dtheta, dv : ndarray, shape (N, 3)
        Equivalent gyro (rad) and accelerometer (m/s) increment errors, bent minus rigid.
    """
    if algorithm not in RECTIFICATION_ALGORITHMS:
        raise LinerrError(
            f"algorithm = {algorithm!r} is not allowed; use one of {RECTIFICATION_ALGORITHMS}"
        )
    m = response.substeps
    h = 1.0 / (response.sensor_rate * m)
    w_s, f_s = sensed_rates(response, station, coupling=coupling, lever_arm=lever_arm)
    e_th, e_v = _algorithm_error(w_s, f_s, m, h, algorithm)
    r_th, r_v = _algorithm_error(
        np.asarray(response.omega_b), np.asarray(response.f_b), m, h, algorithm
    )
    return e_th - r_th, e_v - r_v


def structural_inputs(
    dtheta: FloatArray, dv: FloatArray, dt: float, *, base: Any = None, prefix: str = "structure"
) -> Any:
    """Known increment errors as linear-model sources (``linerr.sensors.ErrorInputs``).

    Parameters
    ----------
    dtheta, dv : ndarray, shape (N, 3)
        Gyro (rad) and accelerometer (m/s) increment errors.
    dt : float
        Sensor interval, s.
    base : ErrorInputs, optional
        A sensor set's inputs to append the structural sources to.
    prefix : str
        Source-name prefix (default ``"structure"``: ``structure.gyro.x``, ...).

    Returns
    -------
    ErrorInputs
        Six constant sources of tolerance 1 and sign +1 whose per-unit effect is the increment
        error: weight 1 reproduces it.
    """
    from linerr.sensors import ErrorInputs

    dth = np.asarray(dtheta, dtype=float)
    dvv = np.asarray(dv, dtype=float)
    if dth.shape != dvv.shape or dth.ndim != 2 or dth.shape[1] != 3:
        raise LinerrError(f"dtheta {dth.shape} and dv {dvv.shape} must both be (N, 3)")
    names = tuple(f"{prefix}.{s}.{a}" for s in ("gyro", "accel") for a in "xyz")
    per_unit = np.concatenate([dth.T, dvv.T], axis=0)
    sensor = ("gyro",) * 3 + ("accel",) * 3
    axis = np.array([0, 1, 2, 0, 1, 2], dtype=np.intp)
    tol = np.ones(6)
    sign = np.ones(6)

    def ro(a: Any) -> Any:
        arr = np.array(a)
        arr.setflags(write=False)
        return arr

    if base is None:
        return ErrorInputs(
            dt=float(dt),
            names=names,
            sensor=sensor,
            axis=ro(axis),
            per_unit=ro(per_unit),
            tolerance=ro(tol),
            sign=ro(sign),
            noise_names=(),
            noise_sensor=(),
            noise_axis=ro(np.zeros(0, dtype=np.intp)),
            noise_variance=ro(np.zeros(0)),
            quantization_names=(),
            quantization_sensor=(),
            quantization_axis=ro(np.zeros(0, dtype=np.intp)),
            quantization_weight=ro(np.zeros(0)),
            limit_exceeded={},
        )
    if abs(float(base.dt) - float(dt)) > 1e-12 * float(dt):
        raise LinerrError(f"base inputs at dt = {base.dt!r} s, structural at {dt!r} s")
    n = min(base.n_samples, per_unit.shape[1])
    return ErrorInputs(
        dt=float(dt),
        names=(*base.names, *names),
        sensor=(*base.sensor, *sensor),
        axis=ro(np.concatenate([base.axis, axis])),
        per_unit=ro(np.concatenate([base.per_unit[:, :n], per_unit[:, :n]], axis=0)),
        tolerance=ro(np.concatenate([base.tolerance, tol])),
        sign=ro(np.concatenate([base.sign, sign])),
        noise_names=base.noise_names,
        noise_sensor=base.noise_sensor,
        noise_axis=base.noise_axis,
        noise_variance=base.noise_variance,
        quantization_names=base.quantization_names,
        quantization_sensor=base.quantization_sensor,
        quantization_axis=base.quantization_axis,
        quantization_weight=base.quantization_weight,
        limit_exceeded=base.limit_exceeded,
        markov_names=base.markov_names,
        markov_sensor=base.markov_sensor,
        markov_axis=base.markov_axis,
        markov_sigma=base.markov_sigma,
        markov_time=base.markov_time,
        quantization_pulses=base.quantization_pulses,
    )


def structural_linear_response(
    trajectory: Any,
    increments: SensorIncrements,
    *,
    response: ModalResponse | None = None,
    treatments: tuple[str, ...] = ("first", "second"),
    algorithm: str = "thesis",
    lever_arm: bool = True,
    model: Any = None,
    output_rate: float = 1.0,
    vertical: Any = None,
) -> dict[str, dict[str, FloatArray]]:
    """Linear-model prediction of the structural-mode navigation error.

    Parameters
    ----------
    trajectory : Trajectory
    increments : SensorIncrements
        From :func:`linerr.structure.sensor_increments` at the station of interest.
    response : ModalResponse, optional
        Needed for the ``"second"`` treatment (algorithm rectification).
    treatments : tuple of str
        ``"first"``: first-order bending inputs; ``"second"``: plus the algorithm's
        coning/sculling rectification of the vibration (:func:`rectification_increments`).
    algorithm : str
        The mechanization whose rectification is modelled (see :func:`rectification_increments`).
    lever_arm : bool
        As used for ``increments`` (needed to recompute the sensed rates).
    model : ErrorModel, optional
        A prebuilt ``linerr.errormodel.build_error_model(trajectory, ...)`` (reused in sweeps).
    output_rate : float
        Hz, when the model is built here.
    vertical : VerticalChannel, optional
        When the model is built here.

    Returns
    -------
    dict
        Treatment -> output name -> history (SI), on the model's output times (key ``"time"``
        in each).
    """
    from linerr.errormodel import build_error_model
    from linerr.propagate import propagate

    bad = [t for t in treatments if t not in ("first", "second")]
    if bad:
        raise LinerrError(f"treatments {bad} are not known; use 'first' and/or 'second'")
    mdl = (
        build_error_model(trajectory, output_rate=output_rate, vertical=vertical)
        if model is None
        else model
    )
    dt = 1.0 / float(trajectory.sensor_rate)
    out: dict[str, dict[str, FloatArray]] = {}
    for t in treatments:
        dth = np.array(increments.dtheta_first)
        dv = np.array(increments.dv_first)
        if t == "second":
            if response is None:
                raise LinerrError("the 'second' treatment needs response= (the ModalResponse)")
            rth, rv = rectification_increments(
                response,
                increments.station,
                coupling=increments.coupling,
                lever_arm=lever_arm,
                algorithm=algorithm,
            )
            dth = dth + rth
            dv = dv + rv
        inputs = structural_inputs(dth, dv, dt)
        resp = propagate(mdl, inputs)
        hist = resp.combine(list(STRUCTURE_SOURCES))
        hist["time"] = np.asarray(resp.time)
        out[t] = hist
    return out
