"""Truth trajectory on a rotating earth and exact IMU increments.

Method (``docs/profile.md`` has the derivation and the measured accuracy):

1. Controls ``V, gamma, psi, snap`` are explicit piecewise functions of time (``controls.py``).
2. Attitude is analytic: zero angle of attack and sideslip, so the body x axis is along the
   earth-relative velocity and the Euler angles are ``roll = bank + snap``, ``pitch = gamma``,
   ``yaw = psi`` (bank = coordination bank). ``omega_nb^b`` follows from the analytic Euler rates.
3. NED velocity ``v_n = V (cos g cos psi, cos g sin psi, -sin g)`` and its derivative are analytic.
4. Position (altitude, latitude, longitude and the wander angle) is integrated by piecewise
   spectral (Gauss-Legendre collocation) quadrature: the time axis is cut at every breakpoint of
   ``V, gamma, psi`` and into pieces of at most ``POSITION_STEP`` s; on each piece the rates are
   sampled at ``POSITION_NODES`` Gauss-Legendre nodes and their Legendre interpolant is integrated
   exactly, which gives a dense (polynomial) solution. The latitude rate ``v_N / (R_N(lat) + h)``
   depends on latitude on an ellipsoid; that fixed point is solved by Picard iteration over the
   whole flight (a contraction by ~1e-4 per sweep), to rounding.
5. ``omega_ib^b = omega_nb^b + C_b^n (omega_ie^n + omega_en^n)`` and
   ``f^b = C_b^n (dv_n/dt + (2 omega_ie^n + omega_en^n) x v_n - g_n)`` with the earth model's
   plumb-bob gravity.
6. Increments: Gauss-Legendre quadrature on every sensor interval, split at every breakpoint of
   every control channel, so each sub-interval integrand is analytic: ``INCREMENT_NODES`` nodes
   where a rate changes, fewer (to rounding) where every channel holds its rate
   (:meth:`TruthModel.increments`). Steps 5 and 6 run compiled (:mod:`linerr.profile._kernels`).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field
from typing import Any, NamedTuple, Protocol

import numpy as np
import numpy.polynomial.legendre as npleg
import numpy.typing as npt

from linerr.attitude import dcm_from_euler, quat_from_euler, wrap_angle
from linerr.earth import EarthModel
from linerr.errors import LinerrError
from linerr.frames import earth_rate_n, transport_rate_n
from linerr.profile.atmosphere import mach_from_speed
from linerr.profile.controls import Controls, SegmentSpan, build_controls
from linerr.profile.segments import (
    MAX_DURATION,
    MAX_SAMPLES,
    ProfileSpec,
    check_sample_count,
    reference_gravity,
)

__all__ = [
    "INCREMENT_NODES",
    "MAX_SAMPLES",
    "POSITION_NODES",
    "POSITION_STEP",
    "Trajectory",
    "TrajectoryLike",
    "TruthModel",
    "TruthState",
    "generate_trajectory",
]

FloatArray = npt.NDArray[np.float64]
_Packed = tuple[FloatArray, npt.NDArray[np.intp], FloatArray, FloatArray, int, FloatArray]
"""The truth model as the compiled kernels take it (channels, their lengths, position edges,
position table, series degree, earth constants; see :mod:`linerr.profile._kernels`)."""

POSITION_NODES = 12  # Gauss-Legendre nodes per position piece
POSITION_STEP = 5.0  # s, longest position piece
INCREMENT_NODES = 5  # Gauss-Legendre nodes per increment sub-interval (where the rates change)
_ROUNDING = 1e-17  # relative error bound of the fewer-node rule on calm sub-intervals
_CHUNK = 200_000  # points evaluated at once (memory bound)


class TrajectoryLike(Protocol):
    """What the simulator and the linear model read from a trajectory.

    :class:`Trajectory` is one; so are the synthetic and "light" trajectories of tests and of
    :mod:`linerr.scaleout`. Shapes and units as on :class:`Trajectory` (SI, time first).
    """

    @property
    def earth(self) -> EarthModel: ...

    @property
    def sensor_rate(self) -> float: ...

    @property
    def time(self) -> FloatArray: ...

    @property
    def lat(self) -> FloatArray: ...

    @property
    def lon(self) -> FloatArray: ...

    @property
    def alt(self) -> FloatArray: ...

    @property
    def wander(self) -> FloatArray: ...

    @property
    def vel_n(self) -> FloatArray: ...

    @property
    def quat_nb(self) -> FloatArray: ...

    @property
    def euler(self) -> FloatArray: ...

    @property
    def delta_theta(self) -> FloatArray: ...

    @property
    def delta_v(self) -> FloatArray: ...


class TruthState(NamedTuple):
    """Truth at a set of times (time-first arrays).

    Attributes
    ----------
    t : (n,) s
    lat, lon, alt, wander : (n,) rad, rad, m, rad
    vel_n : (n, 3) m/s NED
    accel_n : (n, 3) m/s^2, time derivative of ``vel_n`` (in the NED frame)
    quat_nb : (n, 4) scalar-first ``q_nb``
    euler : (n, 3) rad, (roll, pitch, yaw) with roll and yaw wrapped to (-pi, pi]
    C_n_b : (n, 3, 3) body-to-NED DCM
    omega_nb_b, omega_ib_b : (n, 3) rad/s body rates relative to NED and to inertial space
    f_b, f_n : (n, 3) m/s^2 specific force in body axes and in NED
    speed, mach, flight_path, heading : (n,) m/s, 1, rad, rad (heading not wrapped)
    bank, snap : (n,) rad, coordination bank and snap-roll angle
    load_factor : (n,) normal load factor ``-f_z^b / g_ref`` (g_ref: gravity at the start point)
    """

    t: FloatArray
    lat: FloatArray
    lon: FloatArray
    alt: FloatArray
    wander: FloatArray
    vel_n: FloatArray
    accel_n: FloatArray
    quat_nb: FloatArray
    euler: FloatArray
    C_n_b: FloatArray
    omega_nb_b: FloatArray
    omega_ib_b: FloatArray
    f_b: FloatArray
    f_n: FloatArray
    speed: FloatArray
    mach: FloatArray
    flight_path: FloatArray
    heading: FloatArray
    bank: FloatArray
    snap: FloatArray
    load_factor: FloatArray


@functools.cache
def _spectral_tables(m: int) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """The ``m``-point Gauss-Legendre nodes ``x`` and weights ``w`` on [-1, 1], and the matrices
    ``A`` (m+1, m): node values -> coefficients of the antiderivative from -1 (Legendre basis),
    and ``Q`` (m, m): node values -> that antiderivative at the nodes. The same for every
    position integral, so computed once (read-only)."""
    x, w = npleg.leggauss(m)
    vinv = np.linalg.inv(npleg.legvander(x, m - 1))
    lint = np.stack([npleg.legint(np.eye(m)[j], lbnd=-1) for j in range(m)], axis=1)
    A = lint @ vinv
    Q = npleg.legvander(x, m) @ A
    for arr in (x, w, A, Q):
        arr.flags.writeable = False
    return x, w, A, Q


@functools.cache
def _power_basis(n_coef: int) -> FloatArray:
    """(n_coef, n_coef): column ``j`` holds the power-series coefficients of the Legendre
    polynomial ``P_j`` (read-only)."""
    to_power = np.zeros((n_coef, n_coef))
    for j in range(n_coef):
        to_power[: j + 1, j] = npleg.leg2poly(np.eye(n_coef)[j])
    to_power.flags.writeable = False
    return to_power


class _Spectral:
    """Piecewise Legendre antiderivatives on Gauss-Legendre nodes."""

    def __init__(self, edges: FloatArray, m: int) -> None:
        self.edges = edges
        self.m = m
        x, w, self.A, self.Q = _spectral_tables(m)
        self.x, self.w = x, w
        a, b = edges[:-1], edges[1:]
        self.mid = 0.5 * (a + b)
        self.half = 0.5 * (b - a)
        self.nodes = self.mid[:, None] + self.half[:, None] * x[None, :]

    def integrate(self, rate: FloatArray, q0: float) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Return (start values (n,), antiderivative coefficients (n, m+1), node values (n, m))."""
        totals = self.half * (rate @ self.w)
        starts = q0 + np.concatenate([[0.0], np.cumsum(totals)[:-1]])
        coefs = (rate @ self.A.T) * self.half[:, None]
        at_nodes = starts[:, None] + (rate @ self.Q.T) * self.half[:, None]
        return starts, coefs, at_nodes

    def locate(self, t: FloatArray) -> tuple[npt.NDArray[np.intp], FloatArray]:
        idx = np.clip(np.searchsorted(self.edges, t, side="right") - 1, 0, len(self.half) - 1)
        y = (t - self.mid[idx]) / self.half[idx]
        basis = np.asarray(npleg.legvander(y, self.m), dtype=np.float64)
        return idx, basis

    @staticmethod
    def value(
        idx: npt.NDArray[np.intp], basis: FloatArray, starts: FloatArray, coefs: FloatArray
    ) -> FloatArray:
        out: FloatArray = starts[idx] + np.einsum("ij,ij->i", basis, coefs[idx])
        return out


