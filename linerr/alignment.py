"""How the navigator is initialised: the ``[alignment]`` table of a scenario.

Three modes:

``truth``
    The navigator starts at truth (position, velocity, attitude), as the thesis did. The default.
``stationary``
    Before the profile the vehicle stands still at the profile's start point and initial
    attitude for ``duration``; the navigator levels from the accelerometers and gyrocompasses
    from the gyros (an analytic alignment on the mean sensor outputs, see
    ``docs/alignment.md``), then starts the profile from the estimated attitude with the true
    position and velocity. The sensors are the corrupted ones: the alignment leaves tilts that
    cancel the horizontal accelerometer biases and a heading error set by the east gyro bias.
``given``
    Initial one-sigma errors stated directly (tilts, heading, velocity, position).

This module holds the specification and the stationary truth (what ideal sensors at rest
measure); the nonlinear estimator is :mod:`linerr.nav.align`, its linearization
:mod:`linerr.propagate.alignment`.

TOML::

    [alignment]
    mode = "stationary"
    duration = "10 min"          # the whole alignment: the gyro averaging window
    levelling_time = "10 min"    # accelerometer averaging window (the last part), <= duration

    [alignment]
    mode = "given"
    tilt = "20 arcsec"           # roll and pitch, each (one sigma)
    heading = "0.05 deg"
    velocity = "0.1 ft/s"        # north and east, each
    vertical_velocity = "0 ft/s"
    position = "100 ft"          # north and east, each
    altitude = "0 ft"
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import TYPE_CHECKING, Any

from linerr.errors import LinerrError
from linerr.units import parse_quantity

if TYPE_CHECKING:  # numpy is imported where it is used: loading a scenario does not need it
    import numpy as np
    from numpy.typing import NDArray

    FloatArray = NDArray[np.float64]

__all__ = [
    "ALIGNMENT_MODES",
    "GIVEN_KEYS",
    "Alignment",
    "alignment_samples",
    "parse_alignment",
    "stationary_increments",
    "stationary_reference",
]

ALIGNMENT_MODES: tuple[str, ...] = ("truth", "stationary", "given")
"""Values of ``[alignment] mode``."""

GIVEN_KEYS: Mapping[str, tuple[str, tuple[str, ...], float, str]] = MappingProxyType(
    {
        # key: (quantity kind, initial-condition sources it sets, largest value SI, as text)
        "tilt": (
            "angle",
            ("init.attitude.roll", "init.attitude.pitch"),
            math.radians(1.0),
            "1 deg",
        ),
        "heading": ("angle", ("init.attitude.yaw",), math.radians(5.0), "5 deg"),
        "velocity": ("velocity", ("init.velocity.north", "init.velocity.east"), 10.0, "10 m/s"),
        "vertical_velocity": ("velocity", ("init.velocity.up",), 10.0, "10 m/s"),
        "position": ("length", ("init.position.north", "init.position.east"), 1e4, "10 km"),
        "altitude": ("length", ("init.position.alt",), 1e3, "1 km"),
    }
)
"""Keys of a ``given`` alignment: quantity kind, the ``init.*`` sources each sets (one sigma
each), and the largest value accepted (the linear model is first order in these errors)."""

_STATIONARY_KEYS = ("mode", "duration", "levelling_time")
_DURATION_RANGE = ((30.0, "30 s"), (4.0 * 3600.0, "4 hr"))
_LEVELLING_LOW = (1.0, "1 s")


@dataclass(frozen=True)
class Alignment:
    """The navigator's initialisation (see the module docstring).

    Attributes
    ----------
    mode : str
        ``"truth"``, ``"stationary"`` or ``"given"``.
    duration : float
        ``stationary``: length of the alignment (the gyro averaging window), s; 0 otherwise.
    levelling_time : float
        ``stationary``: accelerometer averaging window, the last part of the alignment, s
        (``<= duration``; default ``duration``); 0 otherwise.
    sigma : mapping of str to float
        ``given``: one-sigma initial error of each ``init.*`` source it sets (SI: rad, m/s, m);
        empty otherwise.
    """

    mode: str = "truth"
    duration: float = 0.0
    levelling_time: float = 0.0
    sigma: Mapping[str, float] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.mode not in ALIGNMENT_MODES:
            allowed = ", ".join(ALIGNMENT_MODES)
            raise LinerrError(f"alignment.mode = {self.mode!r} is not known; allowed: {allowed}")
        if self.mode == "stationary":
            if not (math.isfinite(self.duration) and self.duration > 0.0):
                raise LinerrError(
                    f"alignment.duration = {self.duration!r} s is not allowed; a stationary "
                    "alignment needs a positive duration"
                )
            lev = self.levelling_time or self.duration
            if not (math.isfinite(lev) and 0.0 < lev <= self.duration):
                raise LinerrError(
                    f"alignment.levelling_time = {self.levelling_time!r} s is not allowed; it "
                    f"must be positive and at most the duration ({self.duration!r} s)"
                )
            object.__setattr__(self, "levelling_time", float(lev))
        clean: dict[str, float] = {}
        for name, value in dict(self.sigma).items():
            v = float(value)
            if not (math.isfinite(v) and v >= 0.0):
                raise LinerrError(f"alignment sigma[{name!r}] = {value!r}: must be finite, >= 0")
            clean[name] = v
        if clean and self.mode != "given":
            raise LinerrError(f"alignment.mode = {self.mode!r} takes no initial one-sigma errors")
        object.__setattr__(self, "sigma", MappingProxyType(clean))

    @property
    def is_truth(self) -> bool:
        """True when the navigator starts at truth (mode ``truth``, or ``given`` with all 0)."""
        return self.mode == "truth" or (self.mode == "given" and not any(self.sigma.values()))

    def init_tolerances(self) -> dict[str, float]:
        """One-sigma initial-condition errors (SI) by ``init.*`` source (``given``; else {})."""
        return dict(self.sigma) if self.mode == "given" else {}

    def describe(self) -> str:
        """One line for listings (``linerr scenario show``)."""
        if self.mode == "truth":
            return "truth (the navigator starts at truth, as the thesis)"
        if self.mode == "stationary":
            return (
                f"stationary: {self.duration:g} s levelling and gyrocompassing at the start point "
                f"(accelerometers averaged over the last {self.levelling_time:g} s)"
            )
        unit = {"angle": ("deg", 180.0 / math.pi), "velocity": ("m/s", 1.0), "length": ("m", 1.0)}
        parts = []
        for key, (kind, targets, _, _) in GIVEN_KEYS.items():
            value = self.sigma.get(targets[0], 0.0)
            if value:
                name, factor = unit[kind]
                parts.append(f"{key} {value * factor:.4g} {name}")
        return f"given one-sigma initial errors: {', '.join(parts) or 'none'}"

    def to_dict(self) -> dict[str, Any]:
        """Plain-data form (SI) for reports and JSON."""
        out: dict[str, Any] = {"mode": self.mode}
        if self.mode == "stationary":
            out["duration_s"] = self.duration
            out["levelling_time_s"] = self.levelling_time
        if self.mode == "given":
            out["sigma_si"] = dict(self.sigma)
        return out


def _fail(where: str, key: str, message: str) -> LinerrError:
    from linerr.errors import ScenarioError

    prefix = f"{where}: " if where else ""
    return ScenarioError(f"{prefix}alignment.{key}: {message}")


def _quantity(table: Mapping[str, Any], key: str, kind: str, where: str, example: str) -> float:
    text = table[key]
    if isinstance(text, bool) or not isinstance(text, str | int | float):
        raise _fail(where, key, f"must be a quantity string such as {example!r}, got {text!r}")
    try:
        return parse_quantity(text, kind, field=f"alignment.{key}")
    except LinerrError as exc:
        raise _fail(where, key, str(exc)) from None


def parse_alignment(table: Mapping[str, Any] | None, where: str = "") -> Alignment:
    """Validate an ``[alignment]`` table.

    Parameters
    ----------
    table : mapping or None
        The table as written (``None`` or empty: ``truth``).
    where : str
        Prefix of error messages (the scenario file).

    Returns
    -------
    Alignment

    Raises
    ------
    ScenarioError
        Unknown mode or key, a value without its unit, out of range, or a key of another mode.
    """
    if not table:
        return Alignment()
    if not isinstance(table, Mapping):
        raise _fail(where, "", f"must be a table, got {table!r}")
    mode = table.get("mode", "truth")
    if mode not in ALIGNMENT_MODES:
        raise _fail(where, "mode", f"unknown mode {mode!r}; allowed: {', '.join(ALIGNMENT_MODES)}")
    allowed = {
        "truth": ("mode",),
        "stationary": _STATIONARY_KEYS,
        "given": ("mode", *GIVEN_KEYS),
    }[mode]
    for key in table:
        if key not in allowed:
            raise _fail(where, key, f"unknown key for mode {mode!r}; allowed: {', '.join(allowed)}")
    if mode == "truth":
        return Alignment()
    if mode == "stationary":
        if "duration" not in table:
            raise _fail(where, "duration", 'missing; a stationary alignment needs e.g. "10 min"')
        duration = _quantity(table, "duration", "time", where, "10 min")
        low, high = _DURATION_RANGE
        if not low[0] <= duration <= high[0]:
            raise _fail(
                where,
                "duration",
                f"{table['duration']!r} is outside the range linerr accepts, {low[1]} to {high[1]}",
            )
        lev = duration
        if "levelling_time" in table:
            lev = _quantity(table, "levelling_time", "time", where, "2 min")
            if not _LEVELLING_LOW[0] <= lev <= duration:
                raise _fail(
                    where,
                    "levelling_time",
                    f"{table['levelling_time']!r} must be at least {_LEVELLING_LOW[1]} and at "
                    f"most the duration {table['duration']!r}",
                )
        return Alignment(mode="stationary", duration=duration, levelling_time=lev)
    sigma: dict[str, float] = {}
    for key, (kind, targets, high_si, high_text) in GIVEN_KEYS.items():
        if key not in table:
            continue
        value = _quantity(table, key, kind, where, {"angle": "20 arcsec"}.get(kind, "1 ft"))
        if not 0.0 <= value <= high_si:
            raise _fail(
                where,
                key,
                f"{table[key]!r} is outside the range linerr accepts, 0 to {high_text} "
                "(a one-sigma magnitude; the linear model is first order in it)",
            )
        for t in targets:
            sigma[t] = value
    if not sigma:
        raise _fail(where, "mode", f"'given' needs at least one of {', '.join(GIVEN_KEYS)}")
    return Alignment(mode="given", sigma=sigma)


def stationary_reference(earth: Any, lat: float, alt: float) -> tuple[FloatArray, FloatArray]:
    """What ideal sensors at rest on the earth sense, in NED.

    Parameters
    ----------
    earth : EarthModel
    lat, alt : float
        Latitude (rad) and altitude (m) of the alignment site.

    Returns
    -------
    f_n : ndarray, shape (3,)
        Specific force ``-g_n`` (plumb-bob gravity, so with its north component on the thesis
        sphere), m/s^2.
    w_n : ndarray, shape (3,)
        Earth rate ``(W cos L, 0, -W sin L)``, rad/s.
    """
    import numpy as np

    g_n = np.asarray(earth.gravity_n(float(lat), float(alt)), dtype=float).reshape(3)
    W = float(earth.rate)
    w_n = np.array([W * math.cos(lat), 0.0, -W * math.sin(lat)])
    return -g_n, w_n


def alignment_samples(alignment: Alignment, sensor_rate: float) -> tuple[int, int]:
    """Sensor samples of a stationary alignment and of its levelling window.

    Parameters
    ----------
    alignment : Alignment
        A ``stationary`` alignment.
    sensor_rate : float
        Hz.

    Returns
    -------
    n, m : int
        ``round(duration x rate)`` samples (the gyro window, :func:`stationary_increments`) and
        the accelerometer window, its last ``m`` samples (``1 <= m <= n``).

    Raises
    ------
    LinerrError
        When the alignment is shorter than one sensor interval.
    """
    n = round(float(alignment.duration) * float(sensor_rate))
    if n < 1:
        raise LinerrError(
            f"alignment duration {alignment.duration!r} s is shorter than one sensor interval at "
            f"{sensor_rate!r} Hz"
        )
    m = max(1, min(n, round(float(alignment.levelling_time) * float(sensor_rate))))
    return n, m


def stationary_increments(
    earth: Any, lat: float, alt: float, C_n_b: Any, duration: float, sensor_rate: float
) -> tuple[FloatArray, FloatArray]:
    """Exact IMU increments of a vehicle at rest (body fixed to the rotating earth).

    The body rate ``C_b_n w_ie^n`` and specific force ``-C_b_n g_n`` are constant in body axes,
    so each increment is the constant times the interval, exactly.

    Parameters
    ----------
    earth : EarthModel
    lat, alt : float
        Site latitude (rad) and altitude (m).
    C_n_b : array_like, shape (3, 3)
        Body-to-NED attitude of the vehicle.
    duration : float
        Length, s (a whole number of sensor intervals is used: ``round(duration * rate)``).
    sensor_rate : float
        Hz.

    Returns
    -------
    delta_theta, delta_v : ndarray, shape (N, 3)
        rad and m/s.
    """
    import numpy as np

    n = round(float(duration) * float(sensor_rate))
    if n < 1:
        raise LinerrError(
            f"alignment duration {duration!r} s is shorter than one sensor interval at "
            f"{sensor_rate!r} Hz"
        )
    f_n, w_n = stationary_reference(earth, lat, alt)
    C = np.asarray(C_n_b, dtype=float)
    dt = 1.0 / float(sensor_rate)
    dth = np.tile(C.T @ w_n * dt, (n, 1))
    dv = np.tile(C.T @ f_n * dt, (n, 1))
    return dth, dv
