"""Sensor sets: the TOML format, the bundled sets and :func:`load_sensor_set`.

A sensor set is written as a table (a ``linerr/data/sensors/<name>.toml`` file, a user file, or the
``[sensors]`` table of a scenario), see ``docs/sensors.md``::

    set = "thesis-laser"            # optional: start from this set (bundled name or .toml path)
    name = "my-imu"                 # optional
    description = "..."             # optional

    [gyro]
    model = "ring-laser"            # optional label
    bias = "0.02 deg/hr"            # a bare value sets every axis

    [gyro.misalignment]
    all = "5e-5 rad"                # every axis pair
    xy = "1e-4 rad"                 # one pair overrides "all"
    ref = "data sheet 123, p. 4"    # where the numbers came from

    [gyro.bias_instability]         # a Gauss-Markov term needs its correlation time
    all = "0.5 deg/hr"              # one sigma
    correlation_time = "300 s"      # every axis of the table (required, > 0)

    [signs]                         # deterministic signs; longest matching name/prefix wins
    "gyro.bias.z" = -1

Every error names the key path (``sensors.gyro.bias.q: unknown axis "q", allowed x, y, z``).
"""

from __future__ import annotations

from collections.abc import Mapping
from importlib import resources
from pathlib import Path
from typing import Any

from linerr.errors import LinerrError, ScenarioError
from linerr.sensors.spec import (
    PLAUSIBLE_MAX,
    SENSORS,
    SensorSet,
    SourceSpec,
    matches,
    term_spec,
)
from linerr.tomlfile import parse_toml_text, read_toml_file
from linerr.units import format_quantity, parse_quantity

__all__ = [
    "DEFAULT_SENSOR_SET",
    "SENSOR_SET_NAMES",
    "load_sensor_set",
    "parse_sensor_set",
    "thesis_axis_sign",
]

DEFAULT_SENSOR_SET = "thesis-laser"
"""The set a scenario uses when it names none (Table I accelerometer + Table II laser gyro)."""

SENSOR_SET_NAMES: tuple[str, ...] = (
    "thesis-laser",
    "thesis-2dof",
    "ideal",
    "tactical",
    "tactical-gm",
    "navigation",
)
"""Names of the bundled sets (files ``linerr/data/sensors/<name>.toml``)."""

_TOP_KEYS = ("set", "name", "description", "gyro", "accel", "signs", "allow_implausible")
_SENSOR_META = {"model"}
_TERM_META = {"all", "ref", "correlation_time"}
_ACCEL_PULSE_RATE = "inverse_velocity"


def thesis_axis_sign(name: str) -> int:
    """Sign that maps a positive thesis-axes coefficient onto linerr axes.

    The thesis's body axes are x top, y right wing, z nose; linerr's are x nose, y right, z down,
    so linerr (x, y, z) = thesis (z, y, -x): only the linerr z axis is reversed. A term
    ``out_i += c * in_j * in_k ...`` changes sign once for every z among its output axis and the
    axes of its input factors: bias ``s_i``, misalignment / g-drift / angular-acceleration
    ``s_i s_j``, accelerometer nonlinearity (``a_i^2``) and g^2-drift (``a_j^2``) ``s_i``,
    cross-coupling (``a_i a_j``) ``s_j``; scale-factor errors, noise, quantization, lags and
    limits keep their sign.

    Parameters
    ----------
    name : str
        Source name (``"gyro.misalignment.xz"``).

    Returns
    -------
    int
        +1 or -1.
    """
    _, term, axes = name.split(".")
    s = {"x": 1, "y": 1, "z": -1}
    if term in {"scale_factor", "random_walk", "bias_instability", "quantization", "lag", "limit"}:
        return 1
    if term in {"bias", "nonlinearity"}:
        return s[axes[0]]
    if term == "cross_coupling":
        return s[axes[1]]
    if term == "g2_dependent":
        return s[axes[0]]
    return s[axes[0]] * s[axes[1]]


def _table(value: Any, path: str) -> Mapping[str, Any]:
    if not isinstance(value, Mapping):
        raise ScenarioError(f"{path}: expected a table, got {type(value).__name__} {value!r}")
    return value


