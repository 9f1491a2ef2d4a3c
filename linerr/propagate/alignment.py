"""The linear model of a stationary alignment: each source's initial error and the noise residuals.

The navigator's stationary alignment (:mod:`linerr.nav.align`) computes its attitude from the
mean specific force and angular rate measured at rest. To first order a sensor source changes
those means by ``d_f^b`` and ``d_w^b`` (its per-unit error input of
:func:`linerr.sensors.error_inputs` on the stationary increments, averaged over the window), and
the estimated attitude ``C_n_b_hat = (I + [phi x]) C_n_b`` by the rotation ``phi`` (NED) that
solves the three alignment conditions linearized (``docs/alignment.md``)::

    (r1 x t2) . phi = -t2 . d1        the specific force stays along r1 = f^n (two tilts)
    (r1 x t3) . phi = -t3 . d1
    (r2 x t2) . phi = -t2 . d2        the earth rate stays in the plane of r1 and r2 = w^n

with ``d1 = C_n_b d_f^b``, ``d2 = C_n_b d_w^b``, ``t1 = r1/|r1|``, ``t2 = r1 x r2 / |r1 x r2|``,
``t3 = t1 x t2``. For ``r1 = (0, 0, -g)`` this is ``phi_N = -d1_E / g``, ``phi_E = d1_N / g``,
``phi_D = -(d2_E + W sin L phi_N) / (W cos L)``: tilts that cancel the accelerometer biases and
the gyrocompass heading error. The Euler-angle errors are ``E^-1 phi``
(:func:`linerr.errormodel.euler_rate_matrix`), and the initial error state of the source is the
initial-condition map of those Euler errors: a linear map of the source's value, so the
per-source superposition of :mod:`linerr.propagate.responses` stays exact.

Noise sources leave a random residual: a white-noise (random-walk) density ``N`` averaged over a
window ``T`` gives a mean error of variance ``N^2 / T`` on its axis, independent of the flight's
later noise. Each residual is propagated from t = 0 like a constant source and added to that
source's covariance (:func:`add_alignment_residuals`).

A quantizer runs on from the alignment into the flight with its remainder carried (the simulator
passes one sensor stream through both), so its alignment error is *not* independent of the
flight's quantization. In the sawtooth form of :mod:`linerr.propagate.quantization`, with ``u``
the remainder at the flight's start, the accumulated-output error over a window of ``S`` true
pulses that ends there is ``d(0) - d(-S)``: its mean-rate error is ``(d(0) - d(-S)) / T``. Per
Fourier mode ``n`` of the flight's covariance it is ``(1 - cos 2 pi n S) / T`` along the cosine
coefficient and ``sin(2 pi n S) / T`` along the sine one, an initial state of that mode's
response (:func:`quantization_initial_states`), exact for a known ``S``. In a Monte Carlo the
window's pulses also carry the other sources' draws (a 0.01 deg/hr gyro bias moves a 10-min
window by 3.8 pulses of 1.57 arcsec), a Gaussian spread ``sigma_S`` of the phase that averages the
``d(-S)`` part: its mode coefficients are scaled by ``rho_n = exp(-2 pi^2 n^2 sigma_S^2)``
(the characteristic function of the spread) and the rest of its variance,
``w^2 sum_n (1 - rho_n^2) / (2 pi^2 n^2)`` (``w^2 / 12`` for a large spread), is an independent
residual. ``sigma_S`` counts the constant, white-noise and bias-instability sources of the same
sensor axis at their tolerances; the gravity disturbance's shift of an accelerometer window is
left out (any accelerometer bias already spreads that window over hundreds of pulses).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from linerr.alignment import (
    Alignment,
    alignment_samples,
    stationary_increments,
    stationary_reference,
)
from linerr.errormodel.layout import LINEAR_OUTPUTS, N_STATES
from linerr.errormodel.model import ErrorModel, euler_rate_matrix
from linerr.errors import LinerrError
from linerr.propagate.quantization import QUANTIZATION_MODES

__all__ = [
    "AlignmentMap",
    "add_alignment_residuals",
    "alignment_map",
    "initial_states",
    "markov_initial_states",
    "quantization_initial_states",
    "quantization_window_modes",
    "tilt_heading_map",
]

FloatArray = NDArray[np.float64]

_ROW = {n: i for i, n in enumerate(LINEAR_OUTPUTS)}
_N, _E = _ROW["north"], _ROW["east"]


@dataclass(frozen=True)
class AlignmentMap:
    """Initial Euler-angle errors a stationary alignment leaves, per source.

    Attributes
    ----------
    alignment : Alignment
    names : tuple of str
        Constant and lag sources (:attr:`linerr.sensors.ErrorInputs.names` order).
    euler : ndarray, shape (n, 3)
        Roll, pitch, yaw error (rad) per unit (SI) value of each source.
    noise_names : tuple of str
        White-noise then quantization sources.
    noise_euler : ndarray, shape (m, 3)
        Roll, pitch, yaw error (rad) of each noise source's residual at one sigma (at the
        source's tolerance); the residual is zero-mean with unit variance in these units.
    mean_force_b, mean_rate_b : ndarray, shape (3,)
        The true specific force (m/s^2) and rate (rad/s) at rest in body axes.
    force_euler, rate_euler : ndarray, shape (3, 3)
        Roll, pitch, yaw error (rad) per unit mean specific-force error (m/s^2, body axes) over
        the levelling window and per unit mean rate error (rad/s, body) over the alignment.
    attitude : ndarray, shape (3, 3)
        The true ``C_n_b`` at the site.
    samples : (int, int)
        Sensor samples of the alignment (gyro window) and of its levelling window (the last
        ones; :func:`linerr.alignment.alignment_samples`).
    quantization_names : tuple of str
        Quantization sources (:attr:`linerr.sensors.ErrorInputs.quantization_names` order).
    quantization_euler : ndarray, shape (q, 2 n_modes, 3)
        Roll, pitch, yaw error (rad) per unit coefficient of each Fourier mode of the flight's
        quantization (cosine modes, then sine; module docstring): the part of the alignment's
        quantization error that the flight's quantizer shares.
    """

    alignment: Alignment
    names: tuple[str, ...]
    euler: FloatArray
    noise_names: tuple[str, ...]
    noise_euler: FloatArray
    mean_force_b: FloatArray
    mean_rate_b: FloatArray
    force_euler: FloatArray
    rate_euler: FloatArray
    attitude: FloatArray
    samples: tuple[int, int]
    quantization_names: tuple[str, ...] = ()
    quantization_euler: FloatArray = field(default_factory=lambda: np.zeros((0, 0, 3)))

    def __post_init__(self) -> None:
        for a in (
            "euler",
            "noise_euler",
            "quantization_euler",
            "mean_force_b",
            "mean_rate_b",
            "force_euler",
            "rate_euler",
            "attitude",
        ):
            arr = np.array(getattr(self, a), dtype=float)
            arr.flags.writeable = False
            object.__setattr__(self, a, arr)

    def source(self, name: str) -> FloatArray:
        """Euler-angle error (rad) per unit of a constant source, or at one sigma of a noise
        source's residual, shape (3,)."""
        if name in self.names:
            return np.asarray(self.euler[self.names.index(name)])
        if name in self.noise_names:
            return np.asarray(self.noise_euler[self.noise_names.index(name)])
        raise LinerrError(f"source {name!r} has no alignment term; known: {', '.join(self.names)}")


