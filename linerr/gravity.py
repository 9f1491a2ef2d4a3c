"""Gravity disturbance: the anomaly and the deflection of the vertical as random sources.

The navigator's gravity model is the normal gravity of its earth model. The true gravity differs
by the disturbance vector, in NED,

    dg^n = (-gamma xi, -gamma eta, dg),

with ``xi``, ``eta`` the north and east deflections of the vertical (rad; the astronomic zenith
north / east of the normal one) and ``dg`` the gravity anomaly (m/s^2, positive where gravity is
stronger); ``gamma`` = :data:`GAMMA` (the standard gravity that turns a deflection into an
acceleration). **The truth has the disturbance** and the navigator's model misses it: the vehicle
flies the profile, so its accelerometers sense ``f = a - g_normal - dg`` and the simulator
(:func:`disturbed_increments`) removes ``C_b^n dg^n dt`` from the exact velocity increments of the
trajectory before the sensor models; the navigator adds ``g_normal`` back, so its acceleration
error is ``-dg^n``. The linear model's exact first-order counterpart
(:mod:`linerr.propagate.markov`) is the velocity-error input ``-C_c^n dg^n`` in the navigation
(wander-azimuth) frame.

Correlation model. Each of the three components is an independent stationary first-order
Gauss-Markov process *in distance travelled* ``s`` (the exponential covariance
``sigma^2 exp(-|s1 - s2| / D)``): ``db/ds = -b / D + w``, ``E[w w] = 2 sigma^2 / D`` per unit
distance. Along the profile, with ground speed ``v(t)``, that is a process in time with the
time-varying correlation time ``D / v(t)``; at zero speed it stands still (no decorrelation, no
process noise), so a stationary phase keeps its value. This is the simplest member of the family
of statistical models of the anomalous field built for inertial navigation by Jordan
(S. K. Jordan, "Self-consistent statistical models for the gravity anomaly, vertical deflections,
and undulation of the geoid", J. Geophys. Res. 77 (1972) 3660-3670) and reviewed by Nash and
Jordan ("Statistical geodesy - an engineering perspective", Proc. IEEE 66 (1978) 532-550); the
first-order form is the one commonly carried in linear-covariance error budgets of unaided INS.
Typical parameters quoted for it are about 25-35 mGal and 5-6 arcsec with correlation distances
of order 20-60 km; :data:`TYPICAL` holds the values linerr uses as an example (30 mGal, 5 arcsec,
20 nmi = 37 km). Its limits: a first-order model has a too-flat short-wavelength spectrum (the
deflection is strictly the horizontal gradient of the geoid, which this model does not enforce)
and ignores the decay of the disturbance with altitude; it is a budget model, not a field model.

Configuration: the ``[gravity]`` table of a scenario (:func:`parse_gravity`), keys ``anomaly``,
``anomaly_correlation_distance``, ``deflection``, ``deflection_correlation_distance`` (data-sheet
strings with units) and ``ref``. Source names: :data:`GRAVITY_SOURCES`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any

import numpy as np
from numpy.typing import NDArray

from linerr.errors import LinerrError, ScenarioError
from linerr.units import parse_quantity

__all__ = [
    "GAMMA",
    "GRAVITY_KEYS",
    "GRAVITY_SOURCES",
    "GRAVITY_TITLES",
    "SHEET_UNITS",
    "TYPICAL",
    "GravityDisturbance",
    "GravityInputs",
    "disturbed_increments",
    "gravity_inputs",
    "gravity_toml",
    "ground_distance",
    "parse_gravity",
    "sample_disturbance",
]

FloatArray = NDArray[np.float64]

GAMMA = 9.80665
"""Standard gravity, m/s^2: the acceleration per radian of deflection of the vertical."""

GRAVITY_SOURCES: tuple[str, ...] = (
    "gravity.deflection.north",
    "gravity.deflection.east",
    "gravity.anomaly.down",
)
"""Source names, in NED component order (xi, eta, anomaly)."""

SHEET_UNITS: Mapping[str, str] = MappingProxyType({"anomaly": "mGal", "deflection": "arcsec"})
"""The unit each term's one sigma is stated in (the ``[gravity]`` table, reports, sliders)."""

GRAVITY_TITLES: Mapping[str, str] = {
    "gravity": "gravity disturbance",
    "gravity.deflection": "deflection of the vertical",
    "gravity.anomaly": "gravity anomaly",
    "gravity.deflection.north": "deflection of the vertical, north (xi)",
    "gravity.deflection.east": "deflection of the vertical, east (eta)",
    "gravity.anomaly.down": "gravity anomaly",
}
"""Report-ready titles of the gravity group, its terms and sources."""