def _parse_value(text: Any, quantity: str, kind: str, sensor: str, path: str) -> float:
    """Parse one data-sheet value; accelerometer pulse weights may be given as a pulse rate."""
    if kind == "quantization" and sensor == "accel" and isinstance(text, str):
        try:
            return parse_quantity(text, quantity, field=path)
        except LinerrError:
            rate = parse_quantity(text, _ACCEL_PULSE_RATE, field=path)
            if rate <= 0.0:
                raise ScenarioError(f"{path}: pulse rate must be > 0, got {text!r}") from None
            return 1.0 / rate
    value = parse_quantity(text, quantity, field=path)
    if value < 0.0:  # said here, where the value as typed is known
        raise ScenarioError(
            f"{path}: {text!r} is negative; a tolerance is a magnitude (>= 0), give the "
            "direction in the sign (sensors.signs)"
        )
    return value


def _correlation_time(
    kind: str, keys: tuple[str, ...], raw: Mapping[str, Any], path: str
) -> dict[str, float]:
    """Per-axis ``correlation_time`` of a term table (s): required for a Gauss-Markov term.

    A string sets every axis; a table takes ``all`` and per-axis keys (an axis key overrides
    ``all``)."""
    text = raw.get("correlation_time")
    where = f"{path}.correlation_time"
    if kind != "gauss_markov":
        if text is not None:
            raise ScenarioError(
                f"{where}: only a Gauss-Markov term (bias_instability) takes a correlation time"
            )
        return {}
    if text is None:
        raise ScenarioError(
            f"{path}: a Gauss-Markov term needs correlation_time (e.g. correlation_time = "
            f'"300 s") next to its one-sigma value(s)'
        )
    table = text if isinstance(text, Mapping) else {"all": text}
    out: dict[str, float] = {}
    for key in table:
        if key != "all" and key not in keys:
            raise ScenarioError(
                f'{where}.{key}: unknown axis "{key}", allowed {", ".join(keys)} or "all"'
            )
    order = (["all"] if "all" in table else []) + [k for k in keys if k in table]
    for key in order:
        tau = parse_quantity(table[key], "time", field=f"{where}.{key}")
        if not tau > 0.0:
            raise ScenarioError(f"{where}.{key}: must be > 0 s, got {table[key]!r}")
        for axis_key in keys if key == "all" else (key,):
            out[axis_key] = tau
    return out


def _term_values(
    sensor: str, term: str, raw: Any, path: str
) -> tuple[dict[str, tuple[float, str]], str, dict[str, float]]:
    """Per-axis (tolerance, display unit) of one term table, its ref text and its per-axis
    correlation times (s; empty for a term that is not Gauss-Markov)."""
    spec = term_spec(sensor, term, where=path.rsplit(".", 2)[0])
    keys = spec.axis_keys
    scalar = not isinstance(raw, Mapping)  # one value for every axis: its path as typed
    if scalar:
        raw = {"all": raw}
    tau = _correlation_time(spec.kind, keys, raw, path)
    out: dict[str, tuple[float, str]] = {}
    ref = raw.get("ref", "")
    if not isinstance(ref, str):
        raise ScenarioError(f"{path}.ref: must be a string, got {ref!r}")
    for key in raw:
        if key in _TERM_META or key in keys:
            continue
        if spec.axes == "axis":
            raise LinerrError(
                f'{path}.{key}: unknown axis "{key}", allowed {", ".join(keys)} or "all"'
            )
        raise LinerrError(
            f'{path}.{key}: unknown axis pair "{key}", allowed {", ".join(keys)} or "all" '
            f"(output axis first: xy = x sensor, input about / along y)"
        )
    order = (["all"] if "all" in raw else []) + [k for k in keys if k in raw]
    for key in order:
        text = raw[key]
        at = path if scalar else f"{path}.{key}"
        value = _parse_value(text, spec.quantity, spec.kind, sensor, at)
        unit = _unit_of(text) or spec.display_unit
        targets = keys if key == "all" else (key,)
        for axis_key in targets:
            out[axis_key] = (value, unit)
    return out, ref, tau


def _unit_of(text: Any) -> str:
    """The unit part of a data-sheet string, to show the value as the user wrote it."""
    if not isinstance(text, str):
        return ""
    parts = text.strip().split(None, 1)
    if len(parts) != 2 or "pulses/s" in parts[1] or "/pulse" in parts[1]:
        return ""
    return parts[1].strip()


