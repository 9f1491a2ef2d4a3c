"""The profile segment language: specs, parsing and validation of the ``[profile]`` table.

A profile is a start state and a list of segments flown one after another. Every segment starts
from the state the previous one left (speed, flight-path angle, heading, turn rate, altitude), so
segments only say what changes. See ``docs/profile.md`` for the reference and an example::

    [profile]
    name = "demo"
    [profile.start]
    lat = "39.8 deg"
    lon = "-84.05 deg"
    alt = "5000 ft"
    mach = 0.5                 # or speed = "550 ft/s" (true airspeed; no wind)
    heading = "0 deg"
    [[profile.segment]]
    type = "level"
    duration = "100 s"
    [[profile.segment]]
    type = "turn"
    bank = "30 deg"
    revolutions = 1

Values carry their units (parsed by :func:`linerr.units.parse_quantity`); a bare number is SI.
Errors are :class:`~linerr.errors.ScenarioError` naming the key path, e.g.
``profile.segment[3].bank: ...`` (segments are counted from 0, in file order).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any

from linerr.errors import LinerrError, ScenarioError
from linerr.units import parse_quantity

if TYPE_CHECKING:
    from linerr.earth import EarthModel

__all__ = [
    "DEFAULTS",
    "LOAD_FACTOR_LIMIT",
    "MAX_DURATION",
    "MAX_SAMPLES",
    "SEGMENT_KEYS",
    "SEGMENT_TYPES",
    "TRAJECTORY_BYTES_PER_SAMPLE",
    "ProfileSpec",
    "SegmentSpec",
    "StartSpec",
    "check_sample_count",
    "parse_profile",
]

LOAD_FACTOR_LIMIT = 9.0  # normal load factor (g) above which a profile is rejected
MAX_FLIGHT_PATH = math.radians(90.0)  # rad, |gamma| allowed (vertical climbs and dives; the
# Euler errors are NaN above 89 deg of pitch, the attitude-error vector att_n/e/d is not singular)
MAX_ALT = 100_000.0  # m, highest start / target altitude (the atmosphere model ends far below)
MAX_DURATION = 10 * 86400.0  # s, longest segment time value and longest profile (10 days)
MAX_SAMPLES = 10_000_000  # sensor samples of one trajectory (55.6 h at 50 Hz)
TRAJECTORY_BYTES_PER_SAMPLE = 216  # bytes a Trajectory holds per sensor sample (27 float64)
MAX_START_LAT = math.radians(89.9)  # rad, |start latitude| allowed (a route may cross a pole)
MAX_BANK = math.radians(80.0)  # rad, |bank| allowed for turns and bank-and-hold


def check_sample_count(length: float, sensor_rate: float, *, field: str = "duration") -> int:
    """Refuse, before anything is allocated, a flight that has too many sensor samples.

    Parameters
    ----------
    length : float
        Flight length, s.
    sensor_rate : float
        Sensor increment rate, Hz.
    field : str
        Key named in the message (``"analysis.duration"``).

    Returns
    -------
    int
        The number of sensor intervals, ``floor(length * sensor_rate)``.

    Raises
    ------
    LinerrError
        More than :data:`MAX_SAMPLES` samples; the message gives the memory the trajectory alone
        would hold (:data:`TRAJECTORY_BYTES_PER_SAMPLE` per sample) and the limit.
    """
    samples = length * sensor_rate
    if not samples <= MAX_SAMPLES:
        need = samples * TRAJECTORY_BYTES_PER_SAMPLE
        limit = MAX_SAMPLES * TRAJECTORY_BYTES_PER_SAMPLE
        raise LinerrError(
            f"{field}: {length:g} s ({length / 3600.0:.4g} h) at {sensor_rate:g} Hz is "
            f"{samples:.4g} sensor samples, whose trajectory alone needs about "
            f"{need / 1e9:.3g} GB; at most {MAX_SAMPLES:,} samples ({limit / 1e9:.2g} GB, "
            f"{MAX_SAMPLES / sensor_rate / 3600.0:.3g} h at {sensor_rate:g} Hz) are allowed: "
            "shorten the flight or lower analysis.sensor_rate"
        )
    return math.floor(samples + 1e-9)


#: Default values of the optional transition keys (SI).
DEFAULTS: dict[str, float] = {
    "roll_time": 2.0,  # s, time to roll into / out of a bank (turn-rate blend)
    "ramp": 1.0,  # s, rise time of a flight-path-rate pulse (and of a pull-up)
    "transition_g": 1.0,  # g, load factor increment of a pull (flight-path angle increasing)
    "push_g": 0.5,  # g, load factor decrement of a push-over (flight-path angle decreasing)
    "speed_ramp": 2.0,  # s, rise time of a longitudinal acceleration
    "accel": 0.1 * 9.80665,  # m/s^2, speed_change acceleration
    "peak_rate": math.radians(180.0),  # rad/s, snap roll peak roll rate
    "snap_ramp": 0.4,  # s, snap roll rise time of the roll rate (key "ramp" in a snap_roll)
}

_COMMON = ("type", "label")
_TRANSITIONS = ("roll_time", "ramp", "transition_g", "push_g", "speed_ramp")

#: Allowed keys per segment type (``type`` and ``label`` are allowed everywhere).
SEGMENT_KEYS: dict[str, tuple[str, ...]] = {
    "level": ("duration", "until", *_TRANSITIONS),
    "speed_change": ("to_mach", "to_speed", "accel", "speed_ramp"),
    "altitude_change": (
        "to_alt",
        "gamma",
        "rate",
        "to_mach",
        "to_speed",
        "bank",
        "bank_duration",
        *_TRANSITIONS,
    ),
    "turn": ("bank", "direction", "angle", "revolutions", "to_heading", "roll_time"),
    "bank": ("bank", "duration", "roll_time"),
    "snap_roll": ("direction", "peak_rate", "ramp", "angle"),
    "dive": ("gamma", "duration", "to_alt", "bank", *_TRANSITIONS),
    "climb": ("gamma", "duration", "to_alt", "bank", *_TRANSITIONS),
    "pull_up": ("load_factor", "to_gamma", "ramp"),
}
SEGMENT_TYPES = tuple(SEGMENT_KEYS)

_KINDS_OF_KEY = {
    "duration": "time",
    "bank_duration": "time",
    "until": "time",
    "to_alt": "length",
    "gamma": "angle",
    "rate": "velocity",
    "to_speed": "velocity",
    "accel": "acceleration",
    "bank": "angle",
    "angle": "angle",
    "to_heading": "angle",
    "peak_rate": "angular_rate",
    "to_gamma": "angle",
    "roll_time": "time",
    "ramp": "time",
    "speed_ramp": "time",
}


@dataclass(frozen=True)
class StartSpec:
    """Initial state of the aircraft (straight and level at t = 0).

    Attributes
    ----------
    lat, lon : float
        Geodetic latitude and longitude, rad.
    alt : float
        Altitude, m (>= 0).
    speed : float or None
        True airspeed, m/s (``None`` when ``mach`` is given).
    mach : float or None
        Mach number (ISA at ``alt``), when given instead of ``speed``.
    heading : float
        Initial heading (velocity azimuth), rad from north toward east.
    """

    lat: float
    lon: float
    alt: float
    speed: float | None
    mach: float | None
    heading: float


@dataclass(frozen=True)
class SegmentSpec:
    """One parsed segment. Only the keys its ``kind`` allows are set; all values SI.

    Attributes
    ----------
    index : int
        Position in the profile (0-based), used in error messages.
    kind : str
        One of :data:`SEGMENT_TYPES`.
    label : str
        Free text for plots and the timeline (defaults to the kind).
    values : dict
        The given keys in SI (rad, m, s, m/s, m/s^2, g for load factors, +1/-1 for directions,
        revolutions as a count).
    where : str
        Key path prefix of this segment, e.g. ``"profile.segment[3]"``.
    """

    index: int
    kind: str
    label: str
    values: Mapping[str, float] = field(default_factory=dict)
    where: str = "profile.segment[0]"

    def get(self, key: str, default: float | None = None) -> float | None:
        """Return the SI value of a segment key.

        Parameters
        ----------
        key : str
            Segment key (``"duration"``, ``"bank"``, ...).
        default : float, optional
            Returned when the segment does not set ``key``.

        Returns
        -------
        float or None
            The value in SI units (s, m, rad, m/s), or ``default``.
        """
        return self.values.get(key, default)

    def fail(self, key: str | None, message: str) -> ScenarioError:
        """Build an error naming this segment and one of its keys.

        Parameters
        ----------
        key : str or None
            The offending key (None: the segment as a whole).
        message : str
            What is wrong and what is allowed.

        Returns
        -------
        ScenarioError
            To be raised by the caller.
        """
        path = self.where if key is None else f"{self.where}.{key}"
        return ScenarioError(f"{path}: {message} (segment type {self.kind!r})")


@dataclass(frozen=True)
class ProfileSpec:
    """A parsed, validated flight profile.

    Attributes
    ----------
    name : str
        Profile name.
    description : str
        Free text.
    start : StartSpec
        Initial state.
    segments : tuple of SegmentSpec
        The segments in flight order.
    where : str
        Key path prefix used in error messages (``"profile"`` by default).
    """

    name: str
    description: str
    start: StartSpec
    segments: tuple[SegmentSpec, ...]
    where: str = "profile"

    def with_start(self, **changes: Any) -> ProfileSpec:
        """Return a copy with start-state fields replaced.

        Parameters
        ----------
        **changes
            :class:`StartSpec` fields and their SI values (e.g. ``lat=0.7`` rad, ``alt=3000.0`` m).

        Returns
        -------
        ProfileSpec
        """
        return replace(self, start=replace(self.start, **changes))


def _fail(path: str, message: str) -> ScenarioError:
    return ScenarioError(f"{path}: {message}")


def _quantity(value: Any, kind: str, path: str) -> float:
    if isinstance(value, bool) or not isinstance(value, str | int | float):
        raise _fail(path, f"{value!r} is not a quantity; write a number or a string with a unit")
    try:
        return float(parse_quantity(value, kind, field=path))
    except LinerrError:
        raise
    except Exception as exc:  # pragma: no cover - defensive: parse errors are UnitErrors
        raise _fail(path, f"cannot read {value!r} as a {kind}: {exc}") from exc


def _number(value: Any, path: str) -> float:
    if isinstance(value, bool):
        raise _fail(path, f"{value!r} is not a number")
    if isinstance(value, int | float):
        return float(value)
    return _quantity(value, "ratio", path)


def _direction(value: Any, path: str) -> float:
    if isinstance(value, str) and value.strip().lower() in ("right", "left"):
        return 1.0 if value.strip().lower() == "right" else -1.0
    raise _fail(path, f'{value!r} is not a direction; use "right" or "left"')


def _parse_start(raw: Any, path: str) -> StartSpec:
    if not isinstance(raw, Mapping):
        raise _fail(path, "must be a table with lat, lon, alt, mach or speed, heading")
    allowed = ("lat", "lon", "alt", "mach", "speed", "heading")
    for key in raw:
        if key not in allowed:
            raise _fail(f"{path}.{key}", f"unknown key; allowed: {', '.join(allowed)}")
    for key in ("alt",):
        if key not in raw:
            raise _fail(f"{path}.{key}", 'missing (start altitude, e.g. "5000 ft")')
    if ("mach" in raw) == ("speed" in raw):
        raise _fail(f"{path}.mach", "give exactly one of mach or speed (true airspeed)")
    lat = _quantity(raw.get("lat", "39.8 deg"), "angle", f"{path}.lat")
    if not abs(lat) <= MAX_START_LAT:
        raise _fail(
            f"{path}.lat",
            f"{math.degrees(lat):g} deg is outside [-{math.degrees(MAX_START_LAT):g}, "
            f"{math.degrees(MAX_START_LAT):g}] deg (the poles themselves are excluded: heading "
            "is undefined there)",
        )
    lon = _quantity(raw.get("lon", "-84.05 deg"), "angle", f"{path}.lon")
    alt = _quantity(raw["alt"], "length", f"{path}.alt")
    if alt < 0.0:
        raise _fail(f"{path}.alt", f"{alt:g} m is negative; altitudes are above the surface")
    if not alt <= MAX_ALT:
        raise _fail(f"{path}.alt", f"{alt:g} m is above the {MAX_ALT:g} m allowed")
    mach = speed = None
    if "mach" in raw:
        mach = _number(raw["mach"], f"{path}.mach")
        if not 0.05 <= mach <= 3.0:
            raise _fail(f"{path}.mach", f"{mach:g} is outside [0.05, 3]")
    else:
        speed = _quantity(raw["speed"], "velocity", f"{path}.speed")
        if not (speed == 0.0 or 10.0 <= speed <= 1000.0):
            raise _fail(
                f"{path}.speed",
                f"{speed:g} m/s is outside [10, 1000] m/s (or exactly 0 for a stationary run)",
            )
    heading = _quantity(raw.get("heading", 0.0), "angle", f"{path}.heading")
    return StartSpec(lat=lat, lon=lon, alt=alt, speed=speed, mach=mach, heading=heading)


def _check_range(seg: SegmentSpec, key: str, lo: float, hi: float, unit: str, scale: float) -> None:
    value = seg.values.get(key)
    if value is not None and not lo <= value <= hi:
        raise seg.fail(
            key, f"{value / scale:g} {unit} is outside [{lo / scale:g}, {hi / scale:g}] {unit}"
        )


def _parse_segment(raw: Any, index: int, where: str) -> SegmentSpec:
    path = f"{where}.segment[{index}]"
    if not isinstance(raw, Mapping):
        raise _fail(path, "must be a table ([[profile.segment]])")
    if "type" not in raw:
        raise _fail(f"{path}.type", f"missing; one of {', '.join(SEGMENT_TYPES)}")
    kind = raw["type"]
    if not isinstance(kind, str) or kind not in SEGMENT_KEYS:
        raise _fail(
            f"{path}.type", f"unknown segment type {kind!r}; one of {', '.join(SEGMENT_TYPES)}"
        )
    allowed = SEGMENT_KEYS[kind]
    for key in raw:
        if key not in allowed and key not in _COMMON:
            raise _fail(
                f"{path}.{key}",
                f"unknown key for a {kind!r} segment; allowed: {', '.join(allowed)}",
            )
    label = raw.get("label", kind)
    if not isinstance(label, str):
        raise _fail(f"{path}.label", f"{label!r} is not a string")
    values: dict[str, float] = {}
    for key, value in raw.items():
        if key in _COMMON:
            continue
        kpath = f"{path}.{key}"
        if key == "direction":
            values[key] = _direction(value, kpath)
        elif key in ("to_mach", "revolutions", "load_factor", "transition_g", "push_g"):
            values[key] = _number(value, kpath)
        elif key == "ramp" and kind == "snap_roll":
            values[key] = _quantity(value, "time", kpath)
        else:
            values[key] = _quantity(value, _KINDS_OF_KEY[key], kpath)
    seg = SegmentSpec(index=index, kind=kind, label=label, values=values, where=path)
    _validate(seg)
    return seg


def _need(seg: SegmentSpec, key: str, what: str) -> None:
    if key not in seg.values:
        raise seg.fail(key, f"missing ({what})")


def _one_of(seg: SegmentSpec, keys: tuple[str, ...], required: bool) -> None:
    given = [k for k in keys if k in seg.values]
    if len(given) > 1:
        raise seg.fail(given[1], f"give only one of {', '.join(keys)}")
    if required and not given:
        raise seg.fail(keys[0], f"missing: give one of {', '.join(keys)}")


def _validate(seg: SegmentSpec) -> None:
    v = seg.values
    deg = math.pi / 180.0
    for key in ("duration", "bank_duration", "roll_time", "ramp", "speed_ramp"):
        if key in v and not v[key] > 0.0:
            raise seg.fail(key, f"{v[key]:g} s must be positive")
    for key in ("duration", "bank_duration", "roll_time", "ramp", "speed_ramp", "until"):
        if key in v and not v[key] <= MAX_DURATION:
            raise seg.fail(
                key, f"{v[key]:g} s is longer than the {MAX_DURATION:g} s (10 days) allowed"
            )
    if "transition_g" in v and not 0.05 <= v["transition_g"] <= LOAD_FACTOR_LIMIT - 1.0:
        raise seg.fail(
            "transition_g",
            f"{v['transition_g']:g} g is outside [0.05, {LOAD_FACTOR_LIMIT - 1.0:g}] g "
            f"(load factor limit {LOAD_FACTOR_LIMIT:g} g)",
        )
    if "push_g" in v and not 0.05 <= v["push_g"] <= LOAD_FACTOR_LIMIT - 1.0:
        raise seg.fail(
            "push_g",
            f"{v['push_g']:g} g is outside [0.05, {LOAD_FACTOR_LIMIT - 1.0:g}] g (above 0.95 g "
            "the push-over reaches negative g, allowed wings level only)",
        )
    if "to_alt" in v and v["to_alt"] < 0.0:
        raise seg.fail("to_alt", f"{v['to_alt']:g} m is negative; altitudes are above the surface")
    if "to_alt" in v and not v["to_alt"] <= MAX_ALT:
        raise seg.fail("to_alt", f"{v['to_alt']:g} m is above the {MAX_ALT:g} m allowed")
    if "to_mach" in v and not 0.05 <= v["to_mach"] <= 3.0:
        raise seg.fail("to_mach", f"{v['to_mach']:g} is outside [0.05, 3]")
    _check_range(seg, "to_speed", 10.0, 1000.0, "m/s", 1.0)
    _check_range(seg, "accel", 1e-3, 50.0, "m/s^2", 1.0)
    kind = seg.kind
    if kind == "level":
        _one_of(seg, ("duration", "until"), required=True)
    elif kind == "speed_change":
        _one_of(seg, ("to_mach", "to_speed"), required=True)
    elif kind == "altitude_change":
        _need(seg, "to_alt", 'target altitude, e.g. "500 ft"')
        _one_of(seg, ("gamma", "rate"), required=False)
        _one_of(seg, ("to_mach", "to_speed"), required=False)
        _check_range(seg, "gamma", 0.1 * deg, MAX_FLIGHT_PATH, "deg", deg)
        _check_range(seg, "rate", 0.01, 300.0, "m/s", 1.0)
        _check_range(seg, "bank", -MAX_BANK, MAX_BANK, "deg", deg)
        if "bank_duration" in v and "bank" not in v:
            raise seg.fail("bank_duration", "given without bank")
    elif kind == "turn":
        _need(seg, "bank", 'bank angle of the level turn, e.g. "30 deg"')
        _check_range(seg, "bank", 1.0 * deg, MAX_BANK, "deg", deg)
        _one_of(seg, ("angle", "revolutions"), required=False)
        if "angle" in v and "to_heading" in v:
            raise seg.fail("to_heading", "give angle or to_heading, not both")
        if not any(k in v for k in ("angle", "revolutions", "to_heading")):
            raise seg.fail("angle", "missing: give angle, revolutions or to_heading")
        _check_range(seg, "angle", 1e-3 * deg, 100.0 * 2.0 * math.pi, "deg", deg)
        _check_range(seg, "revolutions", 0.0, 100.0, "revolutions", 1.0)
    elif kind == "bank":
        _need(seg, "bank", 'bank angle to hold, positive right, e.g. "45 deg"')
        _need(seg, "duration", "how long to hold the bank (roll-in included)")
        _check_range(seg, "bank", -MAX_BANK, MAX_BANK, "deg", deg)
    elif kind == "snap_roll":
        _check_range(seg, "peak_rate", 1.0 * deg, 720.0 * deg, "deg/s", deg)
        _check_range(seg, "angle", 1.0 * deg, 4.0 * 2.0 * math.pi, "deg", deg)
        if "ramp" in v and not v["ramp"] > 0.0:
            raise seg.fail("ramp", f"{v['ramp']:g} s must be positive")
    elif kind in ("dive", "climb"):
        _need(seg, "gamma", f'flight-path angle magnitude of the {kind}, e.g. "12.5 deg"')
        _check_range(seg, "gamma", 0.1 * deg, MAX_FLIGHT_PATH, "deg", deg)
        _one_of(seg, ("duration", "to_alt"), required=True)
        _check_range(seg, "bank", -MAX_BANK, MAX_BANK, "deg", deg)
    elif kind == "pull_up":
        _need(seg, "load_factor", "peak normal load factor in g, e.g. 3.5")
        n = v["load_factor"]
        if not 1.0 < n <= LOAD_FACTOR_LIMIT:
            raise seg.fail(
                "load_factor", f"{n:g} g is outside (1, {LOAD_FACTOR_LIMIT:g}] g (the limit)"
            )
        _check_range(seg, "to_gamma", -MAX_FLIGHT_PATH, MAX_FLIGHT_PATH, "deg", deg)


def parse_profile(
    raw: Mapping[str, Any], *, where: str = "profile", earth: EarthModel | None = None
) -> ProfileSpec:
    """Parse and validate the ``[profile]`` table of a scenario.

    Parameters
    ----------
    raw : mapping
        The table as read from TOML: either ``preset = "thesis"`` (a bundled profile, optionally
        with a ``start`` table overriding start fields such as ``lat``/``lon``) or ``start`` and
        ``segment`` (an array of tables), plus optional ``name`` and ``description``.
    where : str
        Key path prefix used in error messages.
    earth : EarthModel, optional
        The earth model the profile will be flown in: the test build uses its gravity at the
        start point (:func:`reference_gravity`), which is the build a trajectory in it reuses
        (:func:`linerr.profile.controls.build_controls` remembers it). Default standard gravity.

    Returns
    -------
    ProfileSpec
        The parsed profile. The segments are also test-built (controls with the gravity above)
        so that infeasible segments (underground, over the load-factor limit, transitions that
        do not fit) are reported here, naming the segment index and key.

    Raises
    ------
    ScenarioError
        Unknown segment type or key, missing or bad field, infeasible segment.
    """
    if not isinstance(raw, Mapping):
        raise _fail(where, "must be a table")
    allowed = ("preset", "name", "description", "start", "segment")
    for key in raw:
        if key not in allowed:
            raise _fail(f"{where}.{key}", f"unknown key; allowed: {', '.join(allowed)}")
    if "preset" in raw:
        if "segment" in raw:
            raise _fail(f"{where}.segment", "give either preset or segment tables, not both")
        from linerr.profile.bundled import bundled_profile_raw

        base = dict(bundled_profile_raw(raw["preset"], f"{where}.preset"))
        if "start" in raw:
            if not isinstance(raw["start"], Mapping):
                raise _fail(f"{where}.start", "must be a table")
            start_raw = dict(base.get("start", {}))
            if "mach" in raw["start"] or "speed" in raw["start"]:
                start_raw.pop("mach", None)
                start_raw.pop("speed", None)
            start_raw.update(raw["start"])
            base["start"] = start_raw
        for key in ("name", "description"):
            if key in raw:
                base[key] = raw[key]
        raw = base
    name = raw.get("name", "custom")
    description = raw.get("description", "")
    if not isinstance(name, str):
        raise _fail(f"{where}.name", f"{name!r} is not a string")
    if not isinstance(description, str):
        raise _fail(f"{where}.description", f"{description!r} is not a string")
    if "start" not in raw:
        raise _fail(f"{where}.start", "missing (table with lat, lon, alt, mach or speed, heading)")
    start = _parse_start(raw["start"], f"{where}.start")
    if "segment" not in raw:
        raise _fail(f"{where}.segment", "missing: give at least one [[profile.segment]] table")
    seg_raw = raw["segment"]
    if not isinstance(seg_raw, list | tuple) or not seg_raw:
        raise _fail(f"{where}.segment", "must be a non-empty array of tables")
    segments = tuple(_parse_segment(s, i, where) for i, s in enumerate(seg_raw))
    if start.speed == 0.0:
        for seg in segments:
            if seg.kind != "level":
                raise seg.fail(
                    None, f"a stationary start ({where}.start.speed = 0) allows only level segments"
                )
    spec = ProfileSpec(
        name=name, description=description, start=start, segments=segments, where=where
    )
    from linerr.profile.controls import build_controls

    g_ref = STANDARD_GRAVITY if earth is None else reference_gravity(earth, start)
    build_controls(spec, g_ref=g_ref)
    return spec


STANDARD_GRAVITY = 9.80665
"""m/s^2: the test build's gravity when no earth model is given."""


def reference_gravity(earth: EarthModel, start: StartSpec) -> float:
    """The gravity magnitude (m/s^2) a profile's controls are built with in an earth model:
    the model's gravity at the start point (coordination bank, turn rates, load factors)."""
    import numpy as np

    return float(np.linalg.norm(earth.gravity_n(start.lat, start.alt)))