def tilt_heading_map(
    f_n: FloatArray, w_n: FloatArray, C_n_b: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """Linear maps from mean sensor errors (body) to the alignment's NED rotation error.

    Parameters
    ----------
    f_n, w_n : ndarray, shape (3,)
        True specific force (m/s^2) and earth rate (rad/s) at the site, NED.
    C_n_b : ndarray, shape (3, 3)
        True attitude (body to NED).

    Returns
    -------
    A_f : ndarray, shape (3, 3)
        ``phi = A_f d_f^b + A_w d_w^b`` (rad per m/s^2) ...
    A_w : ndarray, shape (3, 3)
        ... and rad per rad/s, with ``C_n_b_hat = (I + [phi x]) C_n_b``.
    """
    r1, r2 = np.asarray(f_n, dtype=float), np.asarray(w_n, dtype=float)
    t1 = r1 / np.linalg.norm(r1)
    n12 = np.cross(r1, r2)
    t2 = n12 / np.linalg.norm(n12)
    t3 = np.cross(t1, t2)
    M = np.array([np.cross(r1, t2), np.cross(r1, t3), np.cross(r2, t2)])
    Minv = np.linalg.inv(M)
    # right-hand sides: -[t2 . d1, t3 . d1, t2 . d2], d1 = C d_f, d2 = C d_w
    Rf = -np.array([t2, t3, np.zeros(3)]) @ C_n_b
    Rw = -np.array([np.zeros(3), np.zeros(3), t2]) @ C_n_b
    return Minv @ Rf, Minv @ Rw


def alignment_map(trajectory: Any, sensor_set: Any, alignment: Alignment) -> AlignmentMap:
    """Per-source initial attitude errors of a stationary alignment before ``trajectory``.

    Parameters
    ----------
    trajectory : Trajectory
        Its start point, initial attitude, earth and sensor rate set the alignment site.
    sensor_set : SensorSet
    alignment : Alignment
        A ``stationary`` alignment.

    Returns
    -------
    AlignmentMap

    Raises
    ------
    LinerrError
        When ``alignment`` is not stationary.
    """
    from linerr.attitude import dcm_from_quat
    from linerr.sensors import error_inputs

    if alignment.mode != "stationary":
        raise LinerrError(f"alignment_map needs a stationary alignment, got {alignment.mode!r}")
    earth = trajectory.earth
    lat0, alt0 = float(trajectory.lat[0]), float(trajectory.alt[0])
    rate = float(trajectory.sensor_rate)
    dt = 1.0 / rate
    C = np.asarray(dcm_from_quat(np.asarray(trajectory.quat_nb[0], dtype=float)), dtype=float)
    dth, dv = stationary_increments(earth, lat0, alt0, C, alignment.duration, rate)
    n, m = alignment_samples(alignment, rate)
    f_n, w_n = stationary_reference(earth, lat0, alt0)
    A_f, A_w = tilt_heading_map(f_n, w_n, C)
    E_inv = np.linalg.inv(euler_rate_matrix(_euler(trajectory)))
    inputs = error_inputs(dth, dv, dt, sensor_set)
    euler = np.zeros((len(inputs.names), 3))
    for i, sensor in enumerate(inputs.sensor):
        axis = int(inputs.axis[i])
        if sensor == "gyro":
            mean = float(inputs.per_unit[i].sum()) / (n * dt)
            euler[i] = E_inv @ (A_w[:, axis] * mean)
        else:
            mean = float(inputs.per_unit[i, n - m :].sum()) / (m * dt)
            euler[i] = E_inv @ (A_f[:, axis] * mean)
    noise_names: list[str] = []
    noise_euler: list[FloatArray] = []
    window = {"gyro": n * dt, "accel": m * dt}
    for i, name in enumerate(inputs.noise_names):
        sensor = inputs.noise_sensor[i]
        density2 = float(inputs.noise_variance[i]) / dt  # N^2
        sigma = math.sqrt(density2 / window[sensor])
        A = A_w if sensor == "gyro" else A_f
        noise_names.append(name)
        noise_euler.append(E_inv @ (A[:, int(inputs.noise_axis[i])] * sigma))
    quant_euler = []
    for i, name in enumerate(inputs.quantization_names):
        sensor = inputs.quantization_sensor[i]
        axis = int(inputs.quantization_axis[i])
        first = 0 if sensor == "gyro" else n - m
        S, spread = _window_pulses(inputs, i, first, n, dt)
        modes, residual = quantization_window_modes(S, spread, window[sensor])
        A = E_inv @ (A_w if sensor == "gyro" else A_f)[:, axis]
        w = float(inputs.quantization_weight[i])
        noise_names.append(name)
        noise_euler.append(A * (w * residual))
        quant_euler.append(np.outer(modes, A))
    return AlignmentMap(
        alignment=alignment,
        names=tuple(inputs.names),
        euler=euler,
        noise_names=tuple(noise_names),
        noise_euler=np.array(noise_euler).reshape(len(noise_names), 3),
        mean_force_b=C.T @ f_n,
        mean_rate_b=C.T @ w_n,
        force_euler=E_inv @ A_f,
        rate_euler=E_inv @ A_w,
        attitude=C,
        samples=(n, m),
        quantization_names=tuple(inputs.quantization_names),
        quantization_euler=np.array(quant_euler).reshape(
            len(quant_euler), 2 * QUANTIZATION_MODES, 3
        ),
    )


def _window_pulses(inputs: Any, i: int, first: int, n: int, dt: float) -> tuple[float, float]:
    """True pulses ``S`` of quantization source ``i``'s axis over samples ``first..n-1`` and the
    one-sigma spread of the pre-quantization pulses there from the other sources on that axis
    (module docstring)."""
    from linerr.propagate.markov import window_mean_moments

    pulses = np.asarray(inputs.quantization_pulses[i], dtype=float)
    S = float(pulses[n - 1] - (pulses[first - 1] if first > 0 else 0.0))
    sensor = inputs.quantization_sensor[i]
    axis = int(inputs.quantization_axis[i])
    w = float(inputs.quantization_weight[i])
    k = n - first
    var = 0.0
    for j in range(len(inputs.names)):
        if inputs.sensor[j] == sensor and int(inputs.axis[j]) == axis:
            var += (float(inputs.tolerance[j]) * float(inputs.per_unit[j, first:n].sum())) ** 2
    for j in range(len(inputs.noise_names)):
        if inputs.noise_sensor[j] == sensor and int(inputs.noise_axis[j]) == axis:
            var += float(inputs.noise_variance[j]) * k
    for j in range(len(inputs.markov_names)):
        if inputs.markov_sensor[j] == sensor and int(inputs.markov_axis[j]) == axis:
            mean_var, _ = window_mean_moments(dt / float(inputs.markov_time[j]), k)
            var += float(inputs.markov_sigma[j]) ** 2 * mean_var * (k * dt) ** 2
    return S, math.sqrt(var) / w


_RESIDUAL_TERMS = 20000  # modes summed for the independent residual; the rest in closed form


def quantization_window_modes(
    pulses: float, spread: float, window: float, n_modes: int = QUANTIZATION_MODES
) -> tuple[FloatArray, float]:
    """The alignment window's mean quantization error in the flight's Fourier modes.

    Parameters
    ----------
    pulses : float
        True pulses ``S`` over the window (it ends where the flight starts).
    spread : float
        One-sigma spread ``sigma_S`` of the window's pre-quantization pulses from the other
        sources (0: known exactly).
    window : float
        Window length ``T``, s.
    n_modes : int
        Modes of the flight's covariance.

    Returns
    -------
    modes : ndarray, shape (2 n_modes,)
        Mean-rate error per unit pulse weight, 1/s, per unit coefficient of the cosine modes
        then the sine modes: ``(1 - rho_n cos 2 pi n S) / T`` and ``rho_n sin(2 pi n S) / T``.
    residual : float
        One sigma of the independent rest per unit pulse weight, 1/s:
        ``sqrt(sum_n (1 - rho_n^2) / (2 pi^2 n^2)) / T``.
    """
    nn = np.arange(1, n_modes + 1, dtype=float)
    rho = np.exp(-2.0 * np.pi**2 * nn**2 * spread**2)
    phase = 2.0 * np.pi * nn * (pulses - math.floor(pulses))
    modes = np.concatenate([1.0 - rho * np.cos(phase), rho * np.sin(phase)]) / window
    big = np.arange(1, _RESIDUAL_TERMS + 1, dtype=float)
    lost = -np.expm1(-4.0 * np.pi**2 * big**2 * spread**2)  # 1 - rho_n^2
    total = float(np.sum(lost / (2.0 * np.pi**2 * big**2)))
    total += 1.0 / (2.0 * np.pi**2 * _RESIDUAL_TERMS) * float(lost[-1])  # the tail, 1/n^2 sum
    return modes, math.sqrt(max(total, 0.0)) / window


def quantization_initial_states(
    model: ErrorModel, amap: AlignmentMap | None
) -> dict[str, FloatArray]:
    """Initial error state per unit coefficient of each flight quantization mode (the part of
    the alignment's quantization error the flight shares; module docstring).

    Parameters
    ----------
    model : ErrorModel
    amap : AlignmentMap or None
        None gives ``{}``.

    Returns
    -------
    dict of str to ndarray, shape (11, 2 n_modes)
        Quantization source -> initial states, cosine modes then sine, for
        :func:`linerr.propagate.quantization.quantization_covariances` ``initial``.
    """
    if amap is None:
        return {}
    att = np.asarray(model.init_map[:, 0:3], dtype=float)
    return {
        name: att @ amap.quantization_euler[i].T for i, name in enumerate(amap.quantization_names)
    }


def _euler(trajectory: Any) -> FloatArray:
    return np.asarray(trajectory.euler[0], dtype=float)


def initial_states(model: ErrorModel, amap: AlignmentMap | None) -> dict[str, FloatArray]:
    """Initial error state (11,) per unit of each constant / lag source (the alignment part).

    Parameters
    ----------
    model : ErrorModel
        Its :attr:`init_map` maps the Euler-angle errors into the state.
    amap : AlignmentMap or None
        None gives ``{}`` (start at truth).

    Returns
    -------
    dict of str to ndarray
        Source name -> initial state per unit (SI) of the source.
    """
    if amap is None:
        return {}
    att = np.asarray(model.init_map[:, 0:3], dtype=float)
    return {n: att @ amap.euler[i] for i, n in enumerate(amap.names)}


def markov_initial_states(
    model: ErrorModel, amap: AlignmentMap | None, inputs: Any | None, gravity: Any | None
) -> dict[str, Any]:
    """The alignment part of every Gauss-Markov source: its initial state, correlated with
    the shaping state at the start of the flight.

    A bias instability of sensor axis ``i`` enters the alignment as the bias averaged over the
    window (the whole alignment for a gyro, the levelling window for an accelerometer), which
    ends where the flight starts: the initial error is ``x_0 = a_i gbar`` with ``a_i`` the
    state per unit mean bias (like a constant bias) and ``gbar``, ``b_0`` jointly Gaussian
    (:func:`linerr.propagate.markov.window_mean_moments`, per sample ``d = dt / tau``). A
    gravity disturbance (a process in distance) does not decorrelate at rest: the levelling
    sees its value at the start exactly, ``x_0 = a b_0`` with the accelerometers sensing
    ``-C_b_n dg^n`` per unit.

    Parameters
    ----------
    model : ErrorModel
    amap : AlignmentMap or None
        None gives ``{}``.
    inputs : ErrorInputs or None
        Their ``markov_*`` sources (bias instability).
    gravity : GravityInputs or None
        :func:`linerr.gravity.gravity_inputs` of the trajectory.

    Returns
    -------
    dict
        Source name -> :class:`linerr.propagate.markov.MarkovStart` (bias instability) or
        initial state per unit ``b_0`` (gravity), for
        :func:`linerr.propagate.markov.markov_contributions` ``initial``.
    """
    from linerr.propagate.markov import MarkovStart, window_mean_moments

    if amap is None:
        return {}
    att = np.asarray(model.init_map[:, 0:3], dtype=float)
    n, m = amap.samples
    dt = 1.0 / model.sensor_rate
    out: dict[str, Any] = {}
    src: Any = inputs
    for i, name in enumerate(getattr(src, "markov_names", ())):
        gyro = src.markov_sensor[i] == "gyro"
        axis = int(src.markov_axis[i])
        euler = (amap.rate_euler if gyro else amap.force_euler)[:, axis]
        sigma2 = float(src.markov_sigma[i]) ** 2
        var, cov = window_mean_moments(dt / float(src.markov_time[i]), n if gyro else m)
        out[name] = MarkovStart(att @ euler, sigma2 * var, sigma2 * cov)
    if gravity is not None:
        for i, name in enumerate(gravity.names):
            dg_n = np.zeros(3)
            dg_n[int(gravity.component[i])] = float(gravity.accel_per_unit[i])
            df_b = -(amap.attitude.T @ dg_n)  # the accelerometers sense f = a - g - dg
            out[name] = att @ (amap.force_euler @ df_b)
    return out


def _propagate_initial(model: ErrorModel, X0: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Free response ``X_k = Phi_{k-1} ... Phi_0 X0`` and ``Y_k = H_k X_k`` (no inputs)."""
    K = model.n_steps
    X = np.empty((K + 1, N_STATES, X0.shape[1]))
    X[0] = X0
    for k in range(K):
        X[k + 1] = model.Phi[k] @ X[k]
    Y = np.einsum("koj,kjs->kos", model.H, X)
    return X, Y


def add_alignment_residuals(model: ErrorModel, covariance: Any, amap: AlignmentMap) -> Any:
    """The covariance with each noise source's alignment residual added to its own share.

    The residual of source ``j`` is the random initial error ``x_j = init_map E_j`` (unit
    variance, independent of the flight's noise), so its contribution is ``X_j(t) X_j(t)^T``
    with ``X_j`` its free response; it adds to the source's output variances and north-east
    covariance and, through :attr:`Covariance.align_state`, to its state covariance.

    Parameters
    ----------
    model : ErrorModel
    covariance : Covariance
        :func:`linerr.propagate.propagate_covariance_budget` of the same model.
    amap : AlignmentMap

    Returns
    -------
    Covariance
    """
    names = [n for n in amap.noise_names if n in covariance.names]
    if not names:
        return covariance
    att = np.asarray(model.init_map[:, 0:3], dtype=float)
    X0 = np.column_stack([att @ amap.source(n) for n in names])
    X, Y = _propagate_initial(model, X0)
    var = np.array(covariance.noise_variance, dtype=float)
    cross = np.array(covariance.noise_cross, dtype=float)
    for j, name in enumerate(names):
        i = list(covariance.noise_index).index(covariance.names.index(name))
        var[i] += Y[:, :, j] ** 2
        cross[i] += Y[:, _N, j] * Y[:, _E, j]
    return replace(
        covariance,
        noise_variance=var,
        noise_cross=cross,
        align_state=np.moveaxis(X, 2, 0),
        align_names=tuple(names),
    )