def _load_bundled_raw(
    name: str, where: str, base_dir: Path | None
) -> tuple[Mapping[str, Any], str, Path | None]:
    """The raw table of a base set, its label and the folder its own relative names resolve in."""
    if name.endswith(".toml"):
        path = Path(name).expanduser()
        if not path.is_absolute() and base_dir is not None:
            path = base_dir / path
        if not path.is_file():
            raise ScenarioError(f"{where}.set: sensor-set file {str(path)!r} not found")
        try:
            raw, _ = read_toml_file(path)
        except ScenarioError as exc:
            raise ScenarioError(f"{where}.set: {exc}") from None
        return raw, str(path), path.resolve().parent
    if name not in SENSOR_SET_NAMES:
        raise ScenarioError(
            f'{where}.set: unknown sensor set "{name}", allowed {", ".join(SENSOR_SET_NAMES)} '
            f"or a path to a .toml file"
        )
    resource = resources.files("linerr.data").joinpath("sensors", f"{name}.toml")
    label = f"{name}.toml"
    return parse_toml_text(resource.read_text(encoding="utf-8"), label), label, None


def _build(
    raw: Mapping[str, Any], where: str, chain: tuple[str, ...], base_dir: Path | None = None
) -> tuple[dict[str, Any], dict[str, int]]:
    """Resolve a raw table (and its base chain) into source fields and per-source signs."""
    raw = _table(raw, where)
    for key in raw:
        if key not in _TOP_KEYS:
            raise ScenarioError(
                f'{where}.{key}: unknown key "{key}", allowed {", ".join(_TOP_KEYS)}'
            )
    fields: dict[str, Any] = {
        "name": "custom",
        "description": "",
        "gyro_model": "",
        "accel_model": "",
        "values": {},  # source name -> (tolerance, unit, ref)
        "tau": {},  # source name -> correlation time, s (Gauss-Markov terms)
    }
    signs: dict[str, int] = {}
    base = raw.get("set")
    if base is not None:
        if not isinstance(base, str):
            raise ScenarioError(f"{where}.set: must be a set name or .toml path, got {base!r}")
        if base in chain:
            raise ScenarioError(f"{where}.set: circular base sets {' -> '.join((*chain, base))}")
        base_raw, label, base_folder = _load_bundled_raw(base, where, base_dir)
        fields, signs = _build(base_raw, f"{label}: sensors", (*chain, base), base_folder)
        _check_plausible(fields["values"], base_raw, f"{label}: sensors")
        fields = {**fields, "values": dict(fields["values"]), "tau": dict(fields["tau"])}
    for key in ("name", "description"):
        if key in raw:
            if not isinstance(raw[key], str):
                raise ScenarioError(f"{where}.{key}: must be a string, got {raw[key]!r}")
            fields[key] = raw[key]
    for sensor in SENSORS:
        if sensor not in raw:
            continue
        table = _table(raw[sensor], f"{where}.{sensor}")
        for term, value in table.items():
            if term in _SENSOR_META:
                if not isinstance(value, str):
                    raise ScenarioError(f"{where}.{sensor}.{term}: must be a string")
                fields[f"{sensor}_model"] = value
                continue
            path = f"{where}.{sensor}.{term}"
            term_spec(sensor, term, where=where)
            per_axis, ref, tau = _term_values(sensor, term, value, path)
            for axis_key, (tol, unit) in per_axis.items():
                fields["values"][f"{sensor}.{term}.{axis_key}"] = (tol, unit, ref)
                if axis_key in tau:
                    fields["tau"][f"{sensor}.{term}.{axis_key}"] = tau[axis_key]
    if "signs" in raw:
        table = _table(raw["signs"], f"{where}.signs")
        names = list(fields["values"])
        for pattern, sign in sorted(table.items(), key=lambda kv: len(kv[0])):
            path = f"{where}.signs.{pattern}"
            if isinstance(sign, bool) or sign not in (1, -1):
                raise ScenarioError(f"{path}: sign must be +1 or -1, got {sign!r}")
            hit = [n for n in names if matches(n, pattern)]
            if not hit:
                raise ScenarioError(
                    f'{path}: "{pattern}" matches no source of this set; give a source name '
                    f'or group such as "gyro.bias.z" or "accel.misalignment"'
                )
            for n in hit:
                signs[n] = int(sign)
    return fields, signs


