"""Declarative specs of the inertial-sensor error terms.

One :class:`TermSpec` per kind of term (``gyro.bias``, ``accel.cross_coupling``, ...) fixes what the
term is: its sensor, its kind (how it acts), the physical quantity of its coefficient, which axis
keys it takes and its display unit. One :class:`SourceSpec` per (term, axis) carries the number: the
tolerance in SI, its sign, the unit it is shown in and where the number came from. A
:class:`SensorSet` is an ordered tuple of source specs. The same objects drive the nonlinear
corruption of increments (:func:`linerr.sensors.corrupt_increments`) and the first-order error
inputs of the linear model (:func:`linerr.sensors.error_inputs`).

Source names are dotted: ``<sensor>.<term>.<axes>``, e.g. ``gyro.bias.x``,
``gyro.misalignment.xy`` (x gyro sensing the rate about y), ``accel.cross_coupling.xz``. A prefix
(``gyro``, ``gyro.bias``, ``accel.misalignment``) names a group; ``*`` wildcards are allowed in
patterns (``*.bias``, ``gyro.*.x``). Axes are linerr body axes x forward, y right, z down.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from fnmatch import fnmatchcase
from types import MappingProxyType

from linerr.errors import LinerrError
from linerr.units import SI_UNIT, to_unit

__all__ = [
    "AXES",
    "KINDS",
    "PLAUSIBLE_MAX",
    "SENSORS",
    "TERMS",
    "SensorSet",
    "SourceSpec",
    "TermSpec",
    "match_sources",
    "matches",
    "source_names",
    "term_spec",
]

AXES: tuple[str, ...] = ("x", "y", "z")
"""Sensor axes = body axes: x forward (nose), y right wing, z down."""

SENSORS: tuple[str, ...] = ("gyro", "accel")
"""The two sensor triads."""

KINDS: tuple[str, ...] = (
    "constant",
    "white_noise",
    "gauss_markov",
    "quantization",
    "lag",
    "limit",
)
"""How a term acts.

``constant``
    A random constant (bias, misalignment, scale-factor error, g-sensitivity, ...): linear or
    quadratic in the signal, drawn at its tolerance (deterministic) or as N(0, tolerance^2).
``white_noise``
    A white-noise density (angle / velocity random walk); the tolerance is the density.
