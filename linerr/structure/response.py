"""Modal response along a trajectory and the increments the bent instruments sense.

1. Loads: the body specific force change from its value at t = 0 (the structure is at rest in
   its start trim, whose static 1-g shape belongs to the installation alignment) and the body
   angular accelerations, on a fine grid of ``substeps`` points per sensor interval (the
   angular acceleration by 8th-order differences of the grid's rates where they are smooth,
   by a +-1e-4 s central difference of the truth at maneuver kinks and the ends).
2. Each mode's python-control state space is sampled with a first-order hold at the fine step
   (exact for a piecewise-linear modal force) and run as its state-space recursion (every mode
   in one compiled pass), giving ``eta``, ``eta_dot`` and ``eta_ddot`` on the fine grid.
3. At a station the modes give the instrument frame's rotation relative to the body
   ``beta = (0, sum slope*eta [long], -sum slope*eta [lat])`` and its displacement
   ``u = (0, sum phi*eta [lat], sum phi*eta [long])`` (body axes, FRD).
4. Sensed rate and specific force (``coupling="kinematic"``, the physical default)::

       omega_s = C_s_b omega_b + beta_dot - beta x beta_dot / 2
       f_s     = C_s_b (f_b + alpha x r + omega x (omega x r) + 2 omega x u_dot + u_ddot)

   with ``C_s_b = exp(-[beta x])``, ``r = r0 + u`` and ``r0`` the rigid lever arm from the
   reference point; ``coupling="additive"`` (the thesis's "rigid-body motion plus bending")
   drops ``C_s_b`` and the ``beta x beta_dot`` term.
5. Increments: the exact rigid increments of the trajectory plus ``Delta beta`` and
   ``Delta u_dot`` (exact, from the samples) plus the Simpson integral over the fine grid of the
   remaining (product) terms, point by point in one compiled pass
   (:func:`linerr.structure._kernels.station_increments`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import control
import numpy as np
from numpy.typing import NDArray

from linerr._native import kernel
from linerr.errors import LinerrError
from linerr.structure.modes import (
    DEFAULT_STRUCTURE,
    ModeSpec,
    StructureSpec,
    modal_force_coefficients,
    mode_system,
)

__all__ = [
    "COUPLINGS",
    "DEFAULT_SUBSTEPS",
    "ModalResponse",
    "SensorIncrements",
    "StructuralModel",
    "modal_response",
    "sensed_rates",
    "sensor_increments",
    "sensor_motion",
]

FloatArray = NDArray[np.float64]

COUPLINGS: tuple[str, ...] = ("kinematic", "additive")
"""How bending enters the instruments (see the module docstring)."""

DEFAULT_SUBSTEPS = 8
"""Fine-grid points per sensor interval (even, for Simpson's rule)."""

_DIFF_STEP = 1e-4  # s, central-difference step for the angular acceleration at a kink
# rad/s^2: agreement of the 4th-, 6th- and 8th-order grid differences that makes a point smooth
# (grid-difference rounding is ~1e-12 at the thesis mission's roll rates)
_GRID_DIFF_TOL = 1e-11


def _readonly(a: Any) -> FloatArray:
    """A read-only float array: ``a`` itself when nothing can write to it (read-only, and owning
    its data or a view of a read-only array that does: built here and frozen), else a frozen
    copy."""
    if isinstance(a, np.ndarray) and a.dtype == np.float64 and not a.flags.writeable:
        base = a.base
        if base is None or (
            isinstance(base, np.ndarray) and base.flags.owndata and not base.flags.writeable
        ):
            return a
    arr = np.array(a, dtype=float)
    arr.flags.writeable = False
    return arr


def _frozen(a: FloatArray) -> FloatArray:
    """``a`` (an array made here) made read-only in place, so that :func:`_readonly` keeps it."""
    arr = a if a.flags.owndata else a.copy()
    arr.flags.writeable = False
    return arr


@dataclass(frozen=True)
class ModalResponse:
    """Modal coordinates on the fine grid.

    Attributes
    ----------
    spec : StructureSpec
    sensor_rate : float
        Hz.
    substeps : int
        Fine points per sensor interval.
    time : ndarray, shape (N*substeps + 1,)
        Fine grid, s.
    eta, eta_dot, eta_ddot : ndarray, shape (n_time, n_modes)
        Modal coordinates (m, m/s, m/s^2), columns in ``spec.modes`` order.
    loads : dict of str to ndarray
        Load inputs on the fine grid: ``f_y``, ``f_z`` (change from t = 0, m/s^2), ``p_dot``,
        ``q_dot``, ``r_dot`` (rad/s^2).
    omega_b, alpha_b, f_b : ndarray, shape (n_time, 3)
        Rigid body rate, angular acceleration and specific force at the fine points.
    """

    spec: StructureSpec
    sensor_rate: float
    substeps: int
    time: FloatArray
    eta: FloatArray
    eta_dot: FloatArray
    eta_ddot: FloatArray
    loads: dict[str, FloatArray] = field(repr=False)
    omega_b: FloatArray = field(repr=False)
    alpha_b: FloatArray = field(repr=False)
    f_b: FloatArray = field(repr=False)

    def __post_init__(self) -> None:
        for a in ("time", "eta", "eta_dot", "eta_ddot", "omega_b", "alpha_b", "f_b"):
            object.__setattr__(self, a, _readonly(getattr(self, a)))
        object.__setattr__(self, "loads", {k: _readonly(v) for k, v in self.loads.items()})

    @property
    def n_samples(self) -> int:
        """Sensor intervals N."""
        return (self.time.shape[0] - 1) // self.substeps


def _sampled_modes(modes: tuple[ModeSpec, ...], h: float) -> tuple[FloatArray, ...]:
    """Every mode's python-control state space sampled with a first-order hold at ``h`` s.

    Returns
    -------
    A, B, C, D : ndarray, shapes (n_modes, 2, 2), (n_modes, 2), (n_modes, 3, 2), (n_modes, 3)
    """
    nm = len(modes)
    A = np.empty((nm, 2, 2))
    B = np.empty((nm, 2))
    C = np.empty((nm, 3, 2))
    D = np.empty((nm, 3))
    for j, mode in enumerate(modes):
        sysd = control.sample_system(mode_system(mode), h, method="foh")
        A[j] = np.asarray(sysd.A, dtype=float)
        B[j] = np.asarray(sysd.B, dtype=float)[:, 0]
        C[j] = np.asarray(sysd.C, dtype=float)
        D[j] = np.asarray(sysd.D, dtype=float)[:, 0]
    return A, B, C, D


def run_mode(mode: ModeSpec, force: FloatArray, h: float) -> FloatArray:
    """Response of one mode at rest at t = 0 to a modal force sampled every ``h`` s.

    First-order hold (exact for a force linear between the samples) through python-control's
    :func:`control.sample_system`, run as the discrete state-space recursion
    (:func:`linerr.structure._kernels.mode_recursion`).

    Parameters
    ----------
    mode : ModeSpec
    force : ndarray, shape (n,)
        Modal force, m/s^2; ``force[0]`` must be 0 (rest).
    h : float
        Sample step, s.

    Returns
    -------
    ndarray, shape (n, 3)
        ``eta``, ``eta_dot``, ``eta_ddot``.
    """
    A, B, C, D = _sampled_modes((mode,), h)
    q = np.ascontiguousarray(np.asarray(force, dtype=float).reshape(1, -1))
    out = np.empty((3, q.shape[1], 1))
    index = np.zeros((1, 1), dtype=np.intp)
    n_terms = np.ones(1, dtype=np.intp)
    kernel("mode_recursion")(q, index, np.ones((1, 1)), n_terms, A, B, C, D, out[0], out[1], out[2])
    return np.ascontiguousarray(out[:, :, 0].T)


def _truth_rates(
    trajectory: Any, t: FloatArray, h: float
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Body rate, angular acceleration and specific force at the uniform grid ``t`` (step ``h``
    s; the last point may be clipped to the trajectory's end)."""
    if not hasattr(trajectory, "evaluate"):
        raise LinerrError(
            "structural modes need a trajectory with evaluate(t) (linerr.profile.Trajectory); "
            f"got {type(trajectory).__name__}"
        )
    t_end = float(trajectory.time[-1])
    # the truth model's rates alone when it has them (same values, no attitude / position
    # outputs), else the full state
    model_rates = getattr(getattr(trajectory, "model", None), "rates", None)

    def rates(tt: FloatArray) -> tuple[FloatArray, FloatArray]:
        if model_rates is not None:
            w_, f_ = model_rates(tt)
        else:
            s = trajectory.evaluate(tt)
            w_, f_ = s.omega_ib_b, s.f_b
        return np.asarray(w_, dtype=float), np.asarray(f_, dtype=float)

    w, f = rates(t)
    # angular acceleration: the 8th-order central difference of the grid's own rates where the
    # 4th, 6th and 8th orders agree (smooth rates); at the other points (a kink in the maneuver
    # within four fine steps, the ends) the central difference over +-_DIFF_STEP s of two more
    # truth evaluations
    w = np.ascontiguousarray(w)
    alpha = np.empty_like(w)
    ok = np.empty(w.shape[0], dtype=np.bool_)
    kernel("grid_derivative")(w, h, _GRID_DIFF_TOL, alpha, ok)
    bad = np.flatnonzero(~ok)
    if bad.size:
        tb = t[bad]
        e = _DIFF_STEP
        tp = np.minimum(tb + e, t_end)
        tm = np.maximum(tb - e, 0.0)
        wp = rates(tp)[0]
        wm = rates(tm)[0]
        alpha[bad] = (wp - wm) / (tp - tm)[:, None]
    return w, alpha, f


def modal_response(
    trajectory: Any,
    spec: StructureSpec = DEFAULT_STRUCTURE,
    *,
    substeps: int = DEFAULT_SUBSTEPS,
) -> ModalResponse:
    """Excite every mode with the trajectory's maneuver loads.

    Parameters
    ----------
    trajectory : Trajectory
        Needs ``time``, ``sensor_rate`` and ``evaluate(t)`` (``linerr.profile.Trajectory``).
    spec : StructureSpec, optional
        Default :data:`DEFAULT_STRUCTURE`.
    substeps : int, optional
        Fine points per sensor interval (even, >= 2); default :data:`DEFAULT_SUBSTEPS`.

    Returns
    -------
    ModalResponse

    Raises
    ------
    LinerrError
        For an odd or too small ``substeps`` or a trajectory without ``evaluate``.
    """
    if not isinstance(substeps, int) or substeps < 2 or substeps % 2:
        raise LinerrError(f"substeps = {substeps!r} is not allowed; use an even integer >= 2")
    rate = float(trajectory.sensor_rate)
    n = int(np.asarray(trajectory.time).shape[0]) - 1
    h = 1.0 / (rate * substeps)
    t: FloatArray = np.arange(n * substeps + 1, dtype=np.float64) * h
    t[-1] = min(t[-1], float(trajectory.time[-1]))
    w, alpha, f = _truth_rates(trajectory, t, h)
    # the loads, as the rows of one array (the recursion's input)
    keys = ("f_y", "f_z", "p_dot", "q_dot", "r_dot")
    stacked = np.empty((len(keys), t.shape[0]))
    for i, (src, col) in enumerate(((f, 1), (f, 2), (alpha, 0), (alpha, 1), (alpha, 2))):
        np.subtract(src[:, col], src[0, col], out=stacked[i])
    stacked.flags.writeable = False
    loads = {key: stacked[i] for i, key in enumerate(keys)}
    # every mode's force Q = sum coef * load (in the coefficients' order) and its recursion,
    # in one compiled pass over the grid
    nm = len(spec.modes)
    coefs = [modal_force_coefficients(spec, mode) for mode in spec.modes]
    width = max((len(c) for c in coefs), default=0)
    load_index = np.zeros((nm, max(width, 1)), dtype=np.intp)
    load_coef = np.zeros((nm, max(width, 1)))
    n_terms = np.zeros(nm, dtype=np.intp)
    for j, coef in enumerate(coefs):
        n_terms[j] = len(coef)
        for i, (key, c) in enumerate(coef.items()):
            load_index[j, i] = keys.index(key)
            load_coef[j, i] = c
    A, B, C, D = _sampled_modes(spec.modes, h)
    eta, eta_d, eta_dd = (np.empty((t.shape[0], nm)) for _ in range(3))
    kernel("mode_recursion")(
        stacked, load_index, load_coef, n_terms, A, B, C, D, eta, eta_d, eta_dd
    )
    return ModalResponse(
        spec=spec,
        sensor_rate=rate,
        substeps=substeps,
        time=_frozen(t),
        eta=_frozen(eta),
        eta_dot=_frozen(eta_d),
        eta_ddot=_frozen(eta_dd),
        loads=loads,
        omega_b=_frozen(w),
        alpha_b=_frozen(alpha),
        f_b=_frozen(f),
    )


def _station_coefficients(
    spec: StructureSpec, x: float
) -> tuple[NDArray[np.intp], FloatArray, NDArray[np.intp], FloatArray]:
    """Per mode at station ``x`` (m): rotation axis and coefficient (slope, 1/m), displacement
    axis and coefficient (shape value)."""
    nm = len(spec.modes)
    rot_axis = np.empty(nm, dtype=np.intp)
    disp_axis = np.empty(nm, dtype=np.intp)
    rot_coef = np.empty(nm)
    disp_coef = np.empty(nm)
    for j, mode in enumerate(spec.modes):
        phi, slope = spec.shape_at(mode, x)
        if mode.plane == "longitudinal":
            ia, sa, iu = 1, 1.0, 2  # pitch slope: theta_y = +d w / d station
        else:
            ia, sa, iu = 2, -1.0, 1  # yaw slope: psi = -d v / d station
        rot_axis[j], rot_coef[j] = ia, sa * slope
        disp_axis[j], disp_coef[j] = iu, phi
    return rot_axis, rot_coef, disp_axis, disp_coef


def sensor_motion(
    response: ModalResponse, station: float
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray]:
    """Instrument-frame rotation and displacement at a station, on the fine grid.

    Parameters
    ----------
    response : ModalResponse
    station : float
        Sensor station, m aft of the nose.

    Returns
    -------
    beta, beta_dot : ndarray, shape (n_time, 3)
        Rotation vector of the instrument frame relative to the body (rad) and its rate.
    u, u_dot, u_ddot : ndarray, shape (n_time, 3)
        Elastic displacement of the instruments in body axes (m) and its derivatives.
    """
    spec = response.spec
    x = spec.check_station(station)
    rot_axis, rot_coef, disp_axis, disp_coef = _station_coefficients(spec, x)
    return kernel("modal_sum")(
        np.ascontiguousarray(response.eta),
        np.ascontiguousarray(response.eta_dot),
        np.ascontiguousarray(response.eta_ddot),
        rot_axis,
        rot_coef,
        disp_axis,
        disp_coef,
    )


def _simpson_weights(m: int, h: float) -> FloatArray:
    """Composite Simpson weights of one block of ``m`` (even) fine steps of ``h`` s, (m+1,)."""
    w = np.ones(m + 1)
    w[1:-1:2] = 4.0
    w[2:-1:2] = 2.0
    w *= h / 3.0
    return w


@dataclass(frozen=True)
class SensorIncrements:
    """Extra increments the bent instruments sense at one station (sensed minus rigid).

    Attributes
    ----------
    station : float
        m aft of the nose.
    coupling : str
    dtheta_first, dv_first : ndarray, shape (N, 3)
        First-order part (linear in the modal coordinates): rad, m/s.
    dtheta_second, dv_second : ndarray, shape (N, 3)
        The rest (products of two vibration quantities), rad, m/s.
    beta, u : ndarray, shape (N+1, 3)
        Instrument rotation (rad) and displacement (m) at the sensor instants.
    u_dot : ndarray, shape (N+1, 3)
        Instrument elastic velocity at the sensor instants, m/s.
    """

    station: float
    coupling: str
    dtheta_first: FloatArray
    dv_first: FloatArray
    dtheta_second: FloatArray
    dv_second: FloatArray
    beta: FloatArray
    u: FloatArray
    u_dot: FloatArray

    def __post_init__(self) -> None:
        for a in ("dtheta_first", "dv_first", "dtheta_second", "dv_second", "beta", "u", "u_dot"):
            object.__setattr__(self, a, _readonly(getattr(self, a)))

    @property
    def dtheta(self) -> FloatArray:
        """Total extra gyro increments, rad, (N, 3)."""
        out: FloatArray = self.dtheta_first + self.dtheta_second
        return out

    @property
    def dv(self) -> FloatArray:
        """Total extra accelerometer increments, m/s, (N, 3)."""
        out: FloatArray = self.dv_first + self.dv_second
        return out

    def sensed_increments(self, trajectory: Any) -> tuple[FloatArray, FloatArray]:
        """The trajectory's exact rigid increments plus the bending.

        Parameters
        ----------
        trajectory : Trajectory
            The trajectory these increments were computed for.

        Returns
        -------
        delta_theta : ndarray, shape (N, 3)
            Gyro increments, rad.
        delta_v : ndarray, shape (N, 3)
            Accelerometer increments, m/s.
        """
        dth = np.asarray(trajectory.delta_theta, dtype=float)
        dv = np.asarray(trajectory.delta_v, dtype=float)
        if dth.shape != self.dtheta_first.shape:
            raise LinerrError(
                f"structural increments have shape {self.dtheta_first.shape}; the trajectory's "
                f"have {dth.shape} (computed for another trajectory?)"
            )
        return dth + self.dtheta, dv + self.dv


def sensor_increments(
    response: ModalResponse,
    station: float,
    *,
    coupling: str = "kinematic",
    lever_arm: bool = True,
) -> SensorIncrements:
    """Extra gyro and accelerometer increments at a sensor station.

    Parameters
    ----------
    response : ModalResponse
        From :func:`modal_response`.
    station : float
        Sensor station, m aft of the nose.
    coupling : {"kinematic", "additive"}
        ``kinematic``: the instrument axes turn with the local slope (physical);
        ``additive``: rigid rate plus slope rate, rigid specific force plus modal and lever-arm
        acceleration, axes not turned.
    lever_arm : bool
        Include the rigid lever arm from the reference point to the station (default True).

    Returns
    -------
    SensorIncrements
    """
    if coupling not in COUPLINGS:
        raise LinerrError(f"coupling = {coupling!r} is not allowed; use one of {COUPLINGS}")
    spec = response.spec
    x = spec.check_station(station)
    m = response.substeps
    h = 1.0 / (response.sensor_rate * m)
    rot_axis, rot_coef, disp_axis, disp_coef = _station_coefficients(spec, x)
    r0 = np.array([spec.reference_station - x, 0.0, 0.0]) if lever_arm else np.zeros(3)
    # the integrands of the module docstring (step 5) and their Simpson sums, point by point
    # in one compiled pass: first order in eta (and the rigid lever arm, exact as it is)
    # without the exactly-integrated beta_dot and u_ddot; second order = the exact sensed
    # quantities (instrument axes turned by -beta, Rodrigues) minus rigid minus first order
    n = response.n_samples
    dth1, dv1, dth2, dv2 = (np.empty((n, 3)) for _ in range(4))
    beta_s, u_s, ud_s = (np.empty((n + 1, 3)) for _ in range(3))
    kernel("station_increments")(
        np.ascontiguousarray(response.eta),
        np.ascontiguousarray(response.eta_dot),
        np.ascontiguousarray(response.eta_ddot),
        rot_axis,
        rot_coef,
        disp_axis,
        disp_coef,
        np.ascontiguousarray(response.omega_b),
        np.ascontiguousarray(response.alpha_b),
        np.ascontiguousarray(response.f_b),
        r0,
        _simpson_weights(m, h),
        coupling == "kinematic",
        dth1,
        dv1,
        dth2,
        dv2,
        beta_s,
        u_s,
        ud_s,
    )
    return SensorIncrements(
        station=x,
        coupling=coupling,
        dtheta_first=_frozen(dth1),
        dv_first=_frozen(dv1),
        dtheta_second=_frozen(dth2),
        dv_second=_frozen(dv2),
        beta=_frozen(beta_s),
        u=_frozen(u_s),
        u_dot=_frozen(ud_s),
    )


def sensed_rates(
    response: ModalResponse,
    station: float,
    *,
    coupling: str = "kinematic",
    lever_arm: bool = True,
) -> tuple[FloatArray, FloatArray]:
    """Sensed angular rate and specific force on the fine grid (module docstring, step 4).

    Parameters
    ----------
    response : ModalResponse
    station : float
        m aft of the nose.
    coupling : {"kinematic", "additive"}
    lever_arm : bool

    Returns
    -------
    omega_s, f_s : ndarray, shape (n_time, 3)
        rad/s and m/s^2 in instrument axes.
    """
    if coupling not in COUPLINGS:
        raise LinerrError(f"coupling = {coupling!r} is not allowed; use one of {COUPLINGS}")
    spec = response.spec
    x = spec.check_station(station)
    rot_axis, rot_coef, disp_axis, disp_coef = _station_coefficients(spec, x)
    r0 = np.array([spec.reference_station - x, 0.0, 0.0]) if lever_arm else np.zeros(3)
    w_s, f_s = (np.empty((response.time.shape[0], 3)) for _ in range(2))
    kernel("sensed_motion")(
        np.ascontiguousarray(response.eta),
        np.ascontiguousarray(response.eta_dot),
        np.ascontiguousarray(response.eta_ddot),
        rot_axis,
        rot_coef,
        disp_axis,
        disp_coef,
        np.ascontiguousarray(response.omega_b),
        np.ascontiguousarray(response.alpha_b),
        np.ascontiguousarray(response.f_b),
        r0,
        coupling == "kinematic",
        w_s,
        f_s,
    )
    return w_s, f_s


@dataclass(frozen=True)
class StructuralModel:
    """Bending sensed at one instrument station: what :func:`linerr.nav.simulate` takes.

    Attributes
    ----------
    spec : StructureSpec
    station : float or None
        Sensor station, m aft of the nose; None puts the instruments at the reference point.
    coupling : {"kinematic", "additive"}
    lever_arm : bool
    substeps : int
    """

    spec: StructureSpec = DEFAULT_STRUCTURE
    station: float | None = None
    coupling: str = "kinematic"
    lever_arm: bool = True
    substeps: int = DEFAULT_SUBSTEPS

    def __post_init__(self) -> None:
        if self.coupling not in COUPLINGS:
            raise LinerrError(
                f"structure.coupling = {self.coupling!r} is not allowed; use one of {COUPLINGS}"
            )
        if self.station is not None:
            self.spec.check_station(self.station, field_name="structure.station")

    @property
    def sensor_station(self) -> float:
        """The station used, m aft of the nose."""
        return self.spec.reference_station if self.station is None else float(self.station)

    def response(self, trajectory: Any) -> ModalResponse:
        """:func:`modal_response` of this model's structure along a trajectory.

        Parameters
        ----------
        trajectory : Trajectory

        Returns
        -------
        ModalResponse
        """
        return modal_response(trajectory, self.spec, substeps=self.substeps)

    def increments(
        self, trajectory: Any, response: ModalResponse | None = None
    ) -> SensorIncrements:
        """Extra increments at this model's station.

        Parameters
        ----------
        trajectory : Trajectory
        response : ModalResponse, optional
            A precomputed :meth:`response` of the same trajectory (reused, not recomputed).

        Returns
        -------
        SensorIncrements
        """
        resp = self.response(trajectory) if response is None else response
        return sensor_increments(
            resp, self.sensor_station, coupling=self.coupling, lever_arm=self.lever_arm
        )

    def sensed_increments(self, trajectory: Any) -> tuple[FloatArray, FloatArray]:
        """Rigid increments plus bending: the exact increments the instruments sense.

        Parameters
        ----------
        trajectory : Trajectory

        Returns
        -------
        delta_theta : ndarray, shape (N, 3)
            Gyro increments, rad.
        delta_v : ndarray, shape (N, 3)
            Accelerometer increments, m/s.
        """
        return self.increments(trajectory).sensed_increments(trajectory)


def damped_oscillator_step(omega: float, zeta: float, t: FloatArray) -> FloatArray:
    """Closed-form unit-step response of ``x'' + 2 zeta omega x' + omega^2 x = 1`` from rest.

    Parameters
    ----------
    omega : float
        Natural frequency, rad/s.
    zeta : float
        Damping ratio.
    t : ndarray
        Times, s.

    Returns
    -------
    ndarray
        ``x(t)``, shaped like ``t`` (s^2, per unit forcing).
    """
    wd = omega * math.sqrt(1.0 - zeta * zeta)
    e = np.exp(-zeta * omega * t)
    out: FloatArray = (1.0 - e * (np.cos(wd * t) + zeta * omega / wd * np.sin(wd * t))) / omega**2
    return out