GRAVITY_KEYS: tuple[str, ...] = (
    "anomaly",
    "anomaly_correlation_distance",
    "deflection",
    "deflection_correlation_distance",
    "ref",
)
"""Keys of the ``[gravity]`` table."""

TYPICAL: Mapping[str, str] = {
    "anomaly": "30 mGal",
    "anomaly_correlation_distance": "20 nmi",
    "deflection": "5 arcsec",
    "deflection_correlation_distance": "20 nmi",
}
"""Example ``[gravity]`` values within the ranges quoted for the first-order model (module
docstring); linerr's choice, not a table of a cited source."""


@dataclass(frozen=True)
class GravityDisturbance:
    """One-sigma values and correlation distances of the gravity disturbance.

    Parameters
    ----------
    anomaly : float
        One-sigma gravity anomaly, m/s^2 (>= 0; 0 switches it off).
    anomaly_distance : float
        Its correlation distance, m (> 0 when the anomaly is on).
    deflection : float
        One-sigma deflection of the vertical per component (north, east), rad (>= 0).
    deflection_distance : float
        Its correlation distance, m (> 0 when the deflection is on).
    ref : str, optional
        Where the numbers came from.

    Raises
    ------
    LinerrError
        Negative or non-finite sigma, a zero, negative or non-finite distance for a term that is
        on.
    """

    anomaly: float = 0.0
    anomaly_distance: float = 0.0
    deflection: float = 0.0
    deflection_distance: float = 0.0
    ref: str = ""

    def __post_init__(self) -> None:
        for sig, dist, unit in (
            ("anomaly", "anomaly_distance", "m/s^2"),
            ("deflection", "deflection_distance", "rad"),
        ):
            s = getattr(self, sig)
            d = getattr(self, dist)
            for name, v in ((sig, s), (dist, d)):
                if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
                    raise LinerrError(f"gravity.{name}: must be a finite number, got {v!r}")
            if s < 0.0:
                raise LinerrError(
                    f"gravity.{sig}: {s!r} {unit} is negative; a one-sigma value is a "
                    f"magnitude (>= 0)"
                )
            if s > 0.0 and not d > 0.0:
                raise LinerrError(
                    f"gravity.{dist}: {d!r} m is not allowed; the correlation distance of a "
                    f"term that is on must be > 0"
                )
            object.__setattr__(self, sig, float(s))
            object.__setattr__(self, dist, float(d))

    @property
    def active_sources(self) -> tuple[str, ...]:
        """The sources that are on (one-sigma > 0), in :data:`GRAVITY_SOURCES` order."""
        out = []
        if self.deflection > 0.0:
            out += list(GRAVITY_SOURCES[:2])
        if self.anomaly > 0.0:
            out.append(GRAVITY_SOURCES[2])
        return tuple(out)

    def sigma(self, name: str) -> float:
        """One sigma of a source in its own SI unit (rad for a deflection, m/s^2 anomaly)."""
        return self.anomaly if name == GRAVITY_SOURCES[2] else self.deflection

    def distance(self, name: str) -> float:
        """Correlation distance of a source, m."""
        return self.anomaly_distance if name == GRAVITY_SOURCES[2] else self.deflection_distance

    @staticmethod
    def component(name: str) -> int:
        """NED component (0 north, 1 east, 2 down) a source acts on."""
        return GRAVITY_SOURCES.index(name)

    @staticmethod
    def accel_per_unit(name: str) -> float:
        """``dg^n`` component per unit (SI) of the source: ``-GAMMA`` for a deflection, 1 for
        the anomaly (m/s^2 per rad, 1)."""
        return 1.0 if name == GRAVITY_SOURCES[2] else -GAMMA