``gauss_markov``
    A stationary first-order Gauss-Markov process (bias instability): the tolerance is its
    one-sigma value ``sigma``, :attr:`SourceSpec.correlation_time` its correlation time ``tau``
    (``b' = -b / tau + w``, ``E[w w] = 2 sigma^2 / tau``; see ``docs/stochastic.md``).
``quantization``
    The pulse weight (1 / scale factor), with the fractional remainder carried.
``lag``
    A first-order lag time constant (s); kept at its nominal value in random draws.
``limit``
    The output limiter (accelerometer +-10 g); no first-order input.
"""

_AXIS_FORMS = ("axis", "pair", "pair_all")
_PAIRS = tuple(a + b for a in AXES for b in AXES if a != b)
_PAIRS_ALL = tuple(a + b for a in AXES for b in AXES)
_KEYS_OF_FORM = {"axis": AXES, "pair": _PAIRS, "pair_all": _PAIRS_ALL}


@dataclass(frozen=True)
class TermSpec:
    """What one kind of sensor term is (not its value).

    Parameters
    ----------
    sensor : str
        ``"gyro"`` or ``"accel"``.
    term : str
        Term name, the middle part of the source name (``"bias"``, ``"misalignment"``, ...).
    kind : str
        One of :data:`KINDS`.
    quantity : str
        The :mod:`linerr.units` kind of the coefficient (``"angular_rate"`` for a gyro bias).
    axes : str
        ``"axis"`` (keys x, y, z), ``"pair"`` (xy, xz, yx, yz, zx, zy: output axis, then the other
        axis) or ``"pair_all"`` (the nine pairs xx ... zz).
    display_unit : str
        Unit the term is shown in by default.
    definition : str
        The term as applied (in the increment chain), for documentation and reports.
    """

    sensor: str
    term: str
    kind: str
    quantity: str
    axes: str
    display_unit: str
    definition: str

    def __post_init__(self) -> None:
        if self.sensor not in SENSORS:
            raise LinerrError(f"TermSpec.sensor: {self.sensor!r}, allowed {', '.join(SENSORS)}")
        if self.kind not in KINDS:
            raise LinerrError(f"TermSpec.kind: {self.kind!r}, allowed {', '.join(KINDS)}")
        if self.quantity not in SI_UNIT:
            raise LinerrError(f"TermSpec.quantity: unknown quantity kind {self.quantity!r}")
        if self.axes not in _AXIS_FORMS:
            raise LinerrError(f"TermSpec.axes: {self.axes!r}, allowed {', '.join(_AXIS_FORMS)}")

    @property
    def prefix(self) -> str:
        """``"<sensor>.<term>"``, the group name of the term's sources."""
        return f"{self.sensor}.{self.term}"

    @property
    def axis_keys(self) -> tuple[str, ...]:
        """The axis keys the term takes (``("x", "y", "z")`` or the pairs)."""
        return _KEYS_OF_FORM[self.axes]

    @property
    def si_unit(self) -> str:
        """SI unit of the coefficient."""
        return SI_UNIT[self.quantity]


def _t(
    sensor: str, term: str, kind: str, quantity: str, axes: str, unit: str, text: str
) -> TermSpec:
    return TermSpec(sensor, term, kind, quantity, axes, unit, text)


_TERM_LIST = (
    # gyro (ring-laser terms first, then the two-degree-of-freedom extras)
    _t("gyro", "bias", "constant", "angular_rate", "axis", "deg/hr", "+ b_i dt"),
    _t("gyro", "misalignment", "constant", "angle", "pair", "urad", "+ m_ij dtheta_j"),
    _t(
        "gyro", "scale_factor", "constant", "ratio", "axis", "ppm", "x (1 + e_i) after quantization"
    ),
    _t(
        "gyro",
        "random_walk",
        "white_noise",
        "angle_random_walk",
        "axis",
        "deg/sqrt(hr)",
        "+ N_i sqrt(dt) n_k, n_k ~ N(0, 1)",
    ),
    _t(
        "gyro",
        "bias_instability",
        "gauss_markov",
        "angular_rate",
        "axis",
        "deg/hr",
        "+ b_i(t) dt, b_i first-order Gauss-Markov (sigma_i, tau_i)",
    ),
    _t("gyro", "quantization", "quantization", "angle", "axis", "arcsec", "pulse weight w_i"),
    _t("gyro", "lag", "lag", "time", "axis", "s", "first-order lag 1/(tau_i s + 1)"),
    _t(
        "gyro",
        "g_dependent",
        "constant",
        "rate_per_acceleration",
        "pair_all",
        "deg/hr/g",
        "+ D_ij a_j dt",
    ),
    _t(
        "gyro",
        "g2_dependent",
        "constant",
        "rate_per_acceleration2",
        "pair_all",
        "deg/hr/g^2",
        "+ E_ij a_j^2 dt",
    ),
    _t("gyro", "rate_dependent", "constant", "ratio", "pair_all", "ppm", "+ K_ij omega_j dt"),
    _t(
        "gyro",
        "angular_acceleration",
        "constant",
        "time",
        "pair_all",
        "deg/hr/(deg/s^2)",
        "+ J_ij domega_j/dt dt",
    ),
    # accelerometer
    _t("accel", "bias", "constant", "acceleration", "axis", "ug", "+ b_i dt"),
    _t("accel", "misalignment", "constant", "angle", "pair", "urad", "+ m_ij dv_j"),
    _t(
        "accel",
        "scale_factor",
        "constant",
        "ratio",
        "axis",
        "ppm",
        "x (1 + e_i) after quantization",
    ),
    _t(
        "accel",
        "random_walk",
        "white_noise",
        "velocity_random_walk",
        "axis",
        "ft/s/sqrt(hr)",
        "+ N_i sqrt(dt) n_k, n_k ~ N(0, 1)",
    ),
    _t(
        "accel",
        "bias_instability",
        "gauss_markov",
        "acceleration",
        "axis",
        "ug",
        "+ b_i(t) dt, b_i first-order Gauss-Markov (sigma_i, tau_i)",
    ),
    _t("accel", "quantization", "quantization", "velocity", "axis", "ft/s", "pulse weight w_i"),
    _t("accel", "lag", "lag", "time", "axis", "s", "first-order lag 1/(tau_i s + 1)"),
    _t(
        "accel",
        "nonlinearity",
        "constant",
        "inverse_acceleration",
        "axis",
        "ug/g^2",
        "+ C_ii a_i^2 dt",
    ),
    _t(
        "accel",
        "cross_coupling",
        "constant",
        "inverse_acceleration",
        "pair",
        "ug/g^2",
        "+ C_ij a_i a_j dt",
    ),
    _t("accel", "limit", "limit", "acceleration", "axis", "g", "clip a_i to +-L_i"),
)

PLAUSIBLE_MAX: Mapping[str, str] = MappingProxyType(
    {
        # Each bound lies well beyond the worst inertial sensor a strapdown INS study would use
        # (uncompensated consumer MEMS), so a value above it is a typing or unit mistake; past
        # these the first-order model is no longer a meaningful answer either.
        "gyro.bias": "10 deg/s",
        "gyro.misalignment": "5 deg",
        "gyro.scale_factor": "10 %",
        "gyro.random_walk": "10 deg/sqrt(hr)",
        "gyro.bias_instability": "10 deg/s",
        "gyro.quantization": "1 deg",
        "gyro.lag": "1 s",
        "gyro.g_dependent": "1000 deg/hr/g",
        "gyro.g2_dependent": "1000 deg/hr/g^2",
        "gyro.rate_dependent": "10 %",
        "gyro.angular_acceleration": "0.1 s",
        "accel.bias": "0.1 g",
        "accel.misalignment": "5 deg",
        "accel.scale_factor": "10 %",
        "accel.random_walk": "30 ft/s/sqrt(hr)",
        "accel.bias_instability": "0.1 g",
        "accel.quantization": "1 ft/s",
        "accel.lag": "1 s",
        "accel.nonlinearity": "10000 ug/g^2",
        "accel.cross_coupling": "10000 ug/g^2",
        "accel.limit": "1000 g",
    }
)
"""Term group -> largest plausible tolerance, as a data-sheet string. A sensor-set file with a
larger value is refused unless its ``allow_implausible`` key names the term (or is ``true``)."""

TERMS: Mapping[str, TermSpec] = MappingProxyType({t.prefix: t for t in _TERM_LIST})
"""``"<sensor>.<term>"`` -> :class:`TermSpec`, in the canonical order of source lists."""

_TERM_ORDER = {prefix: i for i, prefix in enumerate(TERMS)}


def _terms_of(sensor: str) -> tuple[str, ...]:
    return tuple(t.term for t in _TERM_LIST if t.sensor == sensor)


def term_spec(sensor: str, term: str, *, where: str = "sensors") -> TermSpec:
    """Look up a term, raising a message that lists what is allowed.

    Parameters
    ----------
    sensor, term : str
        ``"gyro"`` / ``"accel"`` and the term name.
    where : str, optional
        Key-path prefix for the error message.

    Returns
    -------
    TermSpec

    Raises
    ------
    LinerrError
        If the sensor or the term is unknown.
    """
    if sensor not in SENSORS:
        raise LinerrError(f'{where}: unknown sensor "{sensor}", allowed {", ".join(SENSORS)}')
    spec = TERMS.get(f"{sensor}.{term}")
    if spec is None:
        allowed = ", ".join(_terms_of(sensor))
        raise LinerrError(f'{where}.{sensor}.{term}: unknown term "{term}", allowed {allowed}')
    return spec


def _parse_name(name: str, where: str) -> tuple[TermSpec, str]:
    if not isinstance(name, str):
        raise LinerrError(f"{where}: source name must be a string, got {name!r}")
    parts = name.split(".")
    if len(parts) != 3:
        raise LinerrError(
            f'{where}: source name "{name}" must be <sensor>.<term>.<axes>, e.g. "gyro.bias.x"'
        )
    sensor, term, axes = parts
    spec = term_spec(sensor, term, where=where)
    if axes not in spec.axis_keys:
        word = "axis" if spec.axes == "axis" else "axis pair"
        raise LinerrError(
            f'{where}.{sensor}.{term}.{axes}: unknown {word} "{axes}", allowed '
            f"{', '.join(spec.axis_keys)}"
        )
    return spec, axes


@dataclass(frozen=True)
class SourceSpec:
    """One error source: a term on one axis (or axis pair) with its tolerance.

    Parameters
    ----------
    name : str
        Dotted source name ``<sensor>.<term>.<axes>`` (``"gyro.misalignment.xy"``).
    tolerance : float
        Tolerance in SI (:attr:`si_unit`), >= 0: the deterministic value before the sign, the one
        sigma of a random draw, the noise density, the pulse weight, the lag time constant or the
        limit, depending on :attr:`kind`.
    sign : int, optional
        +1 or -1, applied in deterministic draws.
    display_unit : str, optional
        Unit for display; defaults to the term's; must have the coefficient's dimension.
    ref : str, optional
        Where the number came from (data sheet, table, assumption).
    correlation_time : float, optional
        Correlation time ``tau`` of a ``gauss_markov`` source, s (> 0, finite, required for that
        kind); 0 for every other kind.

    Attributes
    ----------
    kind : str
        The term's kind (:data:`KINDS`).
    si_unit : str
        SI unit of :attr:`tolerance`.
    sensor, term, axes : str
        The three parts of the name.
    axis : int
        Index (0, 1, 2) of the sensor output axis the source acts on.
    partner : int or None
        Index of the second axis of a pair term (the input axis), else None.

    Raises
    ------
    LinerrError
        Unknown sensor, term or axis, negative or non-finite tolerance, sign not +-1, a missing,
        zero, negative or non-finite correlation time of a ``gauss_markov`` source, or a
        correlation time on another kind.
    UnitError
        Display unit of the wrong dimension.
    """

    name: str
    tolerance: float
    sign: int = 1
    display_unit: str = ""
    ref: str = ""
    correlation_time: float = 0.0
    kind: str = field(init=False)
    si_unit: str = field(init=False)

    def __post_init__(self) -> None:
        where = "sensors"
        spec, _ = _parse_name(self.name, where)
        path = f"{where}.{self.name}"
        tol = self.tolerance
        if isinstance(tol, bool) or not isinstance(tol, int | float):
            raise LinerrError(f"{path}: tolerance must be a number (SI), got {tol!r}")
        tol = float(tol)
        if not math.isfinite(tol):
            raise LinerrError(f"{path}: tolerance must be finite, got {tol!r}")
        if tol < 0.0:
            raise LinerrError(
                f"{path}: negative tolerance {tol:g} {spec.si_unit}; a tolerance is a magnitude "
                f"(>= 0), give the direction in the sign (sensors.signs)"
            )
        if spec.kind == "limit" and tol == 0.0:
            raise LinerrError(f"{path}: a limit must be > 0, got 0")
        if isinstance(self.sign, bool) or self.sign not in (1, -1):
            raise LinerrError(f"{path}: sign must be +1 or -1, got {self.sign!r}")
        tau = _check_correlation_time(self.correlation_time, spec.kind, path)
        object.__setattr__(self, "correlation_time", tau)
        unit = self.display_unit or spec.display_unit
        to_unit(1.0, unit, kind=spec.quantity, field=f"{path}.display_unit")
        object.__setattr__(self, "tolerance", tol)
        object.__setattr__(self, "sign", int(self.sign))
        object.__setattr__(self, "display_unit", unit)
        object.__setattr__(self, "kind", spec.kind)
        object.__setattr__(self, "si_unit", spec.si_unit)

    @functools.cached_property  # immutable source: derived once (a Monte Carlo asks per run)
    def spec(self) -> TermSpec:
        """The :class:`TermSpec` of this source."""
        return TERMS[self.prefix]

    @functools.cached_property
    def sensor(self) -> str:
        """``"gyro"`` or ``"accel"``."""
        return self.name.split(".")[0]

    @functools.cached_property
    def term(self) -> str:
        """Term name (``"bias"``)."""
        return self.name.split(".")[1]

    @functools.cached_property
    def axes(self) -> str:
        """Axis key (``"x"`` or a pair ``"xy"``)."""
        return self.name.split(".")[2]

    @functools.cached_property
    def prefix(self) -> str:
        """``"<sensor>.<term>"``."""
        return self.name.rsplit(".", 1)[0]

    @functools.cached_property
    def axis(self) -> int:
        """Index of the output axis the source acts on."""
        return AXES.index(self.axes[0])

    @functools.cached_property
    def partner(self) -> int | None:
        """Index of the input axis of a pair term, None for a single-axis term."""
        return AXES.index(self.axes[1]) if len(self.axes) == 2 else None

    @property
    def quantity(self) -> str:
        """:mod:`linerr.units` kind of the coefficient."""
        return self.spec.quantity

    @property
    def sheet_unit(self) -> str:
        """The unit a data sheet states this tolerance in, for tables and sliders.

        :attr:`display_unit` (the unit the value was written in), except a small angle written
        in radians (a misalignment ``"5e-5 rad"``, a pulse weight in rad), which is shown in its
        term's own unit, :attr:`TermSpec.display_unit` (``urad`` for a misalignment, ``arcsec``
        for a quantization), as data sheets state them.

        Returns
        -------
        str
        """
        if self.quantity == "angle" and float(to_unit(1.0, self.display_unit)) == 1.0:
            return self.spec.display_unit
        return self.display_unit

    @property
    def deterministic_value(self) -> float:
        """``sign * tolerance`` (SI): the thesis's deterministic value."""
        return self.sign * self.tolerance

    def display(self, *, precision: int = 4) -> str:
        """The tolerance in :attr:`display_unit`.

        Parameters
        ----------
        precision : int
            Significant digits.

        Returns
        -------
        str
            E.g. ``"0.01 deg/hr"``.
        """
        value = float(to_unit(self.tolerance, self.display_unit))
        return f"{value:.{precision}g} {self.display_unit}"


def _check_correlation_time(value: object, kind: str, path: str) -> float:
    """The correlation time (s) of a source: > 0 for a Gauss-Markov source, 0 for the others."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise LinerrError(f"{path}: correlation_time must be a number (s), got {value!r}")
    tau = float(value)
    if kind != "gauss_markov":
        if tau != 0.0:
            raise LinerrError(
                f"{path}: correlation_time {tau:g} s is only allowed on a gauss_markov term "
                f"(bias_instability), this term is {kind}"
            )
        return 0.0
    if not (math.isfinite(tau) and tau > 0.0):
        raise LinerrError(
            f"{path}: correlation_time must be a finite time > 0 s for a Gauss-Markov term, "
            f"got {value!r} s"
        )
    return tau


def _order_key(source: SourceSpec) -> tuple[int, int]:
    return (_TERM_ORDER[source.prefix], TERMS[source.prefix].axis_keys.index(source.axes))


@dataclass(frozen=True)
class SensorSet:
    """An ordered, validated set of error sources for one gyro triad and one accelerometer triad.

    Parameters
    ----------
    name : str
        Set name (``"thesis-laser"``).
    sources : tuple of SourceSpec
        The sources; sorted into canonical order (term order of :data:`TERMS`, then axes). Names
        must be unique.
    description : str, optional
    gyro_model, accel_model : str, optional
        Instrument class labels (``"ring-laser"``, ``"two-dof"``, ``"quartz-flexure"``).
    """

    name: str
    sources: tuple[SourceSpec, ...]
    description: str = ""
    gyro_model: str = ""
    accel_model: str = ""
    _by_name: Mapping[str, SourceSpec] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        seen: dict[str, SourceSpec] = {}
        for src in self.sources:
            if not isinstance(src, SourceSpec):
                raise LinerrError(f"sensors: {self.name}: expected SourceSpec, got {src!r}")
            if src.name in seen:
                raise LinerrError(f"sensors: {self.name}: duplicate source {src.name!r}")
            seen[src.name] = src
        ordered = tuple(sorted(self.sources, key=_order_key))
        object.__setattr__(self, "sources", ordered)
        object.__setattr__(self, "_by_name", MappingProxyType({s.name: s for s in ordered}))

    def __reduce__(self) -> tuple[type[SensorSet], tuple[object, ...]]:
        """Pickle by the constructor fields (the name index is rebuilt), so a set travels to
        worker processes as it is."""
        return (
            type(self),
            (self.name, self.sources, self.description, self.gyro_model, self.accel_model),
        )

    @property
    def names(self) -> tuple[str, ...]:
        """All source names, in order."""
        return tuple(s.name for s in self.sources)

    def __contains__(self, name: object) -> bool:
        return name in self._by_name

    def __len__(self) -> int:
        return len(self.sources)

    def source(self, name: str) -> SourceSpec:
        """Return one source by name.

        Parameters
        ----------
        name : str
            Source name (``"gyro.bias.x"``).

        Returns
        -------
        SourceSpec

        Raises
        ------
        LinerrError
            When the set has no such source; the message names the close matches.
        """
        try:
            return self._by_name[name]
        except KeyError:
            prefix = name.rsplit(".", 1)[0]
            near = [n for n in self._by_name if n.startswith(prefix)] or list(self._by_name)[:6]
            raise LinerrError(
                f'sensors: no source "{name}" in set "{self.name}"; e.g. {", ".join(near)}'
            ) from None

    def select(self, patterns: str | Iterable[str] | None = None) -> tuple[SourceSpec, ...]:
        """Sources matching any of the patterns.

        Parameters
        ----------
        patterns : str or iterable of str, optional
            Names, prefixes (``"gyro.bias"``) or ``*`` wildcards; None selects every source.

        Returns
        -------
        tuple of SourceSpec
            In set order.
        """
        if patterns is None:
            return self.sources
        keep = set(match_sources(self, patterns))
        return tuple(s for s in self.sources if s.name in keep)


def matches(name: str, pattern: str) -> bool:
    """Whether source `name` belongs to `pattern`.

    A pattern is a full name (``gyro.bias.x``), a dotted prefix naming a group (``gyro``,
    ``gyro.bias``, ``accel.misalignment``) or a wildcard pattern (``*.bias``, ``gyro.*.x``), where a
    wildcard pattern also matches as a prefix (``*.bias`` matches ``gyro.bias.x``).

    Parameters
    ----------
    name, pattern : str

    Returns
    -------
    bool
    """
    if "*" in pattern or "?" in pattern:
        return fnmatchcase(name, pattern) or fnmatchcase(name, pattern + ".*")
    return name == pattern or name.startswith(pattern + ".")


def match_sources(
    sensor_set: SensorSet, patterns: str | Iterable[str], *, where: str = "sensors"
) -> tuple[str, ...]:
    """Names of the sources of `sensor_set` matching any of `patterns`, in set order.

    Parameters
    ----------
    sensor_set : SensorSet
    patterns : str or iterable of str
        Names, prefixes or wildcard patterns (:func:`matches`).
    where : str, optional
        Key-path prefix for the error message.

    Returns
    -------
    tuple of str

    Raises
    ------
    LinerrError
        If a pattern matches no source of the set (a typo must not silently select nothing).
    """
    pats = [patterns] if isinstance(patterns, str) else list(patterns)
    names = sensor_set.names
    hit: set[str] = set()
    for pat in pats:
        if not isinstance(pat, str) or not pat:
            raise LinerrError(f"{where}: source pattern must be a non-empty string, got {pat!r}")
        found = [n for n in names if matches(n, pat)]
        if not found:
            groups = sorted({n.rsplit(".", 1)[0] for n in names})
            raise LinerrError(
                f'{where}: "{pat}" matches no source of set "{sensor_set.name}"; groups: '
                f"{', '.join(groups) or '(none: the set is empty)'}"
            )
        hit.update(found)
    return tuple(n for n in names if n in hit)


def source_names(sensor_set: SensorSet, prefix: str | None = None) -> tuple[str, ...]:
    """Source names of a set, optionally only those in a group.

    Parameters
    ----------
    sensor_set : SensorSet
    prefix : str, optional
        Group (``"gyro"``, ``"gyro.bias"``, ``"accel.misalignment"``) or wildcard pattern; an
        unknown group raises.

    Returns
    -------
    tuple of str
        In the set's canonical order.
    """
    if prefix is None:
        return sensor_set.names
    return match_sources(sensor_set, prefix)
