"""Nonlinear corruption of exact IMU increments (Reynolds 1979, eqs. 14-24).

The thesis integrates sampled rates and accelerations (eqs. 14, 20); linerr starts from the exact
increments of the truth trajectory instead, and applies the rest of the chain term by term, in the
thesis's order, to whole ``(N, 3)`` arrays:

gyro (eqs. 20-24, plus the two-degree-of-freedom extras)
    1. ``x = dtheta``                                          (exact increment, rad)
    2. ``x_i += sum_j m_ij dtheta_j``                          misalignment (eq. 21)
    3. ``x = lag(x)``                                          first-order lag (2-DOF gyro)
    4. ``x_i += (b_i + g_i,k + sum_j D_ij a_j + E_ij a_j^2 + K_ij w_j + J_ij wdot_j) dt
       + N_i sqrt(dt) n_k``                                    bias, bias instability, g, g^2,
       rate, angular-acc. drift and random walk (eq. 22)
    5. pulses ``x / w_i``, quantized with the remainder carried (eq. 23)
    6. ``out_i = w_i * pulses (1 + e_i)``                      scale-factor error (eq. 24)

accelerometer (eqs. 14-19)
    0. ``a_i`` clipped to ``+-L_i`` (the +-10 g limiter), ``x = a dt``
    1. ``x_i += sum_j m_ij x_j``                               misalignment (eq. 15)
    2. ``x = lag(x)``                                          first-order lag (eq. 16)
    3. ``x_i += (b_i + g_i,k) dt + N_i sqrt(dt) n_k``          bias (eq. 17), bias
       instability, random walk
    4. ``x_i += (C_ii A_i^2 + sum_j C_ij A_i A_j) dt``, ``A = x / dt``   nonlinearity and
       cross-coupling on the interval-mean specific force of the lagged, biased signal (eq. 18)
    5. pulses, quantization with remainder carry, ``out = w pulses (1 + e_i)`` (eq. 19)

Here ``a = dv / dt`` and ``w = dtheta / dt`` are the interval means of the *true* specific force and
rate (what the gyro's g-sensitive rotor feels), ``wdot`` their central difference
(``numpy.gradient``). Quantization is floor based with the fractional remainder carried to the
next sample, as the thesis describes: ``r += p_k; pulses_k = floor(r); r -= pulses_k`` (``p_k`` the
pre-quantization pulses). ``r`` starts at the draw's phase ``u`` (:meth:`Draw.phase`: uniform on
``[0, 1)`` in a random draw, ``1/2`` otherwise), so the accumulated output is
``floor(u + S_k) - floor(u)`` with ``S_k`` the running sum of the ``p``: its error
``floor(u + S_k) - S_k`` lies in ``(u - 1, u]`` pulse and is not accumulated (the quantization
of the integrated signal, not a white noise on the rate). With ``u = 1/2`` that is rounding
(error in ``[-1/2, 1/2)``, no mean offset); with ``u`` uniform the error is zero-mean over the
draws at every instant. A start at ``u = 0`` (the thesis's reading) leaves a ``-1/2`` pulse mean
error, a tilt that drives a Schuler error (+64 m north on the thesis mission for the gyros). The
carried remainder stays in ``[0, 1)``, so long runs lose no precision.
The bias instability ``g_i,k`` is a stationary first-order Gauss-Markov sequence per axis
(:func:`linerr.sensors.markov.markov_samples`): ``g_0 ~ N(0, sigma^2)``,
``g_{k+1} = beta g_k + sigma sqrt(1 - beta^2) n_k``, ``beta = exp(-dt/tau)``, the exact
discretisation of ``g' = -g/tau + w``, ``E[w w] = 2 sigma^2 / tau``; ``g_k`` is held over
interval k.
Each triad's chain runs as one compiled (numba) pass over the samples.
The lag is the exact response of ``1/(tau s + 1)`` to the interval-mean input held over each
interval, integrated over the interval, starting in steady state:
``z_k = (1 - c) x_k + (c - beta) x_{k-1} + beta z_{k-1}`` with ``beta = exp(-dt/tau)``,
``c = (tau/dt)(1 - beta)``. For ``tau << dt`` (``beta`` negligible) this is exactly
``x_k - (tau/dt)(x_k - x_{k-1})``: linear in ``tau`` up to terms of order ``exp(-dt/tau)``.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from linerr._native import kernel
from linerr.errors import LinerrError
from linerr.scratch import thread_buffer
from linerr.sensors.draw import CENTRED_PHASE, Draw
from linerr.sensors.normals import standard_normals
from linerr.sensors.spec import SensorSet

__all__ = ["corrupt_increments", "markov_sequences"]

Array = NDArray[np.float64]


@dataclass
class _Coefficients:
    """The draw laid out as arrays (rows = output axis, columns = input axis)."""

    g_mis: Array
    g_bias: Array
    g_sf: Array
    g_arw: Array
    g_w: Array
    g_tau: Array
    g_D: Array
    g_E: Array
    g_K: Array
    g_J: Array
    a_mis: Array
    a_bias: Array
    a_sf: Array
    a_vrw: Array
    a_w: Array
    a_tau: Array
    a_nl: Array
    a_cc: Array
    a_limit: Array
    g_gm: Array
    g_gm_tau: Array
    a_gm: Array
    a_gm_tau: Array
    g_q0: Array
    a_q0: Array


_VECTOR_FIELDS = {
    "gyro.bias": "g_bias",
    "gyro.scale_factor": "g_sf",
    "gyro.random_walk": "g_arw",
    "gyro.quantization": "g_w",
    "gyro.lag": "g_tau",
    "accel.bias": "a_bias",
    "accel.scale_factor": "a_sf",
    "accel.random_walk": "a_vrw",
    "accel.quantization": "a_w",
    "accel.lag": "a_tau",
    "accel.nonlinearity": "a_nl",
    "accel.limit": "a_limit",
    "gyro.bias_instability": "g_gm",
    "accel.bias_instability": "a_gm",
}
_MATRIX_FIELDS = {
    "gyro.misalignment": "g_mis",
    "gyro.g_dependent": "g_D",
    "gyro.g2_dependent": "g_E",
    "gyro.rate_dependent": "g_K",
    "gyro.angular_acceleration": "g_J",
    "accel.misalignment": "a_mis",
    "accel.cross_coupling": "a_cc",
}


def compile_draw(sensor_set: SensorSet, draw: Draw) -> _Coefficients:
    """Lay a draw out as coefficient arrays (internal; validates the draw against the set)."""
    if draw.set_name != sensor_set.name:
        raise LinerrError(
            f'draw: made for sensor set "{draw.set_name}", used with "{sensor_set.name}"'
        )
    vec = {f: np.zeros(3) for f in _VECTOR_FIELDS.values()}
    vec["a_limit"] = np.full(3, np.inf)
    vec["g_gm_tau"] = np.ones(3)
    vec["a_gm_tau"] = np.ones(3)
    vec["g_q0"] = np.full(3, CENTRED_PHASE)
    vec["a_q0"] = np.full(3, CENTRED_PHASE)
    for name, phase in draw.phases.items():
        if name not in draw.values or sensor_set.source(name).kind != "quantization":
            raise LinerrError(
                f"draw.phases.{name}: a phase belongs to a quantization source that is on"
            )
        src = sensor_set.source(name)
        vec["g_q0" if src.sensor == "gyro" else "a_q0"][src.axis] = phase
    mat = {f: np.zeros((3, 3)) for f in _MATRIX_FIELDS.values()}
    nonnegative = ("quantization", "lag", "limit", "white_noise", "gauss_markov")
    for name, value in draw.values.items():
        src = sensor_set.source(name)
        if src.prefix in _VECTOR_FIELDS:
            target = _VECTOR_FIELDS[src.prefix]
            if src.kind == "gauss_markov":
                vec[target + "_tau"][src.axis] = src.correlation_time
            if src.kind in nonnegative and value < 0.0:
                raise LinerrError(f"draw.values.{name}: must be >= 0 for a {src.kind}, got {value}")
            if src.kind == "limit" and value == 0.0:
                raise LinerrError(f"draw.values.{name}: a limit must be > 0")
            vec[target][src.axis] = value
        else:
            partner = src.partner
            assert partner is not None
            mat[_MATRIX_FIELDS[src.prefix]][src.axis, partner] = value
    return _Coefficients(**vec, **mat)


def _check_sum(total: float, arr: Array, label: str) -> None:
    """Raise unless every entry of ``arr`` is finite, given the sum of its entries: a finite sum
    has only finite terms (a NaN or inf makes it NaN or inf); only a sum that is not finite (a
    bad value, or an overflow of huge ones) needs the element-wise look."""
    if not math.isfinite(total) and not np.all(np.isfinite(arr)):
        raise LinerrError(f"{label}: contains NaN or infinite values")


def _as_increments(arr: ArrayLike, label: str, finite: bool) -> Array:
    out = np.asarray(arr, dtype=np.float64)
    if out.ndim != 2 or out.shape[1] != 3:
        raise LinerrError(f"{label}: expected an (N, 3) array, got shape {out.shape}")
    if finite:
        _check_sum(float(out.sum()), out, label)
    return out


def check_inputs(
    delta_theta: ArrayLike, delta_v: ArrayLike, dt: float, *, finite: bool = True
) -> tuple[Array, Array]:
    """Validate increment arrays and dt (internal, shared with :mod:`linerr.sensors.inputs`).

    ``finite=False`` leaves the finiteness of the entries to the caller (the sensor kernels sum
    the increments they read, :func:`_check_sum`).
    """
    dth = _as_increments(delta_theta, "delta_theta", finite)
    dv = _as_increments(delta_v, "delta_v", finite)
    if dth.shape != dv.shape:
        raise LinerrError(f"delta_theta {dth.shape} and delta_v {dv.shape} must have one shape")
    if not (isinstance(dt, int | float) and math.isfinite(dt) and dt > 0):
        raise LinerrError(f"dt: must be a positive number of seconds, got {dt!r}")
    return dth, dv


def lag_coefficients(tau: float, dt: float) -> tuple[float, float, float]:
    """``(b0, b1, beta)`` of the discrete lag on increments (see the module docstring).

    ``z_k = b0 x_k + b1 x_{k-1} + beta z_{k-1}``; ``tau = 0`` gives the identity ``(1, 0, 0)``.
    """
    if tau <= 0.0:
        return 1.0, 0.0, 0.0
    r = dt / tau
    beta = math.exp(-r)
    c = -math.expm1(-r) / r
    return 1.0 - c, c - beta, beta


def _lag_arrays(tau: Array, dt: float) -> tuple[Array, Array, Array]:
    coeffs = np.array([lag_coefficients(float(t), dt) for t in tau])
    return coeffs[:, 0].copy(), coeffs[:, 1].copy(), coeffs[:, 2].copy()


def _noise(rng: np.random.Generator | None, n: int, density: Array, label: str) -> Array:
    if not density.any():
        return _EMPTY
    if rng is None:
        raise LinerrError(
            f"corrupt_increments: {label} random walk is on; pass an explicit rng "
            f"(numpy.random.Generator)"
        )
    # a temporary of this call only (the kernel reads it): this thread's scratch array
    return standard_normals(rng, (n, 3), thread_buffer(f"random walk normals, {label}", (n, 3)))


_EMPTY = np.zeros((0, 3))


def _markov(
    rng: np.random.Generator | None, n: int, dt: float, sigma: Array, tau: Array, label: str
) -> Array:
    """Per-sample Gauss-Markov bias (N, 3) of one triad, or empty when none is on."""
    if not sigma.any():
        return _EMPTY
    if rng is None:
        raise LinerrError(
            f"corrupt_increments: {label} bias instability is on; pass an explicit rng "
            f"(numpy.random.Generator)"
        )
    from linerr.sensors.markov import markov_samples

    beta = np.exp(-dt / tau)
    return markov_samples(sigma, np.broadcast_to(beta, (n, 3)), standard_normals(rng, (n, 3)))


def _given_markov(seq: Array | None, n: int, sigma: Array, label: str) -> Array | None:
    """A given Gauss-Markov sequence of one triad (None: draw it), checked."""
    if seq is None:
        return None
    if not sigma.any():
        return _EMPTY
    arr = np.ascontiguousarray(seq, dtype=float)
    if arr.shape != (n, 3) or not np.all(np.isfinite(arr)):
        raise LinerrError(
            f"corrupt_increments: the given {label} bias-instability sequence must be a finite "
            f"({n}, 3) array, got shape {arr.shape}"
        )
    return arr


def _deferred_kernel(
    name: str, args: tuple[Any, ...], increments: Array, out: Array | None, label: str
) -> Callable[[], Array]:
    """The call of a sensor kernel on ``args``: it writes the output increments (into ``out``
    when given, else a new array shaped like ``increments``) and returns with the sum of the
    ``increments`` it read, which is their finiteness check (:func:`_check_sum`)."""

    def run() -> Array:
        target = np.empty_like(increments) if out is None else out
        result, total = kernel(name)(*args, target)
        _check_sum(total, increments, label)
        return result

    return run


def _gyro_call(
    dth: Array,
    dv: Array,
    dt: float,
    c: _Coefficients,
    rng: np.random.Generator | None,
    markov: Array | None = None,
    out: Array | None = None,
) -> Callable[[], Array]:
    """Draw the gyro chain's random numbers now (random walk, then bias instability) and
    return the call of its kernel, which gives the output increments (into ``out`` when given;
    it releases the GIL, so a thread can run it)."""
    b0, b1, beta = _lag_arrays(c.g_tau, dt)
    wdot = np.gradient(dth / dt, dt, axis=0) if c.g_J.any() and len(dth) > 1 else _EMPTY
    noise = _noise(rng, len(dth), c.g_arw, "gyro")
    if markov is None:
        markov = _markov(rng, len(dth), dt, c.g_gm, c.g_gm_tau, "gyro")
    args = (dth, dv, dt, c.g_mis, b0, b1, beta, c.g_bias, c.g_D, c.g_E, c.g_K, c.g_J, wdot,
            c.g_arw, noise, c.g_w, c.g_q0, c.g_sf, markov)  # fmt: skip

    return _deferred_kernel("gyro_kernel", args, dth, out, "delta_theta")


def _accel_call(
    dv: Array,
    dt: float,
    c: _Coefficients,
    rng: np.random.Generator | None,
    markov: Array | None = None,
    out: Array | None = None,
) -> Callable[[], Array]:
    """The accelerometer chain's draws now and its kernel's call (as :func:`_gyro_call`)."""
    b0, b1, beta = _lag_arrays(c.a_tau, dt)
    noise = _noise(rng, len(dv), c.a_vrw, "accelerometer")
    if markov is None:
        markov = _markov(rng, len(dv), dt, c.a_gm, c.a_gm_tau, "accelerometer")
    args = (dv, dt, c.a_limit, c.a_mis, b0, b1, beta, c.a_bias, c.a_vrw, noise, c.a_nl, c.a_cc,
            c.a_w, c.a_q0, c.a_sf, markov)  # fmt: skip

    return _deferred_kernel("accel_kernel", args, dv, out, "delta_v")


def corrupt_increments(
    delta_theta: ArrayLike,
    delta_v: ArrayLike,
    dt: float,
    sensor_set: SensorSet,
    draw: Draw,
    rng: np.random.Generator | None = None,
    *,
    markov: tuple[Array, Array] | None = None,
    out: tuple[Array, Array] | None = None,
    parallel: bool = False,
) -> tuple[Array, Array]:
    """Turn exact IMU increments into sensor outputs with the drawn errors (eqs. 14-24).

    Parameters
    ----------
    delta_theta : array_like, shape (N, 3)
        Exact angle increments of the body rate over each sensor interval, rad (body axes).
    delta_v : array_like, shape (N, 3)
        Exact velocity increments of the specific force, m/s.
    dt : float
        Sensor interval, s.
    sensor_set : SensorSet
    draw : Draw
        Values of the enabled sources (:func:`linerr.sensors.make_draw`); sources absent from the
        draw are off, so each term is switchable on its own.
    rng : numpy.random.Generator, optional
        Source of the random-walk noise and the bias-instability sequences; required when such a
        source is on. (N, 3) standard normals are drawn in this order, each only when one of its
        sources is on: gyro random walk, gyro bias instability, accelerometer random walk,
        accelerometer bias instability.
    markov : (ndarray, ndarray), optional
        The gyro (rad/s) and accelerometer (m/s^2) bias-instability sequences, each (N, 3), to
        use instead of drawing them (:func:`markov_sequences`; e.g. one sequence continuous
        through an alignment and the flight). The random walks are still drawn from ``rng``.
    out : (ndarray, ndarray), optional
        C-contiguous float64 (N, 3) arrays to write the gyro and accelerometer outputs into
        (e.g. rows of a block of runs that navigate together); they are returned. Default new
        arrays.
    parallel : bool
        Run the accelerometer kernel on a second thread beside the gyros' (the kernels release
        the GIL; the random numbers are drawn first, in the order above, so the outputs are the
        same). For one run where the user waits; a pool of runs already fills the cores.

    Returns
    -------
    dtheta_meas : ndarray, shape (N, 3)
        Gyro output increments, rad.
    dv_meas : ndarray, shape (N, 3)
        Accelerometer output increments, m/s.

    Raises
    ------
    LinerrError
        Bad shapes or dt, a draw for another set, a noise or Gauss-Markov source without rng,
        an ``out`` that is not two writable C-contiguous float64 (N, 3) arrays.

    Notes
    -----
    The exact chain and order are in the module docstring; each quantizer starts from the draw's
    phase (:meth:`Draw.phase`) and the lags start in steady state.
    """
    dth, dv = check_inputs(delta_theta, delta_v, dt, finite=False)  # the kernels check them
    coeffs = compile_draw(sensor_set, draw)
    g_seq = a_seq = None
    if markov is not None:
        g_seq = _given_markov(markov[0], len(dth), coeffs.g_gm, "gyro")
        a_seq = _given_markov(markov[1], len(dv), coeffs.a_gm, "accelerometer")
    g_out = a_out = None
    if out is not None:
        if not isinstance(out, tuple | list) or len(out) != 2:
            raise LinerrError(
                f"corrupt_increments: out must be a pair of arrays (gyro, accelerometer), got "
                f"{type(out).__name__}"
            )
        g_out, a_out = (_check_out(x, dth.shape, n) for x, n in zip(out, _OUT_NAMES, strict=True))
    if not parallel:
        gyro = _gyro_call(dth, dv, float(dt), coeffs, rng, g_seq, g_out)
        accel = _accel_call(dv, float(dt), coeffs, rng, a_seq, a_out)
        return gyro(), accel()
    # the random numbers in the documented order, gyros first, before the kernels that use
    # them; accelerometers that draw none start first, beside the gyros' draws
    accel_draws = coeffs.a_vrw.any() or (a_seq is None and coeffs.a_gm.any())
    with ThreadPoolExecutor(1, "linerr-accelerometers") as pool:
        if not accel_draws:
            accel_out = pool.submit(_accel_call(dv, float(dt), coeffs, rng, a_seq, a_out))
        gyro = _gyro_call(dth, dv, float(dt), coeffs, rng, g_seq, g_out)
        if accel_draws:
            accel_out = pool.submit(_accel_call(dv, float(dt), coeffs, rng, a_seq, a_out))
        return gyro(), accel_out.result()


_OUT_NAMES = ("out[0] (gyro)", "out[1] (accelerometer)")


def _check_out(x: Any, shape: tuple[int, ...], name: str) -> Array:
    """An output array as the kernels write it, or a LinerrError naming what it is."""
    ok = (
        isinstance(x, np.ndarray)
        and x.dtype == np.float64
        and x.shape == shape
        and x.flags.c_contiguous
        and x.flags.writeable
    )
    if not ok:
        got = (
            f"{x.dtype} {x.shape}, C-contiguous {x.flags.c_contiguous}, writeable "
            f"{x.flags.writeable}"
            if isinstance(x, np.ndarray)
            else type(x).__name__
        )
        raise LinerrError(
            f"corrupt_increments: {name} must be a writable C-contiguous float64 array of shape "
            f"{shape}, got {got}"
        )
    return x


def markov_sequences(
    n: int,
    dt: float,
    sensor_set: SensorSet,
    draw: Draw,
    rng: np.random.Generator | None,
) -> tuple[Array, Array]:
    """Draw the gyro and accelerometer bias-instability sequences of ``n`` samples.

    The same exact AR(1) samples :func:`corrupt_increments` draws itself (gyro first, then
    accelerometer), for passing as its ``markov`` argument: one call over an alignment and the
    flight together gives one sequence continuous through both.

    Parameters
    ----------
    n : int
        Samples.
    dt : float
        Sensor interval, s.
    sensor_set : SensorSet
    draw : Draw
    rng : numpy.random.Generator or None
        Required when a bias instability is on.

    Returns
    -------
    gyro, accel : ndarray, shape (n, 3) or (0, 3)
        rad/s and m/s^2 per sample (empty when the triad has no bias instability).
    """
    if n < 0:
        raise LinerrError(f"markov_sequences: n = {n!r}; allowed >= 0")
    coeffs = compile_draw(sensor_set, draw)
    gyro = _markov(rng, n, float(dt), coeffs.g_gm, coeffs.g_gm_tau, "gyro")
    accel = _markov(rng, n, float(dt), coeffs.a_gm, coeffs.a_gm_tau, "accelerometer")
    return gyro, accel