def parse_gravity(raw: Any, *, where: str = "gravity") -> GravityDisturbance | None:
    """Build a :class:`GravityDisturbance` from a ``[gravity]`` table.

    Parameters
    ----------
    raw : mapping or None
        Keys :data:`GRAVITY_KEYS`: ``anomaly`` (e.g. ``"30 mGal"``), ``deflection``
        (``"5 arcsec"``), each with its ``*_correlation_distance`` (``"20 nmi"``, required when
        the term is given), and ``ref``. None or an empty table: no disturbance.
    where : str, optional
        Key-path prefix of error messages.

    Returns
    -------
    GravityDisturbance or None

    Raises
    ------
    ScenarioError, UnitError, LinerrError
        Unknown key, a value without units or of the wrong dimension, negative sigma, a missing
        or non-positive correlation distance.
    """
    if raw is None:
        return None
    if not isinstance(raw, Mapping):
        raise ScenarioError(f"{where}: expected a table, got {type(raw).__name__} {raw!r}")
    for key in raw:
        if key not in GRAVITY_KEYS:
            raise ScenarioError(
                f'{where}.{key}: unknown key "{key}", allowed {", ".join(GRAVITY_KEYS)}'
            )
    if not raw:
        return None
    ref = raw.get("ref", "")
    if not isinstance(ref, str):
        raise ScenarioError(f"{where}.ref: must be a string, got {ref!r}")
    values: dict[str, float] = {}
    for term, quantity in (("anomaly", "acceleration"), ("deflection", "angle")):
        dist_key = f"{term}_correlation_distance"
        if term not in raw:
            if dist_key in raw:
                raise ScenarioError(f"{where}.{dist_key}: given without {term}")
            values[term] = values[f"{term}_distance"] = 0.0
            continue
        if dist_key not in raw:
            raise ScenarioError(f'{where}.{term}: needs {dist_key} (e.g. {dist_key} = "20 nmi")')
        values[term] = parse_quantity(raw[term], quantity, field=f"{where}.{term}")
        values[f"{term}_distance"] = parse_quantity(
            raw[dist_key], "length", field=f"{where}.{dist_key}"
        )
        if not values[f"{term}_distance"] > 0.0:
            raise ScenarioError(f"{where}.{dist_key}: must be > 0, got {raw[dist_key]!r}")
    return GravityDisturbance(ref=ref, **values)


def gravity_toml(disturbance: GravityDisturbance | None, *, table: str = "gravity") -> str:
    """The ``[gravity]`` table of a disturbance, in mGal, arcsec and nmi ("" for None).

    Parameters
    ----------
    disturbance : GravityDisturbance or None
    table : str
        Table name.

    Returns
    -------
    str
        TOML text that :func:`parse_gravity` reads back to the same values (to 1e-12).
    """
    if disturbance is None or not disturbance.active_sources:
        return ""
    from linerr.units import format_quantity

    lines = [f"[{table}]"]
    for term, unit in SHEET_UNITS.items():
        sigma = getattr(disturbance, term)
        if sigma > 0.0:
            dist = getattr(disturbance, f"{term}_distance")
            lines.append(f'{term} = "{format_quantity(sigma, unit, precision=15)}"')
            lines.append(
                f'{term}_correlation_distance = "{format_quantity(dist, "nmi", precision=15)}"'
            )
    if disturbance.ref:
        lines.append(f"ref = {disturbance.ref!r}".replace("'", '"'))
    return "\n".join(lines) + "\n"


def ground_distance(trajectory: Any) -> FloatArray:
    """Distance travelled over the ground at the sample instants, m (trapezoidal rule).

    Parameters
    ----------
    trajectory : Trajectory
        With ``vel_n`` (N+1, 3) m/s at the sample instants and ``sensor_rate`` Hz.

    Returns
    -------
    ndarray, shape (N+1,)
        ``s_j``, starting at 0; constant where the ground speed is zero.
    """
    vel = np.asarray(trajectory.vel_n, dtype=float)
    speed = np.hypot(vel[:, 0], vel[:, 1])
    dt = 1.0 / float(trajectory.sensor_rate)
    s = np.zeros(len(speed))
    s[1:] = np.cumsum(0.5 * (speed[1:] + speed[:-1]) * dt)
    return s


@dataclass(frozen=True)
class GravityInputs:
    """The gravity sources along one trajectory, for the linear model.

    Attributes
    ----------
    names : tuple of str
        Sources that are on (:data:`GRAVITY_SOURCES` order).
    sigma : ndarray, shape (n,)
        One sigma of each, SI (rad or m/s^2).
    accel_per_unit : ndarray, shape (n,)
        ``dg^n`` component per unit of the source (``-GAMMA`` or 1).
    component : ndarray of int, shape (n,)
        NED component of each.
    correlation_distance : ndarray, shape (n,)
        m.
    distance : ndarray, shape (N+1,)
        Ground distance travelled at the sample instants, m (:func:`ground_distance`).
    wander : ndarray, shape (N+1,)
        Truth wander angle at the sample instants, rad.
    """

    names: tuple[str, ...]
    sigma: FloatArray
    accel_per_unit: FloatArray
    component: NDArray[np.intp]
    correlation_distance: FloatArray
    distance: FloatArray
    wander: FloatArray