@dataclass(frozen=True, eq=False)
class TruthModel:
    """Dense truth: controls plus the integrated position; evaluate anywhere in [0, t_end].

    Attributes
    ----------
    controls : Controls
    earth : EarthModel
    lat0, lon0 : float
        Start position, rad.
    """

    controls: Controls
    earth: EarthModel
    lat0: float
    lon0: float
    _spec: _Spectral = field(repr=False, compare=False)
    _pos: dict[str, tuple[FloatArray, FloatArray]] = field(repr=False, compare=False)
    _packed: _Packed = field(repr=False, compare=False, default=None)  # type: ignore[assignment]
    _legendre: FloatArray = field(repr=False, compare=False, default_factory=lambda: np.zeros(0))

    @classmethod
    def build(cls, controls: Controls, earth: EarthModel, lat0: float, lon0: float) -> TruthModel:
        """Integrate the position along the controls (see the module docstring)."""
        edges = _subdivide(controls.path_breaks(), POSITION_STEP)
        sp = _Spectral(edges, POSITION_NODES)
        tn = sp.nodes
        V = controls.V.evaluate(tn)[0]
        gamma = controls.gamma.evaluate(tn)[0]
        psi = controls.psi.evaluate(tn)[0]
        vN = V * np.cos(gamma) * np.cos(psi)
        vE = V * np.cos(gamma) * np.sin(psi)
        h_s, h_c, h_n = sp.integrate(V * np.sin(gamma), controls.start_alt)
        lat_n = np.full_like(tn, lat0)
        for _ in range(50):
            R_N, _ = earth.radii(_radii_lat(lat_n))
            lat_s, lat_c, lat_new = sp.integrate(vN / (R_N + h_n), lat0)
            done = np.max(np.abs(lat_new - lat_n)) <= 1e-16
            lat_n = lat_new
            if done or earth.is_spherical:
                R_N, _ = earth.radii(_radii_lat(lat_n))
                lat_s, lat_c, lat_n = sp.integrate(vN / (R_N + h_n), lat0)
                break
        _, R_E = earth.radii(_radii_lat(lat_n))
        lon_rate = vE / ((R_E + h_n) * np.cos(lat_n))
        lon_s, lon_c, _ = sp.integrate(lon_rate, lon0)
        alp_s, alp_c, _ = sp.integrate(lon_rate * np.sin(lat_n), 0.0)
        pos = {
            "alt": (h_s, h_c),
            "lat": (lat_s, lat_c),
            "lon": (lon_s, lon_c),
            "wander": (alp_s, alp_c),
        }
        return cls(
            controls=controls,
            earth=earth,
            lat0=lat0,
            lon0=lon0,
            _spec=sp,
            _pos=pos,
            _packed=_pack(controls, earth, sp, pos),
            _legendre=np.ascontiguousarray(
                np.concatenate(
                    [
                        np.concatenate([pos[k][0][:, None], pos[k][1]], axis=1)
                        for k in ("lat", "lon", "alt", "wander")
                    ],
                    axis=1,
                )
            ),
        )

    def position(
        self, t: npt.ArrayLike, names: tuple[str, ...] = ("lat", "lon", "alt", "wander")
    ) -> dict[str, FloatArray]:
        """Latitude, longitude, altitude and wander angle at given times.

        Parameters
        ----------
        t : array_like
            Times, s.
        names : tuple of str
            Which of ``"lat"``, ``"lon"``, ``"alt"``, ``"wander"`` to return.

        Returns
        -------
        dict of str to ndarray
            Arrays shaped like ``t``: rad, rad, m, rad.
        """
        tt = np.asarray(t, dtype=float)
        flat = tt.reshape(-1)
        idx, basis = self._spec.locate(flat)
        out = {}
        for k in names:
            s, c = self._pos[k]
            out[k] = self._spec.value(idx, basis, s, c).reshape(tt.shape)
        return out

    def evaluate(self, t: npt.ArrayLike) -> TruthState:
        """Truth state at given times, evaluated in chunks.

        Parameters
        ----------
        t : array_like, shape (n,)
            Times, s.

        Returns
        -------
        TruthState
        """
        tt = np.atleast_1d(np.asarray(t, dtype=float)).reshape(-1)
        if tt.size <= _CHUNK:
            return self._evaluate(tt)
        parts = [self._evaluate(tt[i : i + _CHUNK]) for i in range(0, tt.size, _CHUNK)]
        return TruthState(*(np.concatenate(arrs, axis=0) for arrs in zip(*parts, strict=True)))

    def rates(self, t: npt.ArrayLike) -> tuple[FloatArray, FloatArray]:
        """Body rate and specific force only (the increment integrands), in chunks.

        The values :meth:`evaluate` gives for these two fields (to a few units in the last
        place), computed point by point by a compiled kernel (:mod:`linerr.profile._kernels`),
        without the attitude, position and air-data outputs.

        Parameters
        ----------
        t : array_like, shape (n,)
            Times, s.

        Returns
        -------
        omega_ib_b : ndarray, shape (n, 3)
            Body rate relative to inertial space, rad/s.
        f_b : ndarray, shape (n, 3)
            Specific force in body axes, m/s^2.
        """
        from linerr.profile._truth_calls import truth_rates

        return truth_rates(_kernel_times(t), *self._packed)

    def samples(self, t: npt.ArrayLike) -> dict[str, FloatArray]:
        """The fields of a :class:`Trajectory` at the times ``t``.

        From the compiled kernel (:mod:`linerr.profile._kernels`): :meth:`evaluate`'s values
        to a few units in the last place.

        Parameters
        ----------
        t : array_like, shape (n,)
            Times, s.

        Returns
        -------
        dict of str to ndarray
            ``lat``, ``lon``, ``alt``, ``wander`` (n,); ``vel_n``, ``euler``, ``omega_ib_b``,
            ``f_b`` (n, 3); ``quat_nb`` (n, 4); SI, as on :class:`Trajectory`.
        """
        from linerr.profile._truth_calls import truth_samples

        res = truth_samples(_kernel_times(t), *self._packed, self._legendre)
        return {
            "lat": res[:, 16],
            "lon": res[:, 17],
            "alt": res[:, 18],
            "wander": res[:, 19],
            "vel_n": res[:, 6:9],
            "quat_nb": res[:, 12:16],
            "euler": res[:, 9:12],
            "omega_ib_b": res[:, 0:3],
            "f_b": res[:, 3:6],
        }

    def _evaluate(self, t: FloatArray, full: bool = True) -> TruthState:
        c = self.controls.evaluate(t)
        pos = self.position(t, ("lat", "lon", "alt", "wander") if full else ("lat", "alt"))
        lat, flip = _fold_latitude(pos["lat"])
        alt = pos["alt"]
        psi = np.where(flip, c.psi + np.pi, c.psi)
        if full:
            pos["lon"] = np.where(flip, pos["lon"] + np.pi, pos["lon"])
            pos["wander"] = np.where(flip, pos["wander"] + np.pi, pos["wander"])
        cg, sg = np.cos(c.gamma), np.sin(c.gamma)
        cp, sp = np.cos(psi), np.sin(psi)
        unit = np.stack([cg * cp, cg * sp, -sg], axis=-1)
        vel_n = c.V[:, None] * unit
        accel_n = (
            c.V_d[:, None] * unit
            + (c.V * c.gamma_d)[:, None] * np.stack([-sg * cp, -sg * sp, -cg], axis=-1)
            + (c.V * c.psi_d)[:, None] * np.stack([-cg * sp, cg * cp, np.zeros_like(cg)], axis=-1)
        )
        w_ie = earth_rate_n(lat, self.earth.rate)
        w_en = transport_rate_n(lat, alt, vel_n, self.earth)
        g_n = self.earth.gravity_n(lat, alt)
        f_n = accel_n + np.cross(2.0 * w_ie + w_en, vel_n) - g_n
        roll = c.roll
        sr, cr = np.sin(roll), np.cos(roll)
        C = dcm_from_euler(np.stack([roll, c.gamma, psi], axis=-1))
        f_b = np.einsum("nji,nj->ni", C, f_n)
        w_nb = np.stack(
            [
                c.roll_d - c.psi_d * sg,
                c.gamma_d * cr + c.psi_d * sr * cg,
                -c.gamma_d * sr + c.psi_d * cr * cg,
            ],
            axis=-1,
        )
        w_ib = w_nb + np.einsum("nji,nj->ni", C, w_ie + w_en)
        if full:
            euler = np.stack([wrap_angle(roll), c.gamma, wrap_angle(psi)], axis=-1)
            quat = quat_from_euler(euler)
            mach = mach_from_speed(c.V, alt)
        else:
            euler = quat = mach = np.zeros(0)
        return TruthState(
            t=t,
            lat=lat,
            lon=pos.get("lon", lat),
            alt=alt,
            wander=pos.get("wander", lat),
            vel_n=vel_n,
            accel_n=accel_n,
            quat_nb=quat,
            euler=euler,
            C_n_b=C,
            omega_nb_b=w_nb,
            omega_ib_b=w_ib,
            f_b=f_b,
            f_n=f_n,
            speed=c.V,
            mach=mach,
            flight_path=c.gamma,
            heading=psi,
            bank=c.bank,
            snap=c.snap,
            load_factor=-f_b[:, 2] / self.controls.g_ref,
        )

    def increments(
        self, times: FloatArray, nodes: int = INCREMENT_NODES, *, adaptive: bool = True
    ) -> tuple[FloatArray, FloatArray]:
        """Exact integrals of ``omega_ib^b`` and ``f^b`` over ``[times[k], times[k+1]]``.

        Gauss-Legendre quadrature on every sub-interval between consecutive sample instants
        and control breakpoints, by the compiled kernel (:mod:`linerr.profile._kernels`):
        ``nodes`` points where a control rate changes (a blend), and where every channel holds
        its rate the fewest points whose error bound is below rounding (1e-17 relative, for
        sinusoids at the sub-interval's angular rates: usually 2 in straight flight, 3 in
        turns). On the thesis mission at 50 Hz that is 2.4 points on average and the
        increments differ from 5 points everywhere by at most 3e-17 rad and 3.3e-16 m/s
        (rounding).

        Parameters
        ----------
        times : ndarray, shape (n,)
            Sample instants, s, increasing.
        nodes : int
            Gauss-Legendre points per sub-interval where the rates change (and at most
            elsewhere).
        adaptive : bool
            Fewer points where the rates hold (default); ``False``: ``nodes`` everywhere.

        Returns
        -------
        delta_theta : ndarray, shape (n - 1, 3)
            Gyro angle increments, rad.
        delta_v : ndarray, shape (n - 1, 3)
            Accelerometer velocity increments, m/s.
        """
        from linerr.profile._truth_calls import truth_increments

        tt = _kernel_times(times)
        brk = self.controls.all_breaks()
        brk = brk[(brk > tt[0]) & (brk < tt[-1])]
        # drop breakpoints that (nearly) coincide with a sample instant
        k = np.clip(np.searchsorted(tt, brk), 1, len(tt) - 1)
        near = np.minimum(np.abs(brk - tt[k - 1]), np.abs(brk - tt[k])) < 1e-12
        xs, ws, bounds = _gauss_tables(nodes)
        return truth_increments(tt, brk[~near], xs, ws, bounds, nodes, adaptive, *self._packed)


