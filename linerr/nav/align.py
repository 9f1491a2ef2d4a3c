"""Stationary alignment of the nonlinear navigator: levelling and gyrocompassing.

The vehicle stands at a known site; the navigator knows what ideal sensors would measure there
in NED (specific force ``f^n = -g^n`` and earth rate ``w^n``, from its earth model,
:func:`linerr.alignment.stationary_reference`) and measures the same two vectors in body axes as
the mean outputs of its (corrupted) accelerometers and gyros. The attitude follows in closed form
(the analytic coarse alignment, a TRIAD on the two vector pairs): the specific force fixes the
vertical exactly (levelling), the earth rate's component perpendicular to it fixes north
(gyrocompassing). For constant sensor errors the mean is the least-squares estimate of the
vectors, so this is also the steady state of a stationary levelling / gyrocompass filter:
tilts that cancel the horizontal accelerometer biases and a heading error of about
``-eps_E / (W cos L)``.

This module shares no code with the linear model (its linearization is
:mod:`linerr.propagate.alignment`).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from linerr.errors import LinerrError

__all__ = [
    "align_stationary",
    "aligned_attitude",
    "attitude_from_alignment",
    "stationary_phase_increments",
    "triad",
]

FloatArray = NDArray[np.float64]


def _unit(v: FloatArray, what: str) -> FloatArray:
    n = float(np.linalg.norm(v))
    if not np.isfinite(n) or n <= 0.0:
        raise LinerrError(f"alignment: {what} has no direction (norm {n!r})")
    return v / n


def _triad_axes(v1: FloatArray, v2: FloatArray, frame: str) -> FloatArray:
    t1 = _unit(v1, f"specific force in {frame}")
    t2 = _unit(np.cross(v1, v2), f"specific force x earth rate in {frame} (at a pole?)")
    return np.column_stack([t1, t2, np.cross(t1, t2)])


def triad(f_b: ArrayLike, w_b: ArrayLike, f_n: ArrayLike, w_n: ArrayLike) -> FloatArray:
    """Attitude ``C_n_b`` (body to NED) from two vector pairs, the first one trusted exactly.

    Parameters
    ----------
    f_b, w_b : array_like, shape (3,)
        Measured specific force (m/s^2) and angular rate (rad/s) in body axes.
    f_n, w_n : array_like, shape (3,)
        The same vectors in NED (reference).

    Returns
    -------
    ndarray, shape (3, 3)
        ``C_n_b`` with ``C_n_b f_b`` parallel to ``f_n`` and ``C_n_b w_b`` in the plane of
        ``f_n`` and ``w_n`` (on the side of ``w_n``).
    """
    Tb = _triad_axes(np.asarray(f_b, dtype=float), np.asarray(w_b, dtype=float), "body axes")
    Tn = _triad_axes(np.asarray(f_n, dtype=float), np.asarray(w_n, dtype=float), "NED")
    C: FloatArray = Tn @ Tb.T
    return C


def align_stationary(
    delta_theta: ArrayLike,
    delta_v: ArrayLike,
    dt: float,
    f_n: ArrayLike,
    w_n: ArrayLike,
    *,
    levelling_samples: int | None = None,
) -> FloatArray:
    """Analytic stationary alignment on measured increments.

    Parameters
    ----------
    delta_theta, delta_v : array_like, shape (N, 3)
        Gyro (rad) and accelerometer (m/s) output increments over the alignment.
    dt : float
        Sensor interval, s.
    f_n, w_n : array_like, shape (3,)
        Specific force (m/s^2) and earth rate (rad/s) at the site in NED.
    levelling_samples : int, optional
        Accelerometer samples averaged (the last ones); default all ``N``. The gyros are
        averaged over all ``N``.

    Returns
    -------
    ndarray, shape (3, 3)
        Estimated ``C_n_b``.

    Raises
    ------
    LinerrError
        Empty or mismatched increments, a bad window.
    """
    dth = np.asarray(delta_theta, dtype=float)
    dv = np.asarray(delta_v, dtype=float)
    if dth.ndim != 2 or dth.shape[1] != 3 or dth.shape != dv.shape or len(dth) == 0:
        raise LinerrError(
            f"alignment: increments must be two (N, 3) arrays of one shape with N >= 1, got "
            f"{dth.shape} and {dv.shape}"
        )
    n = len(dth)
    m = n if levelling_samples is None else int(levelling_samples)
    if not 1 <= m <= n:
        raise LinerrError(f"alignment: levelling_samples = {levelling_samples!r}; allowed 1..{n}")
    w_b = dth.sum(axis=0) / (n * dt)
    f_b = dv[n - m :].sum(axis=0) / (m * dt)
    return triad(f_b, w_b, f_n, w_n)


def stationary_phase_increments(
    trajectory: Any, alignment: Any, gravity_n: ArrayLike | None = None
) -> tuple[FloatArray, FloatArray]:
    """The exact IMU increments of the stationary phase before a trajectory.

    Parameters
    ----------
    trajectory : Trajectory
        Its start point and initial attitude are the site's.
    alignment : linerr.alignment.Alignment
        A ``stationary`` alignment (its duration).
    gravity_n : array_like, shape (3,), optional
        The gravity disturbance ``dg^n`` (m/s^2, NED) at the site: the accelerometers sense
        ``-C_b_n dg^n`` at rest, constant over the alignment (:mod:`linerr.gravity`).

    Returns
    -------
    delta_theta, delta_v : ndarray, shape (n, 3)
        rad and m/s per sensor interval, body axes.
    """
    from linerr.alignment import stationary_increments
    from linerr.attitude import dcm_from_quat

    rate = float(trajectory.sensor_rate)
    C_true = np.asarray(dcm_from_quat(np.asarray(trajectory.quat_nb[0], dtype=float)))
    dth, dv = stationary_increments(
        trajectory.earth,
        float(trajectory.lat[0]),
        float(trajectory.alt[0]),
        C_true,
        alignment.duration,
        rate,
    )
    if gravity_n is not None:
        dg = np.asarray(gravity_n, dtype=float).reshape(3)
        dv = dv - (C_true.T @ dg) / rate
    return dth, dv


def attitude_from_alignment(
    trajectory: Any, alignment: Any, delta_theta: ArrayLike, delta_v: ArrayLike
) -> FloatArray:
    """The navigator's ``C_n_b`` from the measured increments of the stationary phase.

    Parameters
    ----------
    trajectory : Trajectory
        Its start point (the site's latitude and altitude).
    alignment : linerr.alignment.Alignment
        A ``stationary`` alignment (its levelling window).
    delta_theta, delta_v : array_like, shape (n, 3)
        Gyro (rad) and accelerometer (m/s) outputs over the alignment.

    Returns
    -------
    ndarray, shape (3, 3)
    """
    from linerr.alignment import alignment_samples, stationary_reference

    rate = float(trajectory.sensor_rate)
    f_n, w_n = stationary_reference(
        trajectory.earth, float(trajectory.lat[0]), float(trajectory.alt[0])
    )
    m = alignment_samples(alignment, rate)[1]
    return align_stationary(delta_theta, delta_v, 1.0 / rate, f_n, w_n, levelling_samples=m)


def aligned_attitude(
    trajectory: Any,
    sensor_set: Any,
    draw: Any,
    rng: np.random.Generator | None,
    alignment: Any,
    *,
    markov: tuple[FloatArray, FloatArray] | None = None,
    gravity_n: ArrayLike | None = None,
) -> FloatArray:
    """Run the stationary phase on its own and return the estimated ``C_n_b``.

    The vehicle is at rest at the trajectory's start point with its initial attitude; the exact
    increments of that stationary phase (:func:`stationary_phase_increments`) go through the
    sensor models with the draw (noise from ``rng``) and :func:`attitude_from_alignment`
    estimates the attitude. :func:`linerr.nav.simulate` does not call this: it runs the
    alignment and the flight through the sensors as one stream (quantizer remainders, lags and
    bias instabilities carried from one into the other).

    Parameters
    ----------
    trajectory : Trajectory
    sensor_set : SensorSet or None
        None for ideal sensors.
    draw : Draw or None
    rng : numpy.random.Generator or None
    alignment : linerr.alignment.Alignment
        A ``stationary`` alignment.
    markov : (ndarray, ndarray), optional
        The gyro and accelerometer bias-instability sequences over the alignment's samples
        (:func:`linerr.sensors.markov_sequences`); default: drawn from ``rng`` here.
    gravity_n : array_like, shape (3,), optional
        The gravity disturbance ``dg^n`` (m/s^2, NED) at the site.

    Returns
    -------
    ndarray, shape (3, 3)
    """
    dth, dv = stationary_phase_increments(trajectory, alignment, gravity_n)
    if sensor_set is not None:
        from linerr.sensors import corrupt_increments

        dth, dv = corrupt_increments(
            dth, dv, 1.0 / float(trajectory.sensor_rate), sensor_set, draw, rng, markov=markov
        )
    return attitude_from_alignment(trajectory, alignment, dth, dv)
