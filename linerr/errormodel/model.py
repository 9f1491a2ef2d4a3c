"""The linear psi-angle error model of the LVWA strapdown INS along a trajectory.

:func:`build_error_model` discretizes the error dynamics of ``docs/linear-model.md`` on a
propagation grid (default 1 Hz, the simulator's default output rate; any rate that divides the
sensor rate): per step ``k`` the state-transition matrix ``Phi_k = exp(F_k T)`` of the slowly
varying ``F`` (truth at the step midpoint, mean specific force of the step) and the two input
matrices ``G0_k, G1_k`` that map the zeroth and first time moments of the sample-rate inputs to
the state at the step end, exactly for inputs that vary linearly within the step. The fast
inputs themselves (gyro and accelerometer error increments rotated into c at every sensor
sample, with the within-step attitude-to-velocity coupling) are formed by
:mod:`linerr.propagate`. Output matrices ``H_k`` map the state to the observables of the
simulator (Euler-angle, NED velocity, latitude / longitude / altitude errors).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from linerr._native import kernel
from linerr.earth import EarthModel
from linerr.errormodel.layout import EULER_PITCH_LIMIT, INIT_SOURCES, LINEAR_OUTPUTS, N_STATES
from linerr.errors import LinerrError
from linerr.profile.trajectory import TrajectoryLike
from linerr.vertical import VerticalChannel

__all__ = [
    "DEFAULT_OUTPUT_RATE",
    "DEFAULT_VERTICAL_TIME_CONSTANT",
    "ErrorModel",
    "TrajectoryLike",
    "build_error_model",
    "default_vertical",
    "euler_rate_matrix",
    "output_matrices",
    "system_matrices",
    "used_samples",
]

FloatArray = NDArray[np.float64]

DEFAULT_OUTPUT_RATE = 1.0
"""Default propagation / output rate, Hz (the nonlinear simulator's default output rate)."""

DEFAULT_VERTICAL_TIME_CONSTANT = 100.0
"""Default vertical-channel time constant, s (triple pole at -1/tau, as the simulator)."""

_SERIES_ORDER = 8  # terms of the exp(F T) series (F T is nilpotent-like; 8 is far beyond need)
_RATE_RTOL = 1e-9  # relative tolerance on an integer sensor / output rate ratio (1)
_DLAT = 1e-6  # rad, finite-difference step for the gravity latitude derivative
_DALT = 1.0  # m, finite-difference step for the gravity altitude derivative (exact for quadratics)


def default_vertical(
    earth: EarthModel, tau: float = DEFAULT_VERTICAL_TIME_CONSTANT
) -> VerticalChannel:
    """Triple-pole vertical channel at ``-1/tau`` for the equatorial Schuler frequency.

    Parameters
    ----------
    earth : EarthModel
    tau : float
        Time constant, s.

    Returns
    -------
    VerticalChannel
    """
    return VerticalChannel.from_time_constant(tau, float(earth.schuler_frequency(0.0, 0.0)))


def _skew(v: FloatArray) -> FloatArray:
    """(..., 3) -> (..., 3, 3) cross-product matrices."""
    out = np.zeros((*v.shape[:-1], 3, 3))
    out[..., 0, 1] = -v[..., 2]
    out[..., 0, 2] = v[..., 1]
    out[..., 1, 0] = v[..., 2]
    out[..., 1, 2] = -v[..., 0]
    out[..., 2, 0] = -v[..., 1]
    out[..., 2, 1] = v[..., 0]
    return out


def _C_n_c(alpha: FloatArray) -> FloatArray:
    ca, sa = np.cos(alpha), np.sin(alpha)
    C = np.zeros((*np.shape(alpha), 3, 3))
    C[..., 0, 0] = ca
    C[..., 0, 1] = -sa
    C[..., 1, 0] = sa
    C[..., 1, 1] = ca
    C[..., 2, 2] = 1.0
    return C


def euler_rate_matrix(euler: FloatArray) -> FloatArray:
    """Matrix ``E`` with ``omega_nb^n = E d(roll, pitch, yaw)/dt`` (z-y-x Euler angles).

    Parameters
    ----------
    euler : ndarray, shape (..., 3)
        Roll, pitch, yaw, rad.

    Returns
    -------
    ndarray, shape (..., 3, 3)
        Columns: ``Rz(yaw) Ry(pitch) x``, ``Rz(yaw) y``, ``z``. A small rotation ``phi^n`` of the
        body relative to n changes the Euler angles by ``E^-1 phi^n``.
    """
    e = np.asarray(euler, dtype=float)
    th, ps = e[..., 1], e[..., 2]
    E = np.zeros((*e.shape[:-1], 3, 3))
    E[..., 0, 0] = np.cos(ps) * np.cos(th)
    E[..., 1, 0] = np.sin(ps) * np.cos(th)
    E[..., 2, 0] = -np.sin(th)
    E[..., 0, 1] = -np.sin(ps)
    E[..., 1, 1] = np.cos(ps)
    E[..., 2, 2] = 1.0
    return E


def system_matrices(
    earth: EarthModel,
    lat: FloatArray,
    alt: FloatArray,
    alpha: FloatArray,
    vel_c: FloatArray,
    f_c: FloatArray,
    vertical: VerticalChannel,
) -> FloatArray:
    """Error-dynamics matrices ``F`` (psi-angle model, wander frame) at given truth states.

    Parameters
    ----------
    earth : EarthModel
    lat, alt, alpha : ndarray, shape (K,)
        Truth latitude (rad), altitude (m), wander angle (rad).
    vel_c : ndarray, shape (K, 3)
        Truth ground velocity in c, m/s.
    f_c : ndarray, shape (K, 3)
        Truth specific force in c, m/s^2.
    vertical : VerticalChannel
        Gains ``k1, k2, k3`` of the baro-damped vertical channel (reference altitude = truth).

    Returns
    -------
    ndarray, shape (K, 11, 11)
        ``d x / dt = F x + inputs`` for the layout of :data:`linerr.errormodel.STATE_LAYOUT`:

        - ``psi' = -w_ic x psi - C_c_b eps``
        - ``dv' = f x psi - (2 w_ie + w_ec) x dv + dg(dtheta, alt) + C_c_b nabla
          + (k2 alt + x3) z``
        - ``dtheta' = K (dv + V x dtheta) + (dK/dh) V alt - w_ec x dtheta``
        - ``alt' = -dv_z - (V x dtheta)_z - k1 alt`` ; ``x3' = k3 alt``
    """
    lat = np.asarray(lat, dtype=float)
    alt = np.asarray(alt, dtype=float)
    alpha = np.asarray(alpha, dtype=float)
    V = np.asarray(vel_c, dtype=float)
    f = np.asarray(f_c, dtype=float)
    K = lat.shape[0]
    Cnc = _C_n_c(alpha)  # c -> n
    Ccn = np.swapaxes(Cnc, -1, -2)
    R_N, R_E = earth.radii(lat)
    R_N = np.asarray(R_N, dtype=float)
    R_E = np.asarray(R_E, dtype=float)
    cL, sL = np.cos(lat), np.sin(lat)
    tL = sL / cL
    W = earth.rate
    w_ie_n = np.stack([W * cL, np.zeros(K), -W * sL], axis=-1)
    w_ie = np.einsum("kij,kj->ki", Ccn, w_ie_n)
    # transport-rate matrix: w_ec^c = Kc v^c
    Kn = np.zeros((K, 3, 3))
    Kn[:, 0, 1] = 1.0 / (R_E + alt)
    Kn[:, 1, 0] = -1.0 / (R_N + alt)
    dKn = np.zeros((K, 3, 3))
    dKn[:, 0, 1] = -1.0 / (R_E + alt) ** 2
    dKn[:, 1, 0] = 1.0 / (R_N + alt) ** 2
    Kc = Ccn @ Kn @ Cnc
    dKc = Ccn @ dKn @ Cnc
    w_ec = np.einsum("kij,kj->ki", Kc, V)
    w_ic = w_ie + w_ec
    # gravity: local components and their derivatives with latitude and altitude
    g_n = earth.gravity_n(lat, alt)
    dg_dlat = (earth.gravity_n(lat + _DLAT, alt) - earth.gravity_n(lat - _DLAT, alt)) / (2 * _DLAT)
    dg_dh = (earth.gravity_n(lat, alt + _DALT) - earth.gravity_n(lat, alt - _DALT)) / (2 * _DALT)
    g_c = np.einsum("kij,kj->ki", Ccn, g_n)
    row_lat = -Cnc[:, 1, :]  # d lat = row_lat . dtheta
    row_alpha = Cnc[:, 2, :] + tL[:, None] * Cnc[:, 0, :]  # d alpha = row_alpha . dtheta
    zhat = np.array([0.0, 0.0, 1.0])
    z_cross_g = np.cross(zhat, g_c)

    F = np.zeros((K, N_STATES, N_STATES))
    F[:, 0:3, 0:3] = -_skew(w_ic)
    F[:, 3:6, 0:3] = _skew(f)
    F[:, 3:6, 3:6] = -_skew(2.0 * w_ie + w_ec)
    F[:, 3:6, 6:9] = (
        np.einsum("ki,kj->kij", np.einsum("kij,kj->ki", Ccn, dg_dlat), row_lat)
        - np.einsum("ki,kj->kij", z_cross_g, row_alpha)
        - _skew(g_c)
    )
    F[:, 3:6, 9] = np.einsum("kij,kj->ki", Ccn, dg_dh)
    F[:, 5, 9] += vertical.k2
    F[:, 5, 10] = 1.0
    Vx = _skew(V)
    F[:, 6:9, 3:6] = Kc
    F[:, 6:9, 6:9] = Kc @ Vx - _skew(w_ec)
    F[:, 6:9, 9] = np.einsum("kij,kj->ki", dKc, V)
    F[:, 9, 5] = -1.0
    F[:, 9, 6:9] = -Vx[:, 2, :]
    F[:, 9, 9] = -vertical.k1
    F[:, 10, 9] = vertical.k3
    return F


def output_matrices(
    earth: EarthModel,
    lat: FloatArray,
    alt: FloatArray,
    alpha: FloatArray,
    vel_c: FloatArray,
    euler: FloatArray,
) -> FloatArray:
    """Output matrices ``H`` mapping the error state to :data:`LINEAR_OUTPUTS`.

    Parameters
    ----------
    earth : EarthModel
    lat, alt, alpha : ndarray, shape (K,)
        Truth latitude (rad), altitude (m), wander angle (rad).
    vel_c : ndarray, shape (K, 3)
        Truth velocity in c, m/s.
    euler : ndarray, shape (K, 3)
        Truth roll, pitch, yaw, rad.

    Returns
    -------
    ndarray, shape (K, 14, 11)
        Rows ``roll, pitch, yaw`` (rad), ``v_north, v_east, v_up`` (m/s), ``lat, lon`` (rad),
        ``alt`` (m), ``north, east`` (m, ground distance), ``att_n, att_e, att_d`` (rad). With
        ``dtheta^n = C_n_c dtheta``: ``dlat = -dtheta^n_E``, ``dlon = dtheta^n_N / cos L``,
        ``dalpha = dtheta^n_D + tan L dtheta^n_N``; attitude-error vector
        ``phi = C_n_c psi + dtheta^n - dalpha z`` (``C_n_b(nav) = (I - [phi x]) C_n_b``, the
        navigator's attitude taken relative to its own computed local-level frame); Euler errors
        ``-E^-1 phi``, NaN where the truth ``|pitch| > EULER_PITCH_LIMIT`` (89 deg); NED velocity
        errors ``C_n_c (dv + V x dtheta - dalpha V x z)``.
    """
    lat = np.asarray(lat, dtype=float)
    alt = np.asarray(alt, dtype=float)
    K = lat.shape[0]
    Cnc = _C_n_c(np.asarray(alpha, dtype=float))
    V = np.asarray(vel_c, dtype=float)
    R_N, R_E = earth.radii(lat)
    cL, sL = np.cos(lat), np.sin(lat)
    tL = sL / cL
    row_alpha = Cnc[:, 2, :] + tL[:, None] * Cnc[:, 0, :]
    S = np.empty((K, 3, 3))  # dtheta^n - dalpha z
    S[:, 0, :] = Cnc[:, 0, :]
    S[:, 1, :] = Cnc[:, 1, :]
    S[:, 2, :] = -tL[:, None] * Cnc[:, 0, :]
    euler = np.asarray(euler, dtype=float)
    singular = np.abs(euler[:, 1]) > EULER_PITCH_LIMIT
    # E^-1 only where it is well conditioned; NaN rows elsewhere (the kernels form every output
    # from its own row, so the NaN stays in the Euler outputs)
    safe = np.where(singular[:, None], 0.0, euler)
    Einv = np.linalg.inv(euler_rate_matrix(safe))
    Einv[singular] = np.nan
    H = np.zeros((K, len(LINEAR_OUTPUTS), N_STATES))
    H[:, 11:14, 0:3] = Cnc
    H[:, 11:14, 6:9] = S
    H[:, 0:3, :] = -Einv @ H[:, 11:14, :]
    Vx = _skew(V)
    Vxz = Vx[:, :, 2]  # V x z
    H[:, 3:6, 3:6] = Cnc
    H[:, 3:6, 6:9] = Cnc @ (Vx - np.einsum("ki,kj->kij", Vxz, row_alpha))
    H[:, 5, :] *= -1.0  # v_up = -v_down
    H[:, 6, 6:9] = -Cnc[:, 1, :]
    H[:, 7, 6:9] = Cnc[:, 0, :] / cL[:, None]
    H[:, 8, 9] = 1.0
    H[:, 9, 6:9] = -(np.asarray(R_N) + alt)[:, None] * Cnc[:, 1, :]
    H[:, 10, 6:9] = (np.asarray(R_E) + alt)[:, None] * Cnc[:, 0, :]
    return H


def _init_map(
    earth: EarthModel, lat: float, alt: float, alpha: float, vel_c: FloatArray, euler: FloatArray
) -> FloatArray:
    """Initial state per unit initial-condition error (11, 9), columns :data:`INIT_SOURCES`."""
    Cnc = _C_n_c(np.array(alpha))
    Ccn = Cnc.T
    R_N, R_E = earth.radii(lat)
    tL = math.tan(lat)
    E = euler_rate_matrix(np.asarray(euler, dtype=float))
    Vx = _skew(np.asarray(vel_c, dtype=float))
    X0 = np.zeros((N_STATES, len(INIT_SOURCES)))
    # position columns: dtheta^n from north / east ground errors, dalpha(0) = 0
    dth_n = np.zeros((3, 3))  # columns: north, east, alt
    dth_n[1, 0] = -1.0 / (float(R_N) + alt)
    dth_n[0, 1] = 1.0 / (float(R_E) + alt)
    dth_n[2, 1] = -tL / (float(R_E) + alt)
    dth = Ccn @ dth_n
    X0[6:9, 6:9] = dth
    X0[9, 8] = 1.0
    # attitude: psi^n = -E de - dtheta^n
    X0[0:3, 0:3] = Ccn @ (-E)
    X0[0:3, 6:9] = -Ccn @ dth_n
    # velocity: dv = C_c_n dv^n - V x dtheta ; up = -down
    X0[3:6, 3:6] = Ccn @ np.diag([1.0, 1.0, -1.0])
    X0[3:6, 6:9] = -Vx @ dth
    return X0


def _series_weights(order: int) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The weights of ``A^p``, ``p = 0 .. order``, in ``Phi``, ``G0`` and ``T G1``
    (:func:`_series`)."""
    c = [
        1.0 / (2.0 * math.factorial(p + 1)) - 1.0 / (math.factorial(p) * (p + 2))
        for p in range(order + 1)
    ]
    w_phi = np.array([1.0 / math.factorial(p) for p in range(order + 1)])
    w_g0 = np.array([1.0 / math.factorial(p + 1) + 6.0 * c[p] for p in range(order + 1)])
    w_g1 = np.array([-12.0 * c[p] for p in range(order + 1)])
    return w_phi, w_g0, w_g1


def _series(A: FloatArray, n_cols: int = 6) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Batched ``Phi = exp(A)`` and the moment input matrices ``G0``, ``T G1``.

    With ``c_p = 1 / (2 (p+1)!) - 1 / (p! (p+2))``: ``G0 = sum_p (1/(p+1)! + 6 c_p) A^p`` and
    ``T G1 = -12 sum_p c_p A^p``, so that the state at the step end due to an input with
    zeroth and first moments ``m0 = sum u``, ``m1 = sum tau u`` (``tau`` time to the step end) is
    ``G0 m0 + G1 m1``, exact when the input rate varies linearly within the step. Only the
    first ``n_cols`` columns of ``G0`` and ``T G1`` are formed (inputs enter psi and dv only).
    The series runs to ``A^8`` (:func:`linerr.errormodel._kernels.series_matrices`).
    """
    K, n = A.shape[0], A.shape[-1]
    nc = min(n, n_cols)
    w_phi, w_g0, w_g1 = _series_weights(_SERIES_ORDER)
    Phi, G0, TG1 = np.empty((K, n, n)), np.empty((K, n, nc)), np.empty((K, n, nc))
    kernel("series_matrices")(np.ascontiguousarray(A, dtype=float), w_phi, w_g0, w_g1, Phi, G0, TG1)
    return Phi, G0, TG1


@dataclass(frozen=True)
class ErrorModel:
    """The discretized linear error model along one trajectory.

    Attributes
    ----------
    earth : EarthModel
    vertical : VerticalChannel
        Vertical-channel gains (reference altitude = truth altitude).
    sensor_rate, output_rate : float
        Hz. The propagation step is ``step = 1 / output_rate`` and holds ``samples_per_step``
        sensor intervals.
    samples_per_step : int
    time : ndarray, shape (K+1,)
        Output / propagation instants, s (``time[0]`` is the trajectory start).
    F : ndarray, shape (K, 11, 11)
        Error dynamics on each step (truth at the step midpoint, mean specific force).
    Phi : ndarray, shape (K, 11, 11)
        ``exp(F_k T)``.
    G0, G1 : ndarray, shape (K, 11, 6)
        Moment input matrices (columns: the psi and dv rows that inputs enter), see
        :func:`linerr.propagate.propagate`.
    H : ndarray, shape (K+1, 14, 11)
        Output matrices at ``time`` (rows :data:`LINEAR_OUTPUTS`).
    init_map : ndarray, shape (11, 9)
        Initial state per unit initial-condition error (columns :data:`INIT_SOURCES`).
    f_mean_c : ndarray, shape (K, 3)
        Mean truth specific force in c over each step, m/s^2.
    C_c_b : ndarray, shape (K+1, 3, 3)
        Truth body-to-c matrix at ``time``.
    Mg, Ma : ndarray, shape (N, 3, 3)
        Per-sample rotations of gyro / accelerometer error increments into c
        (``C_c_b J_l(dtheta)`` and the mid-interval attitude).
    dv_c : ndarray, shape (N, 3)
        Truth velocity increments in c, m/s.
    n_samples : int
        Sensor intervals used (``K * samples_per_step``).
    """

    earth: EarthModel
    vertical: VerticalChannel
    sensor_rate: float
    output_rate: float
    samples_per_step: int
    time: FloatArray
    F: FloatArray
    Phi: FloatArray
    G0: FloatArray
    G1: FloatArray
    H: FloatArray
    init_map: FloatArray
    f_mean_c: FloatArray
    C_c_b: FloatArray
    Mg: FloatArray
    Ma: FloatArray
    dv_c: FloatArray
    n_samples: int

    @property
    def step(self) -> float:
        """Propagation step, s."""
        return self.samples_per_step / self.sensor_rate

    @property
    def n_steps(self) -> int:
        """Number of propagation steps K."""
        return int(self.F.shape[0])


def used_samples(n_intervals: int, sensor_rate: float, output_rate: Any) -> int:
    """Sensor intervals the model uses: whole output steps (the last partial one is dropped).

    Parameters
    ----------
    n_intervals : int
        Sensor intervals of the trajectory.
    sensor_rate, output_rate : float
        Hz; the output rate must divide the sensor rate.

    Returns
    -------
    int

    Raises
    ------
    LinerrError
        For a rate that does not divide the sensor rate or fewer intervals than one step.
    """
    m = _ratio(float(sensor_rate), output_rate)
    if n_intervals // m < 1:
        raise LinerrError(
            f"trajectory has {n_intervals} sensor intervals, fewer than one output step "
            f"({m} intervals at output_rate = {output_rate!r} Hz)"
        )
    return (n_intervals // m) * m


def _ratio(sensor_rate: float, output_rate: Any) -> int:
    if not (
        isinstance(output_rate, int | float) and math.isfinite(output_rate) and output_rate > 0
    ):
        raise LinerrError(
            f"output_rate = {output_rate!r} Hz is not allowed; it must be a positive number"
        )
    r = sensor_rate / float(output_rate)
    n = round(r)
    if n < 1 or abs(r - n) > _RATE_RTOL * max(r, 1.0):
        raise LinerrError(
            f"output_rate = {output_rate!r} Hz is not allowed; it must divide the sensor rate "
            f"{sensor_rate!r} Hz a whole number of times (ratio {r:.6g})"
        )
    return int(n)


def _mid(arr: FloatArray, start: NDArray[np.int64], m: int) -> FloatArray:
    """Values at the step midpoints from sample-instant values."""
    if m % 2 == 0:
        return np.asarray(arr[start + m // 2], dtype=float)
    return np.asarray(0.5 * (arr[start + m // 2] + arr[start + m // 2 + 1]), dtype=float)


def build_error_model(
    trajectory: TrajectoryLike,
    *,
    output_rate: float = DEFAULT_OUTPUT_RATE,
    vertical: VerticalChannel | None = None,
) -> ErrorModel:
    """Discretize the linear error model along a trajectory.

    Parameters
    ----------
    trajectory : Trajectory
        Truth and exact increments (``linerr.profile.generate_trajectory``).
    output_rate : float
        Propagation and output rate, Hz (default 1 Hz); must divide the sensor rate. The inputs
        are always integrated at the sensor rate, whatever this rate.
    vertical : VerticalChannel, optional
        Vertical-channel gains; default a triple pole at -1/100 s (the simulator's default).

    Returns
    -------
    ErrorModel

    Raises
    ------
    LinerrError
        For a rate that does not divide the sensor rate or a trajectory shorter than one step.
    """
    earth = trajectory.earth
    sensor_rate = float(trajectory.sensor_rate)
    m = _ratio(sensor_rate, output_rate)
    dtheta = np.ascontiguousarray(trajectory.delta_theta, dtype=float)
    dv = np.ascontiguousarray(trajectory.delta_v, dtype=float)
    n = used_samples(dtheta.shape[0], sensor_rate, output_rate)
    n_steps = n // m
    vc = default_vertical(earth) if vertical is None else vertical
    dt = 1.0 / sensor_rate
    T = m * dt
    quat = np.ascontiguousarray(trajectory.quat_nb[: n + 1], dtype=float)
    wander = np.ascontiguousarray(trajectory.wander[: n + 1], dtype=float)
    # the frames are allocated here, not in the kernel: numpy asks for transparent huge pages
    # on large arrays, and a kernel's own allocation does not
    Mg, Ma, dvc = np.empty((n, 3, 3)), np.empty((n, 3, 3)), np.empty((n, 3))
    kernel("sample_frames")(quat, wander, dtheta[:n], dv[:n], Mg, Ma, dvc)

    lat = np.asarray(trajectory.lat, dtype=float)
    alt = np.asarray(trajectory.alt, dtype=float)
    vel_n = np.asarray(trajectory.vel_n, dtype=float)
    start = np.arange(n_steps) * m
    bounds = np.arange(n_steps + 1) * m

    f_mean = dvc.reshape(n_steps, m, 3).sum(axis=1) / T
    lat_m = _mid(lat, start, m)
    alt_m = _mid(alt, start, m)
    alpha_m = _mid(wander, start, m)
    vn_m = _mid(vel_n, start, m)
    vc_m = np.einsum("kji,kj->ki", _C_n_c(alpha_m), vn_m)
    F = system_matrices(earth, lat_m, alt_m, alpha_m, vc_m, f_mean, vc)
    Phi, G0, TG1 = _series(F * T)

    lat_b = lat[bounds]
    alt_b = alt[bounds]
    alpha_b = wander[bounds]
    Cnc_b = _C_n_c(alpha_b)
    vc_b = np.einsum("kji,kj->ki", Cnc_b, vel_n[bounds])
    euler_b = np.asarray(trajectory.euler, dtype=float)[bounds]
    H = output_matrices(earth, lat_b, alt_b, alpha_b, vc_b, euler_b)
    init_map = _init_map(
        earth, float(lat_b[0]), float(alt_b[0]), float(alpha_b[0]), vc_b[0], euler_b[0]
    )

    from linerr.attitude import dcm_from_quat

    C_c_b = np.swapaxes(Cnc_b, -1, -2) @ dcm_from_quat(quat[bounds])
    time = np.asarray(trajectory.time, dtype=float)[bounds]
    from linerr.health import check_dcm, check_finite

    check_finite(F, "error dynamics F", time[:-1])
    check_finite(Phi, "state transition Phi", time[1:])
    check_dcm(C_c_b, "truth attitude DCM C_c_b", time)
    return ErrorModel(
        earth=earth,
        vertical=vc,
        sensor_rate=sensor_rate,
        output_rate=sensor_rate / m,
        samples_per_step=m,
        time=time,
        F=F,
        Phi=np.ascontiguousarray(Phi),
        G0=np.ascontiguousarray(G0),
        G1=np.ascontiguousarray(TG1 / T),
        H=np.ascontiguousarray(H),
        init_map=init_map,
        f_mean_c=f_mean,
        C_c_b=C_c_b,
        Mg=Mg,
        Ma=Ma,
        dv_c=dvc,
        n_samples=n,
    )