def _kernel_times(t: npt.ArrayLike) -> FloatArray:
    """``t`` as the compiled kernels take it: a flat, contiguous, writable float64 array (one
    compiled version of each kernel), copied only when it is not one already."""
    tt = np.asarray(t)
    if tt.dtype == np.float64 and tt.ndim == 1 and tt.flags.c_contiguous and tt.flags.writeable:
        return tt
    return np.array(tt, dtype=float).reshape(-1)


@functools.cache
def _gauss_tables(nodes: int) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Gauss-Legendre nodes ``xs[n, :n]`` and weights ``ws[n, :n]`` for n = 1 .. nodes, and
    ``bounds[n]``: the largest ``h Omega`` (sub-interval length times angular rate) for which
    the n-point rule's error bound ``c_n (h Omega)^2n`` on a sinusoid of frequency ``Omega``,
    ``c_n = (n!)^4 / ((2n + 1) ((2n)!)^3)``, is at most 1e-17 (a tenth of a unit in the last
    place)."""
    xs = np.zeros((nodes + 1, nodes))
    ws = np.zeros((nodes + 1, nodes))
    bounds = np.zeros(nodes + 1)
    for n in range(1, nodes + 1):
        xs[n, :n], ws[n, :n] = npleg.leggauss(n)
        c_n = math.factorial(n) ** 4 / ((2 * n + 1) * math.factorial(2 * n) ** 3)
        bounds[n] = (_ROUNDING / c_n) ** (1.0 / (2 * n))
    return xs, ws, bounds


def _pack(
    controls: Controls,
    earth: EarthModel,
    sp: _Spectral,
    pos: dict[str, tuple[FloatArray, FloatArray]],
) -> _Packed:
    """The truth model as the compiled kernels take it (``linerr.profile._kernels``): the four
    channels, the position pieces, the earth's constants and ``g_ref``."""
    chans = (controls.V, controls.gamma, controls.psi, controls.snap)
    n_max = max(len(c.t0) for c in chans)
    ch = np.zeros((4, 5, n_max))
    ch[:, 0, :] = np.inf
    for i, c in enumerate(chans):
        for j, arr in enumerate((c.t0, c.T, c.x0, c.r0, c.dr)):
            ch[i, j, : len(arr)] = arr
    nch = np.array([len(c.t0) for c in chans], dtype=np.intp)
    # latitude and altitude series in the power basis of the local y (Horner in the kernel)
    to_power = _power_basis(sp.m + 1)
    cols = [sp.mid[:, None], sp.half[:, None]]
    for name in ("lat", "alt"):
        starts, coefs = pos[name]
        cols += [starts[:, None], coefs @ to_power.T]
    table = np.ascontiguousarray(np.concatenate(cols, axis=1))
    model = 0.0 if earth.gravity_model == "thesis" else 1.0
    constants = np.array(
        [
            model,
            earth.a,
            earth.e2,
            earth.f,
            earth.b,
            earth.rate,
            earth.g0,
            earth.g_pole,
            earth.gm,
            controls.g_ref,
        ]
    )
    return ch, nch, np.ascontiguousarray(sp.edges), table, sp.m, constants


