"""First-order error inputs of the linear model, from the same source specs.

For every ``constant`` (and ``lag``) source, :func:`error_inputs` returns the derivative of
:func:`linerr.sensors.corrupt_increments` with respect to its coefficient, taken at zero
coefficients with the noise, quantization and limiter off: the per-unit effect on the output
increments of its sensor axis. With ``a = dv/dt``, ``w = dtheta/dt`` (interval means of the truth)
and ``wdot = numpy.gradient(w, dt)``:

================================ ======================================= ==================
source                           per-unit effect on output increment k   coefficient unit
================================ ======================================= ==================
``gyro.bias.i``                  ``dt``                                  rad/s
``gyro.misalignment.ij``         ``dtheta_j``                            rad
``gyro.scale_factor.i``          ``dtheta_i``                            1
``gyro.lag.i``                   ``-(dtheta_i,k - dtheta_i,k-1) / dt``   s
``gyro.g_dependent.ij``          ``a_j dt``                              rad/s/(m/s^2)
``gyro.g2_dependent.ij``         ``a_j^2 dt``                            rad/s/(m/s^2)^2
``gyro.rate_dependent.ij``       ``w_j dt``                              1
``gyro.angular_acceleration.ij`` ``wdot_j dt``                           s
``accel.bias.i``                 ``dt``                                  m/s^2
``accel.misalignment.ij``        ``dv_j``                                rad
``accel.scale_factor.i``         ``dv_i``                                1
``accel.lag.i``                  ``-(dv_i,k - dv_i,k-1) / dt``           s
``accel.nonlinearity.i``         ``a_i^2 dt``                            s^2/m
``accel.cross_coupling.ij``      ``a_i a_j dt``                          s^2/m
================================ ======================================= ==================

(``dtheta_i,-1 = dtheta_i,0``: the lag starts in steady state.) White-noise sources are returned
as per-sample variances (``N_i^2 dt`` at the tolerance), quantization sources as pulse weights and
Gauss-Markov (bias-instability) sources as their one sigma and correlation time (their per-unit
effect is that of the bias, ``dt``); the limiter has no first-order input.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from linerr.errors import LinerrError
from linerr.sensors.corrupt import check_inputs
from linerr.sensors.spec import SensorSet, SourceSpec

__all__ = ["ErrorInputs", "error_inputs"]

Array = NDArray[np.float64]


def _readonly(arr: NDArray) -> NDArray:
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True)
class ErrorInputs:
    """Per-unit first-order sensor error inputs along one trajectory.

    Attributes
    ----------
    dt : float
        Sensor interval, s.
    names : tuple of str
        The ``constant`` and ``lag`` sources, in set order.
    sensor : tuple of str
        ``"gyro"`` or ``"accel"`` for each of `names`.
    axis : ndarray of int, shape (n,)
        Output axis (0, 1, 2) each source acts on; the effect on the other two axes is zero.
    per_unit : ndarray, shape (n, N)
        Effect on that output axis's increments per unit (SI) of the coefficient: rad for gyro
        sources, m/s for accelerometer sources.
    tolerance, sign : ndarray, shape (n,)
        The sources' tolerances (SI) and deterministic signs.
    noise_names, noise_sensor, noise_axis, noise_variance
        White-noise sources: name, sensor, axis and per-sample variance of the output increment
        at the tolerance (``N^2 dt``: rad^2 or (m/s)^2).
    quantization_names, quantization_sensor, quantization_axis, quantization_weight
        Quantization sources and their pulse weights (rad or m/s). With remainder carry the
        accumulated-output error stays within one pulse (``(u - 1, u]`` pulse from the start
        phase ``u``), not a random walk (:mod:`linerr.propagate.quantization`).
    limit_exceeded : mapping of str to int
        Limit source -> number of samples whose truth exceeds the limit (where the first-order
        inputs do not describe the clipped sensor).
    markov_names, markov_sensor, markov_axis, markov_sigma, markov_time
        Gauss-Markov (bias-instability) sources: name, sensor, axis, one sigma (SI rate: rad/s
        or m/s^2) and correlation time (s). Their per-unit effect on the output increments is
        the bias's, ``dt`` per unit of the instantaneous value.
    quantization_pulses : ndarray, shape (n_quant, N)
        Accumulated true signal of each quantization source's axis after every sample, in its
        pulses (``cumsum(dtheta_i) / w`` or ``cumsum(dv_i) / w``): the phase of the quantizer's
        sawtooth error. Empty (0, 0) when not known (the covariance then uses the approximate
        model).
    """

    dt: float
    names: tuple[str, ...]
    sensor: tuple[str, ...]
    axis: NDArray[np.intp]
    per_unit: Array
    tolerance: Array
    sign: Array
    noise_names: tuple[str, ...]
    noise_sensor: tuple[str, ...]
    noise_axis: NDArray[np.intp]
    noise_variance: Array
    quantization_names: tuple[str, ...]
    quantization_sensor: tuple[str, ...]
    quantization_axis: NDArray[np.intp]
    quantization_weight: Array
    limit_exceeded: Mapping[str, int]
    markov_names: tuple[str, ...] = ()
    markov_sensor: tuple[str, ...] = ()
    markov_axis: NDArray[np.intp] = field(default_factory=lambda: np.zeros(0, dtype=np.intp))
    markov_sigma: Array = field(default_factory=lambda: np.zeros(0))
    markov_time: Array = field(default_factory=lambda: np.zeros(0))
    quantization_pulses: Array = field(default_factory=lambda: np.zeros((0, 0)))

    @property
    def n_samples(self) -> int:
        """Number of sensor intervals N."""
        return int(self.per_unit.shape[1])

    def index(self, name: str) -> int:
        """Row of a source in :attr:`per_unit`.

        Parameters
        ----------
        name : str
            Source name.

        Returns
        -------
        int
        """
        try:
            return self.names.index(name)
        except ValueError:
            raise LinerrError(
                f'error_inputs: no constant source "{name}"; have {", ".join(self.names)}'
            ) from None

    def effect(self, name: str) -> tuple[Array, Array]:
        """Dense per-unit effect of one source on both triads.

        Parameters
        ----------
        name : str
            Source name.

        Returns
        -------
        gyro : ndarray, shape (N, 3)
            Effect on the gyro increments, rad per unit of the coefficient.
        accel : ndarray, shape (N, 3)
            Effect on the accelerometer increments, m/s per unit of the coefficient.
        """
        i = self.index(name)
        gyro = np.zeros((self.n_samples, 3))
        accel = np.zeros((self.n_samples, 3))
        target = gyro if self.sensor[i] == "gyro" else accel
        target[:, self.axis[i]] = self.per_unit[i]
        return gyro, accel

    def gyro(self, name: str) -> Array:
        """Per-unit effect of a source on the gyro increments.

        Parameters
        ----------
        name : str
            Source name.

        Returns
        -------
        ndarray, shape (N, 3)
            rad per unit of the coefficient.
        """
        return self.effect(name)[0]

    def accel(self, name: str) -> Array:
        """Per-unit effect of a source on the accelerometer increments.

        Parameters
        ----------
        name : str
            Source name.

        Returns
        -------
        ndarray, shape (N, 3)
            m/s per unit of the coefficient.
        """
        return self.effect(name)[1]

    def combine(self, values: Mapping[str, float]) -> tuple[Array, Array]:
        """First-order output errors ``sum_s value_s * per_unit_s``: (gyro (N, 3), accel (N, 3)).

        Parameters
        ----------
        values : mapping of str to float
            Coefficient values (SI); names not among :attr:`names` (noise, quantization,
            limits) are ignored, so a :class:`~linerr.sensors.Draw`'s ``values`` can be passed.
        """
        gyro = np.zeros((self.n_samples, 3))
        accel = np.zeros((self.n_samples, 3))
        for name, value in values.items():
            if name not in self.names:
                continue
            i = self.names.index(name)
            target = gyro if self.sensor[i] == "gyro" else accel
            target[:, self.axis[i]] += value * self.per_unit[i]
        return gyro, accel

    def deterministic(self) -> tuple[Array, Array]:
        """First-order output errors with every source at ``sign * tolerance``."""
        return self.combine(dict(zip(self.names, self.sign * self.tolerance, strict=True)))


def _per_unit(src: SourceSpec, dth: Array, dv: Array, dt: float, wdot: Array | None) -> Array:
    i, j = src.axis, src.partner
    x = dth if src.sensor == "gyro" else dv
    term = src.term
    if term == "bias":
        return np.full(len(x), dt)
    if term == "misalignment":
        return x[:, j].copy()
    if term == "scale_factor":
        return x[:, i].copy()
    if term == "lag":
        col = x[:, i]
        return -np.diff(col, prepend=col[0]) / dt
    if term == "g_dependent":
        return dv[:, j].copy()
    if term == "g2_dependent":
        return dv[:, j] ** 2 / dt
    if term == "rate_dependent":
        return dth[:, j].copy()
    if term == "angular_acceleration":
        if wdot is None:
            return np.zeros(len(x))
        return wdot[:, j] * dt
    if term == "nonlinearity":
        return dv[:, i] ** 2 / dt
    if term == "cross_coupling":
        return dv[:, i] * dv[:, j] / dt
    raise LinerrError(f"error_inputs: no first-order input defined for {src.name}")


def error_inputs(
    delta_theta: ArrayLike, delta_v: ArrayLike, dt: float, sensor_set: SensorSet
) -> ErrorInputs:
    """First-order error inputs of every source of a set along a trajectory.

    Parameters
    ----------
    delta_theta, delta_v : array_like, shape (N, 3)
        Exact increments of the truth (rad, m/s), as given to
        :func:`linerr.sensors.corrupt_increments`.
    dt : float
        Sensor interval, s.
    sensor_set : SensorSet

    Returns
    -------
    ErrorInputs
        ``per_unit[s]`` is exactly ``d corrupt_increments / d coefficient_s`` at zero coefficients
        (noise, quantization and limiter off), so for the linear terms the corruption minus the
        ideal output equals ``value * per_unit`` to rounding. The table in the module docstring
        gives each definition.
    """
    dth, dv = check_inputs(delta_theta, delta_v, dt)
    dt = float(dt)
    wdot = np.gradient(dth / dt, dt, axis=0) if len(dth) > 1 else None
    const = [s for s in sensor_set.sources if s.kind in ("constant", "lag")]
    noise = [s for s in sensor_set.sources if s.kind == "white_noise"]
    quant = [s for s in sensor_set.sources if s.kind == "quantization"]
    limits = [s for s in sensor_set.sources if s.kind == "limit"]
    markov = [s for s in sensor_set.sources if s.kind == "gauss_markov"]
    per_unit = np.empty((len(const), len(dth)))
    for row, src in enumerate(const):
        per_unit[row] = _per_unit(src, dth, dv, dt, wdot)
    exceeded = {
        s.name: int(np.count_nonzero(np.abs(dv[:, s.axis]) > s.tolerance * dt)) for s in limits
    }
    return ErrorInputs(
        dt=dt,
        names=tuple(s.name for s in const),
        sensor=tuple(s.sensor for s in const),
        axis=_readonly(np.array([s.axis for s in const], dtype=np.intp)),
        per_unit=_readonly(per_unit),
        tolerance=_readonly(np.array([s.tolerance for s in const], dtype=float)),
        sign=_readonly(np.array([s.sign for s in const], dtype=float)),
        noise_names=tuple(s.name for s in noise),
        noise_sensor=tuple(s.sensor for s in noise),
        noise_axis=_readonly(np.array([s.axis for s in noise], dtype=np.intp)),
        noise_variance=_readonly(np.array([s.tolerance**2 * dt for s in noise], dtype=float)),
        quantization_names=tuple(s.name for s in quant),
        quantization_sensor=tuple(s.sensor for s in quant),
        quantization_axis=_readonly(np.array([s.axis for s in quant], dtype=np.intp)),
        quantization_weight=_readonly(np.array([s.tolerance for s in quant], dtype=float)),
        limit_exceeded=exceeded,
        markov_names=tuple(s.name for s in markov),
        markov_sensor=tuple(s.sensor for s in markov),
        markov_axis=_readonly(np.array([s.axis for s in markov], dtype=np.intp)),
        markov_sigma=_readonly(np.array([s.tolerance for s in markov], dtype=float)),
        markov_time=_readonly(np.array([s.correlation_time for s in markov], dtype=float)),
        quantization_pulses=_readonly(_pulses(quant, dth, dv)),
    )


def _pulses(quant: list[SourceSpec], dth: Array, dv: Array) -> Array:
    """Accumulated true signal of each quantization source's axis, in pulses (n_quant, N)."""
    out = np.zeros((len(quant), len(dth)))
    for i, s in enumerate(quant):
        x = dth[:, s.axis] if s.sensor == "gyro" else dv[:, s.axis]
        out[i] = np.cumsum(x) / s.tolerance if s.tolerance > 0.0 else 0.0
    return out