def _allowed_implausible(raw: Mapping[str, Any], where: str) -> tuple[str, ...]:
    """Term groups the table exempts from :data:`PLAUSIBLE_MAX` (``("*",)`` for all)."""
    value = raw.get("allow_implausible", False)
    if value is True:
        return ("*",)
    if value is False:
        return ()
    if isinstance(value, list) and all(isinstance(v, str) for v in value):
        for prefix in value:
            if prefix not in PLAUSIBLE_MAX:
                raise ScenarioError(
                    f'{where}.allow_implausible: unknown term "{prefix}", allowed '
                    f"{', '.join(PLAUSIBLE_MAX)}"
                )
        return tuple(value)
    raise ScenarioError(
        f"{where}.allow_implausible: must be true, false or a list of terms such as "
        f'["gyro.bias"], got {value!r}'
    )


def _check_plausible(
    values: Mapping[str, tuple[float, str, str]], raw: Mapping[str, Any], where: str
) -> None:
    """Refuse tolerances above :data:`PLAUSIBLE_MAX` that the table sets itself."""
    allowed = _allowed_implausible(raw, where)
    if "*" in allowed:
        return
    own = {f"{sensor}.{term}" for sensor in SENSORS for term in _table(raw.get(sensor, {}), "")}
    for name, (tol, unit, _ref) in values.items():
        prefix = name.rsplit(".", 1)[0]
        if prefix not in own or prefix in allowed or prefix not in PLAUSIBLE_MAX:
            continue
        spec = term_spec(*prefix.split("."), where=where)
        bound = PLAUSIBLE_MAX[prefix]
        if tol > parse_quantity(bound, spec.quantity, field=prefix) * (1.0 + 1e-12):
            shown = format_quantity(tol, unit or spec.display_unit, precision=6)
            raise ScenarioError(
                f"{where}.{name}: {shown} is above the plausible {bound} for {prefix}; if it is "
                f'meant, add allow_implausible = ["{prefix}"] to the sensor table'
            )


def parse_sensor_set(
    raw: Mapping[str, Any], *, where: str = "sensors", base_dir: str | Path | None = None
) -> SensorSet:
    """Build a :class:`SensorSet` from a raw table (a parsed TOML file or ``[sensors]`` table).

    Parameters
    ----------
    raw : mapping
        Keys ``set``, ``name``, ``description``, ``gyro``, ``accel``, ``signs`` (docs/sensors.md).
    where : str, optional
        Key-path prefix of error messages (``"thesis.toml: sensors"``).
    base_dir : str or Path, optional
        Folder a relative ``set = "file.toml"`` is resolved in (the folder of the file that holds
        the table); default the working directory. A set file's own ``set`` resolves in that
        file's folder.

    Returns
    -------
    SensorSet

    Raises
    ------
    ScenarioError, LinerrError, UnitError
        Unknown key, term, axis or set; value of the wrong dimension; negative tolerance; bad sign;
        a tolerance above :data:`linerr.sensors.spec.PLAUSIBLE_MAX` that ``allow_implausible``
        does not exempt.
    """
    fields, signs = _build(raw, where, (), None if base_dir is None else Path(base_dir))
    _check_plausible(fields["values"], raw, where)
    sources = []
    for name, (tol, unit, ref) in fields["values"].items():
        try:
            sources.append(
                SourceSpec(
                    name,
                    tol,
                    sign=signs.get(name, 1),
                    display_unit=unit,
                    ref=ref,
                    correlation_time=fields["tau"].get(name, 0.0),
                )
            )
        except LinerrError as exc:
            message = str(exc)
            if message.startswith("sensors."):
                message = f"{where}." + message[len("sensors.") :]
            raise type(exc)(message) from None
    return SensorSet(
        name=fields["name"],
        sources=tuple(sources),
        description=fields["description"],
        gyro_model=fields["gyro_model"],
        accel_model=fields["accel_model"],
    )


def load_sensor_set(name_or_raw: str | Mapping[str, Any], *, where: str = "sensors") -> SensorSet:
    """Load a bundled set by name, a ``.toml`` file, or a raw ``[sensors]`` table.

    Parameters
    ----------
    name_or_raw : str or mapping
        A bundled name (:data:`SENSOR_SET_NAMES`), a path ending in ``.toml``, or a table as in
        :func:`parse_sensor_set` (``{"set": "thesis-laser", "gyro": {"bias": {"x": ...}}}``).
    where : str, optional
        Key-path prefix of error messages.

    Returns
    -------
    SensorSet
    """
    if isinstance(name_or_raw, str):
        return parse_sensor_set({"set": name_or_raw}, where=where)
    if isinstance(name_or_raw, Mapping):
        return parse_sensor_set(name_or_raw, where=where)
    raise ScenarioError(
        f"{where}: expected a sensor-set name or table, got {type(name_or_raw).__name__}"
    )