def _radii_lat(lat: FloatArray) -> FloatArray:
    """A latitude in [-pi/2, pi/2] with the same radii as the (unfolded) integrated ``lat``."""
    out: FloatArray = np.arcsin(np.clip(np.sin(lat), -1.0, 1.0))
    return out


def _fold_latitude(lat: FloatArray) -> tuple[FloatArray, npt.NDArray[np.bool_]]:
    """Fold the integrated latitude back into [-pi/2, pi/2] after a pole crossing.

    The position is integrated in latitude / longitude with the control heading held, so a
    route over a pole continues to a "latitude" beyond 90 deg. That formal point is the real
    point at latitude ``pi - lat`` (``-pi - lat`` in the south) on the meridian ``lon + pi``,
    whose north and east axes are the formal ones turned by 180 deg about the vertical: heading,
    longitude and wander angle gain ``pi`` (returned as the ``flip`` mask). Body rates and
    specific force in body axes are unchanged by this relabelling.
    """
    w = np.asarray(wrap_angle(lat), dtype=float)
    north = w > 0.5 * np.pi
    south = w < -0.5 * np.pi
    folded = np.where(north, np.pi - w, np.where(south, -np.pi - w, w))
    return folded, north | south


def _subdivide(b: FloatArray, h_max: float) -> FloatArray:
    lengths = np.diff(b)
    counts = np.maximum(1, np.ceil(lengths / h_max - 1e-12).astype(int))
    owner = np.repeat(np.arange(len(lengths)), counts)
    first = np.cumsum(counts) - counts
    frac = (np.arange(counts.sum()) - first[owner]) / counts[owner]
    return np.append(b[:-1][owner] + frac * lengths[owner], b[-1])