def gravity_inputs(trajectory: Any, disturbance: GravityDisturbance | None) -> GravityInputs:
    """The gravity sources of a disturbance along a trajectory (linear model's input).

    Parameters
    ----------
    trajectory : Trajectory
    disturbance : GravityDisturbance or None
        None or all terms off gives no sources.

    Returns
    -------
    GravityInputs
    """
    names = () if disturbance is None else disturbance.active_sources
    d = disturbance if disturbance is not None else GravityDisturbance()
    return GravityInputs(
        names=names,
        sigma=np.array([d.sigma(n) for n in names], dtype=float),
        accel_per_unit=np.array([d.accel_per_unit(n) for n in names], dtype=float),
        component=np.array([d.component(n) for n in names], dtype=np.intp),
        correlation_distance=np.array([d.distance(n) for n in names], dtype=float),
        distance=ground_distance(trajectory),
        wander=np.asarray(trajectory.wander, dtype=float),
    )


def sample_disturbance(
    trajectory: Any,
    disturbance: GravityDisturbance,
    rng: np.random.Generator,
    *,
    scale: float = 1.0,
) -> FloatArray:
    """One random draw of ``dg^n`` along a trajectory, held over each sensor interval (simulator).

    The three components are independent first-order Gauss-Markov processes in ground distance,
    sampled exactly at the interval starts (:func:`linerr.sensors.markov.markov_samples`, with
    ``beta_j = exp(-(s_{j+1} - s_j) / D)``). (N, 3) standard normals are drawn from ``rng``
    (north, east, down columns), whether a component is on or not.

    Parameters
    ----------
    trajectory : Trajectory
    disturbance : GravityDisturbance
    rng : numpy.random.Generator
    scale : float, optional
        Factor on every one sigma (>= 0).

    Returns
    -------
    ndarray, shape (N, 3)
        m/s^2, NED.
    """
    from linerr.sensors.markov import markov_samples

    if not (math.isfinite(scale) and scale >= 0.0):
        raise LinerrError(f"gravity scale: must be finite and >= 0, got {scale!r}")
    n = np.asarray(trajectory.delta_v).shape[0]
    s = ground_distance(trajectory)[: n + 1]
    ds = np.diff(s)
    sigma = np.zeros(3)
    beta = np.ones((n, 3))
    per_unit = np.zeros(3)
    for name in disturbance.active_sources:
        c = disturbance.component(name)
        sigma[c] = disturbance.sigma(name) * scale
        beta[:, c] = np.exp(-ds / disturbance.distance(name))
        per_unit[c] = disturbance.accel_per_unit(name)
    values = markov_samples(sigma, beta, rng.standard_normal((n, 3)))
    return np.asarray(values * per_unit)


def disturbed_increments(trajectory: Any, delta_v: FloatArray, dg_n: FloatArray) -> FloatArray:
    """Velocity increments of the true specific force with the gravity disturbance (simulator).

    ``dv_j - C_b^n(t_j + dt/2) dg^n_j dt``: the accelerometers sense ``f = a - g_normal - dg``
    along the flown profile (the mid-interval attitude is the normalised mean of the truth
    quaternions at the interval ends).

    Parameters
    ----------
    trajectory : Trajectory
        ``quat_nb`` (N+1, 4) and ``sensor_rate``.
    delta_v : ndarray, shape (N, 3)
        Velocity increments to disturb (body axes, m/s).
    dg_n : ndarray, shape (N, 3)
        Disturbance per interval, NED, m/s^2 (:func:`sample_disturbance`).

    Returns
    -------
    ndarray, shape (N, 3)
    """
    from linerr.attitude import dcm_from_quat

    n = delta_v.shape[0]
    q = np.asarray(trajectory.quat_nb, dtype=float)[: n + 1]
    q_mid = q[:-1] + np.where(np.sum(q[:-1] * q[1:], axis=1)[:, None] < 0.0, -q[1:], q[1:])
    q_mid = q_mid / np.linalg.norm(q_mid, axis=1)[:, None]
    C_nb = np.asarray(dcm_from_quat(q_mid))
    dt = 1.0 / float(trajectory.sensor_rate)
    return np.asarray(delta_v - np.einsum("nji,nj->ni", C_nb, dg_n) * dt)