def _readonly(a: Any) -> Any:
    if isinstance(a, np.ndarray):
        a.flags.writeable = False
    return a


@dataclass(frozen=True, eq=False)
class Trajectory:
    """Truth trajectory and exact IMU increments at the sensor rate.

    Attributes
    ----------
    earth : EarthModel
        Earth model of the truth.
    sensor_rate : float
        Increment rate, Hz.
    time : ndarray, shape (N+1,)
        Sample instants ``t_k = k / sensor_rate``, s.
    lat, lon, alt, wander : ndarray, shape (N+1,)
        Latitude (rad), longitude (rad), altitude (m) and wander angle (rad; 0 at t = 0,
        ``d alpha/dt = d lon/dt sin(lat)``).
    vel_n : ndarray, shape (N+1, 3)
        NED ground velocity, m/s.
    quat_nb : ndarray, shape (N+1, 4)
        Attitude quaternion ``q_nb`` (scalar first).
    euler : ndarray, shape (N+1, 3)
        (roll, pitch, yaw), rad.
    omega_ib_b, f_b : ndarray, shape (N+1, 3)
        Body rate relative to inertial space (rad/s) and specific force (m/s^2) at the samples.
    delta_theta, delta_v : ndarray, shape (N, 3)
        Exact gyro angle increments (rad) and accelerometer velocity increments (m/s, body axes)
        over ``[t_k, t_k+1]``.
    segments : tuple of SegmentSpan
        The segment time spans.
    model : TruthModel
        Dense truth (:meth:`evaluate`).
    profile : ProfileSpec or None
        The profile flown.
    """

    earth: EarthModel
    sensor_rate: float
    time: FloatArray
    lat: FloatArray
    lon: FloatArray
    alt: FloatArray
    wander: FloatArray
    vel_n: FloatArray
    quat_nb: FloatArray
    euler: FloatArray
    omega_ib_b: FloatArray
    f_b: FloatArray
    delta_theta: FloatArray
    delta_v: FloatArray
    segments: tuple[SegmentSpan, ...]
    model: TruthModel = field(repr=False, compare=False)
    profile: ProfileSpec | None = field(default=None, repr=False, compare=False)

    def __post_init__(self) -> None:
        for name in (
            "time",
            "lat",
            "lon",
            "alt",
            "wander",
            "vel_n",
            "quat_nb",
            "euler",
            "omega_ib_b",
            "f_b",
            "delta_theta",
            "delta_v",
        ):
            _readonly(getattr(self, name))

    @property
    def dt(self) -> float:
        """Sensor interval ``1 / sensor_rate``, s."""
        return 1.0 / self.sensor_rate

    @property
    def duration(self) -> float:
        """Length of the trajectory, s."""
        return float(self.time[-1])

    @property
    def C_n_b(self) -> FloatArray:
        """Body-to-NED DCMs at the samples, shape (N+1, 3, 3)."""
        return dcm_from_euler(self.euler)

    def evaluate(self, t: npt.ArrayLike) -> TruthState:
        """Dense truth at arbitrary times.

        Parameters
        ----------
        t : array_like, shape (n,)
            Times in ``[0, duration]``, s.

        Returns
        -------
        TruthState
            The truth at ``t`` (SI; shapes as documented on :class:`TruthState`).
        """
        return self.model.evaluate(t)


def generate_trajectory(
    profile: ProfileSpec,
    earth: EarthModel,
    *,
    sensor_rate: float = 50.0,
    duration: float | None = None,
) -> Trajectory:
    """Generate the truth trajectory and the exact IMU increments of a profile.

    Parameters
    ----------
    profile : ProfileSpec
        Parsed profile (:func:`linerr.profile.load_profile`).
    earth : EarthModel
        Earth model (``THESIS_EARTH`` spherical, or ``WGS84``).
    sensor_rate : float
        Increment rate, Hz (default 50 Hz; any positive rate).
    duration : float, optional
        Flight length, s: longer extends the final straight-and-level flight (5040 s gives the
        84-min one-Schuler-period run), shorter truncates; ``None`` uses the profile's length.

    Returns
    -------
    Trajectory
        Samples at ``t_k = k / sensor_rate`` for ``k = 0 .. floor(duration * sensor_rate)``.

    Raises
    ------
    ScenarioError
        A segment that cannot be flown.
    LinerrError
        Non-positive ``sensor_rate`` or ``duration``.
    """
    if (
        not (isinstance(sensor_rate, int | float) and math.isfinite(sensor_rate))
        or sensor_rate <= 0
    ):
        raise LinerrError(f"sensor_rate must be a positive number of Hz, got {sensor_rate!r}")
    if duration is not None and not duration > 0.0:
        raise LinerrError(f"duration must be positive, got {duration!r} s")
    if duration is not None and not duration <= MAX_DURATION:
        raise LinerrError(
            f"duration = {duration:g} s is longer than the {MAX_DURATION:g} s (10 days) allowed"
        )
    if duration is not None:  # before the controls: an extension costs memory in proportion
        check_sample_count(duration, sensor_rate)
    g_ref = reference_gravity(earth, profile.start)
    controls = build_controls(profile, g_ref=g_ref, duration=duration)
    model = TruthModel.build(controls, earth, profile.start.lat, profile.start.lon)
    if not controls.t_end <= MAX_DURATION:
        raise LinerrError(
            f"profile duration: the profile lasts {controls.t_end:g} s, longer than the "
            f"{MAX_DURATION:g} s (10 days) allowed"
        )
    n = check_sample_count(controls.t_end, sensor_rate, field="profile duration")
    time = np.arange(n + 1) / float(sensor_rate)
    st = model.samples(time)
    d_theta, d_v = model.increments(time)
    return Trajectory(
        earth=earth,
        sensor_rate=float(sensor_rate),
        time=time,
        delta_theta=d_theta,
        delta_v=d_v,
        **st,
        segments=controls.spans,
        model=model,
        profile=profile,
    )
