"""Unit parsing and conversion at the edges of the library.

Everything inside linerr is SI (m, s, rad, m/s, m/s^2, rad/s). Scenario files, sensor data sheets
and reports use other units; this module converts between the two. It is built on :mod:`pint`,
through one private :class:`pint.UnitRegistry` that is created on first use (importing this module
does not import pint).

Quantity kinds
--------------
:func:`parse_quantity` checks the physical kind of what it parses. The kinds, their SI units
(:data:`SI_UNIT`) and examples (:data:`KIND_EXAMPLES`):

========================== ===================== =============================================
kind                       SI unit               examples
========================== ===================== =============================================
``angle``                  rad                   "1.57 arcsec", "45 deg", "2 mrad", "5e-5 rad"
``angular_rate``           rad/s                 "0.01 deg/hr", "10 deg/s", "1 meru"
``acceleration``           m/s^2                 "50 ug", "10 g", "3 ft/s^2"
``ratio``                  1                     "100 ppm", "5 %", "3 ppb"
``angle_random_walk``      rad/sqrt(s)           "0.005 deg/sqrt(hr)", "0.1 deg/hr/sqrt(Hz)"
``velocity_random_walk``   m/s/sqrt(s)           "0.01 m/s/sqrt(hr)", "50 ug/sqrt(Hz)"
``length``                 m                     "5000 ft", "12 nmi", "3 km"
``velocity``               m/s                   "3 ft/s", "300 kn"
``time``                   s                     "7 s", "1e-6 s", "2 hr"
``frequency``              Hz                    "50 Hz"
``inverse_acceleration``   s^2/m                 "19.6 ug/g^2" (accelerometer nonlinearity)
``rate_per_acceleration``  rad/s/(m/s^2)         "0.02 deg/hr/g" (g-sensitive drift)
``rate_per_acceleration2`` rad/s/(m/s^2)^2       "0.05 deg/hr/g^2" (g^2-sensitive drift)
``inverse_velocity``       s/m                   "32000 pulses/s/g" (accelerometer pulse weight)
``angular_acceleration``   rad/s^2               "2 deg/s^2"
``position_rate``          m/s                   "1 nmi/hr" (same dimension as ``velocity``)
========================== ===================== =============================================

Rules
-----
* **A dimensional value needs its unit.** ``bias = 0.005`` could be deg/hr or rad/s (a factor of
  200,000), so a bare number (``5``, ``"5e-5"``) is refused for every kind except ``ratio``, where
  it is the ratio itself, and except zero, which is zero in any unit. Booleans, NaN and infinities
  are rejected.
* **"g" is standard gravity, never gram.** linerr has no masses, so in every unit string (for every
  kind, and in :func:`to_unit` / :func:`from_unit`) the symbol ``g`` means the data-sheet g,
  :data:`G0_STANDARD` = 9.80665 m/s^2. The prefixed forms ``ug``, ``µg``, ``μg``, ``micro-g``,
  ``mg``, ``milli-g``, ``ng``, ``nano-g`` are micro-, milli- and nano-g, so "50 ug" is
  50e-6 * 9.80665 m/s^2 and "19.6 ug/g^2" is 19.6e-6 / 9.80665 s^2/m. ``kg`` is still a kilogram
  (and is rejected as a mass). Upper-case ``G`` (gauss in pint) is rejected as ambiguous.
* **Pulses are counts.** ``pulse`` / ``pulses`` (and pint's ``count``) are dimensionless, so
  "1.57 arcsec/pulse" is an angle (the pulse weight of a gyro) and "32000 pulses/s/g" is an
  inverse velocity (the pulse rate per g of an accelerometer, s/m).
* **Angles and ratios are interchangeable.** pint, like SI, treats the radian as dimensionless, so
  the ``angle`` and ``ratio`` kinds accept each other's units: "100 ppm" is a valid angle
  (1e-4 rad) and "20 arcsec" a valid ratio. Other kinds do track the angle: an ``angular_rate``
  needs an angle unit ("0.01 deg/hr", not "50 Hz" or "1/s"), a ``frequency`` must not have one, and
  "5 m" or "1 deg^2" is not an angle.
* **Square roots.** ``sqrt(hr)``, ``sqrt hr``, ``√hr``, ``rt-hr``, ``rtHz``, ``hr^0.5`` and
  ``hr^(1/2)`` are all the square root of an hour.
* **Extra units.** ``ppb`` (1e-9), ``dph`` (deg/hr), ``eru`` (earth-rate unit, 15 deg/hr) and with
  it ``meru`` (0.015 deg/hr), on top of pint's own (``deg``, ``arcsec``, ``mrad``, ``hr``, ``ft``,
  ``nmi``, ``kn``/``knot``, ``ppm``, ``%``, ...).
* **Ambiguous symbols are refused:** ``nm`` (nanometre in pint; write ``nmi`` for nautical miles),
  ``ppt`` (picopint in pint), ``mil`` (angular mil in pint, or a thousandth of an inch) and ``G``.
  Mach number is not a unit here; the profile module handles it.

Every bad input raises :class:`linerr.errors.UnitError` whose message names the field, quotes the
text, and states the expected kind with an example.
"""

from __future__ import annotations

import functools
import json
import math
import numbers
import re
import tokenize
from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import TYPE_CHECKING, Any, overload

import numpy as np
from numpy.typing import ArrayLike, NDArray

from linerr.errors import UnitError

if TYPE_CHECKING:
    import pint

__all__ = [
    "G0_STANDARD",
    "KIND_EXAMPLES",
    "REPORT_UNITS",
    "SI_UNIT",
    "UNIT_KINDS",
    "format_quantity",
    "from_unit",
    "parse_quantity",
    "to_unit",
]

G0_STANDARD = 9.80665
"""Standard gravity, m/s^2: the "g" of sensor data sheets (exact by definition)."""

SI_UNIT: Mapping[str, str] = MappingProxyType(
    {
        "angle": "rad",
        "angular_rate": "rad/s",
        "acceleration": "m/s^2",
        "ratio": "1",
        "angle_random_walk": "rad/sqrt(s)",
        "velocity_random_walk": "m/s/sqrt(s)",
        "length": "m",
        "velocity": "m/s",
        "time": "s",
        "frequency": "Hz",
        "inverse_acceleration": "s^2/m",
        "rate_per_acceleration": "rad/s/(m/s^2)",
        "rate_per_acceleration2": "rad/s/(m/s^2)^2",
        "inverse_velocity": "s/m",
        "angular_acceleration": "rad/s^2",
        "position_rate": "m/s",
    }
)
"""Quantity kind -> its SI unit, as a string :func:`from_unit` and :func:`to_unit` accept."""

UNIT_KINDS: tuple[str, ...] = tuple(SI_UNIT)
"""The quantity kinds :func:`parse_quantity` knows, in the order of :data:`SI_UNIT`."""

KIND_EXAMPLES: Mapping[str, str] = MappingProxyType(
    {
        "angle": "1.57 arcsec",
        "angular_rate": "0.01 deg/hr",
        "acceleration": "50 ug",
        "ratio": "100 ppm",
        "angle_random_walk": "0.005 deg/sqrt(hr)",
        "velocity_random_walk": "0.01 m/s/sqrt(hr)",
        "length": "5000 ft",
        "velocity": "3 ft/s",
        "time": "7 s",
        "frequency": "50 Hz",
        "inverse_acceleration": "19.6 ug/g^2",
        "rate_per_acceleration": "0.02 deg/hr/g",
        "rate_per_acceleration2": "0.05 deg/hr/g^2",
        "inverse_velocity": "32000 pulses/s/g",
        "angular_acceleration": "2 deg/s^2",
        "position_rate": "1 nmi/hr",
    }
)
"""Quantity kind -> a typical data-sheet string of that kind (used in error messages)."""

REPORT_UNITS: Mapping[str, str] = MappingProxyType(
    {
        "roll": "deg",
        "pitch": "deg",
        "yaw": "deg",
        "v_north": "ft/s",
        "v_east": "ft/s",
        "v_up": "ft/s",
        "lat": "nmi",
        "lon": "nmi",
        "alt": "ft",
        "horizontal_position": "nmi",
        "cep": "nmi",
        "att_n": "deg",
        "att_e": "deg",
        "att_d": "deg",
    }
)
"""Output name -> default report unit (the thesis's units; ``att_n/e/d``, the NED attitude-error
vector, in deg like the Euler errors).

``lat`` and ``lon`` errors are reported as ground distance, so the caller first turns the angle
errors into metres (north and east) and then converts with ``to_unit(x, REPORT_UNITS["lat"])``.
"""

# Angle and ratio accept each other's units (radian is dimensionless); other kinds are strict.
_ANGLE_OR_RATIO = frozenset({"angle", "ratio"})
# Kinds that share a signature with an earlier kind; never used to name what was parsed.
_ALIASES = frozenset({"position_rate"})

_NUMBER_RE = re.compile(
    r"""^\s*(?P<num>[+-]?(?:
            (?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?
            |(?:nan|inf(?:inity)?)(?![A-Za-z0-9_])
        ))\s*(?P<unit>.*?)\s*$""",
    re.VERBOSE | re.IGNORECASE | re.DOTALL,
)
_IDENT_RE = re.compile(r"(?<![A-Za-z0-9_.])[A-Za-z_][A-Za-z0-9_]*")
_WORD_G_RE = re.compile(r"\b(micro|milli|nano)[-_ ]?g\b")
_SQRT_PAREN_RE = re.compile(r"\b(?:sqrt|rt)\s*\(([^()]*)\)")
_SQRT_WORD_RE = re.compile(r"\b(?:sqrt|rt)[-_ ]?([A-Za-z_][A-Za-z0-9_]*)")

_G_TOKENS = {
    "g": "standard_gravity",
    "ug": "microstandard_gravity",
    "microg": "microstandard_gravity",
    "mg": "millistandard_gravity",
    "millig": "millistandard_gravity",
    "ng": "nanostandard_gravity",
    "nanog": "nanostandard_gravity",
}
_AMBIGUOUS_TOKENS = {
    "nm": 'write "nmi" for nautical miles ("nm" is a nanometre in pint)',
    "ppt": 'write "1e-12" or "1e-3" ("ppt" is a picopint in pint)',
    "mil": 'write "mrad" or "thou" ("mil" is an angular mil in pint)',
    "G": 'write "g" for standard gravity ("G" is a gauss in pint)',
}
_EXTRA_DEFINITIONS = (
    "ppb = 1e-9",
    "pulse = count = _ = pulses",
    "dph = degree / hour",
    "earth_rate_unit = 15 * degree / hour = eru",
)


MAX_QUANTITY_LENGTH = 200
"""Longest quantity string accepted, characters (a data-sheet value is far shorter)."""
MAX_EXPONENT = 4.0
"""Largest magnitude of a power in a unit string (``hr^0.5``, ``g^2``, ``s^-2``)."""
_MAX_DEPTH = 6  # parentheses nesting in a unit string

_TOKEN_RE = re.compile(
    r"""(?P<space>\s+)
       |(?P<pow>\*\*|\^)
       |(?P<op>[*/])
       |(?P<open>\()
       |(?P<close>\))
       |(?P<number>\d+(?:\.\d+)?(?:[eE][+-]?\d+)?)
       |(?P<name>[A-Za-z_µμ°√%][A-Za-z0-9_µμ°%-]*)
       |(?P<sign>[+-])""",
    re.VERBOSE,
)


def _check_grammar(unit: str) -> None:
    """Refuse, before pint evaluates anything, unit strings that are not plain unit algebra.

    Allowed: unit names, ``*``, ``/``, parentheses (at most 6 deep), and powers ``^`` / ``**``
    whose exponent is a number or a fraction ``(p/q)`` of magnitude at most
    :data:`MAX_EXPONENT`, not itself raised to a power. A number may stand elsewhere only as the
    ``1`` of ``1/s``. So ``10**99999999`` or ``9**9**9`` never reaches pint's evaluator.
    """
    tokens: list[tuple[str, str]] = []
    position = 0
    while position < len(unit):
        match = _TOKEN_RE.match(unit, position)
        if match is None:
            raise _UnitSyntaxError(f"malformed unit expression: unexpected {unit[position]!r}")
        kind = match.lastgroup or ""
        if kind != "space":
            tokens.append((kind, match.group()))
        position = match.end()
    depth = 0
    index = 0
    while index < len(tokens):
        kind, text = tokens[index]
        if kind == "open":
            depth += 1
            if depth > _MAX_DEPTH:
                raise _UnitSyntaxError(f"parentheses nested deeper than {_MAX_DEPTH}")
        elif kind == "close":
            depth -= 1
            if depth < 0:
                raise _UnitSyntaxError("unbalanced parentheses")
        elif kind == "pow":
            index = _check_exponent(tokens, index + 1)
            if index < len(tokens) and tokens[index][0] == "pow":
                raise _UnitSyntaxError("a power of a power is not a unit (write one exponent)")
            continue
        elif kind == "number" and float(text) != 1.0:
            raise _UnitSyntaxError(
                f"malformed unit expression: the number {text} may appear only as an exponent"
            )
        elif kind == "sign":
            raise _UnitSyntaxError(f"malformed unit expression: unexpected {text!r}")
        index += 1
    if depth != 0:
        raise _UnitSyntaxError("unbalanced parentheses")


def _check_exponent(tokens: list[tuple[str, str]], index: int) -> int:
    """Check the exponent that starts at ``tokens[index]``; return the index after it."""
    parts: list[str] = []
    if index < len(tokens) and tokens[index][0] == "open":
        end = index + 1
        while end < len(tokens) and tokens[end][0] != "close":
            parts.append(tokens[end][1])
            end += 1
        if end == len(tokens):
            raise _UnitSyntaxError("unbalanced parentheses")
        following = end + 1
    else:
        end = index
        if end < len(tokens) and tokens[end][0] == "sign":
            parts.append(tokens[end][1])
            end += 1
        if end < len(tokens):
            parts.append(tokens[end][1])
        following = end + 1
    text = "".join(parts)
    exponent = re.fullmatch(r"([+-]?)(\d+(?:\.\d+)?)(?:/(\d+(?:\.\d+)?))?", text)
    if exponent is None:
        raise _UnitSyntaxError(f"malformed exponent {text!r}: expected a number such as 2 or 0.5")
    numerator = float(exponent.group(2))
    denominator = float(exponent.group(3) or 1.0)
    if denominator == 0.0 or abs(numerator / denominator) > MAX_EXPONENT or len(text) > 8:
        raise _UnitSyntaxError(
            f"exponent {text} is not allowed; powers are at most {MAX_EXPONENT:g} in magnitude"
        )
    return following


class _UnitSyntaxError(Exception):
    """Internal: a unit string that cannot be parsed (message is the reason)."""


class _UnknownUnitError(Exception):
    """Internal: a unit string naming something that is not a unit (message is the name)."""


@dataclass(frozen=True)
class _UnitInfo:
    """What one unit string means: SI value of one unit and its SI signature."""

    factor: float  # SI value of 1 of this unit
    signature: tuple[tuple[str, float], ...]  # SI base units and exponents (count dropped)


@functools.cache
def _registry() -> pint.UnitRegistry:
    """The private unit registry, created (and pint imported) on first use."""
    import pint

    ureg: pint.UnitRegistry = pint.UnitRegistry()
    for definition in _EXTRA_DEFINITIONS:
        ureg.define(definition)
    return ureg


def _normalize(unit: str) -> str:
    """Rewrite a data-sheet unit string into one pint parses with linerr's meaning."""
    text = unit.replace("µ", "u").replace("μ", "u").replace("√", " sqrt ")
    if "//" in text:
        raise _UnitSyntaxError('"//" is not a unit operator')
    text = _WORD_G_RE.sub(lambda m: m.group(1) + "g", text)
    # sqrt(x) -> (x)**0.5, innermost parentheses first, then sqrt x / rt-x.
    while True:
        new = _SQRT_PAREN_RE.sub(r"((\1)**0.5)", text)
        if new == text:
            break
        text = new
    text = _SQRT_WORD_RE.sub(r"((\1)**0.5)", text)

    def replace(match: re.Match[str]) -> str:
        token = match.group(0)
        if token in _AMBIGUOUS_TOKENS:
            raise _UnitSyntaxError(f'ambiguous unit "{token}": {_AMBIGUOUS_TOKENS[token]}')
        if token in ("sqrt", "rt"):
            raise _UnitSyntaxError(f'"{token}" needs an argument, e.g. "sqrt(hr)"')
        return _G_TOKENS.get(token, token)

    return _IDENT_RE.sub(replace, text)


@functools.cache
def _precomputed() -> Mapping[str, _UnitInfo]:
    """pint's answers for the unit strings of the bundled data, recorded in
    :mod:`linerr._unit_table` (``python tools/unit_table.py`` writes it), so that loading a
    bundled scenario does not import pint (about 1 s). Used only if the installed pint and
    linerr's extra definitions are those the table was recorded with; otherwise empty, and
    every unit goes through pint."""
    from importlib.metadata import PackageNotFoundError, version

    from linerr import _unit_table

    try:
        installed = version("pint")
    except PackageNotFoundError:  # pragma: no cover - pint is a dependency
        return {}
    if installed != _unit_table.PINT_VERSION or _unit_table.DEFINITIONS != _EXTRA_DEFINITIONS:
        return {}
    return {
        unit: _UnitInfo(factor=factor, signature=signature)
        for unit, (factor, signature) in _unit_table.UNITS.items()
    }


@functools.lru_cache(maxsize=512)
def _unit_info(unit: str) -> _UnitInfo:
    """Parse a unit string (no number) into its SI factor and signature.

    The answer pint gave for the same string when :mod:`linerr._unit_table` was recorded, or
    pint's answer now (:func:`_pint_unit_info`). Raises _UnitSyntaxError or _UnknownUnitError;
    the callers turn these into UnitError.
    """
    known = _precomputed().get(unit)
    return known if known is not None else _pint_unit_info(unit)


def _pint_unit_info(unit: str) -> _UnitInfo:
    """:func:`_unit_info` computed by pint."""
    import pint

    _check_grammar(unit)
    text = _normalize(unit)
    ureg = _registry()
    try:
        units = ureg.parse_units(text) if text.strip() not in ("", "1") else ureg.dimensionless
        one = ureg.Quantity(1.0, units).to_base_units()
        zero = ureg.Quantity(0.0, units).to_base_units()
    except pint.UndefinedUnitError as exc:
        raise _UnknownUnitError(", ".join(f'"{name}"' for name in exc.unit_names)) from exc
    except Exception as exc:  # pint's parser raises many types (TokenError, AssertionError, ...)
        if isinstance(exc, tokenize.TokenError):
            reason = "unbalanced parentheses"
        elif isinstance(exc, pint.DimensionalityError | pint.OffsetUnitCalculusError):
            reason = str(exc)
        else:
            reason = "malformed unit expression"
        raise _UnitSyntaxError(reason) from exc
    one_magnitude: Any = one.magnitude
    zero_magnitude: Any = zero.magnitude
    factor = float(one_magnitude)
    if float(zero_magnitude) != 0.0:
        raise _UnitSyntaxError("offset units (such as degC) are not supported")
    if not math.isfinite(factor) or factor == 0.0:
        raise _UnitSyntaxError("unit has no finite, nonzero size")
    items: list[tuple[str, Any]] = [(str(name), power) for name, power in one.unit_items()]
    signature = tuple(
        sorted(
            (name, round(float(power), 9))
            for name, power in items
            if name != "count" and round(float(power), 9) != 0.0
        )
    )
    return _UnitInfo(factor=factor, signature=signature)


@functools.cache
def _kind_signatures() -> dict[str, tuple[tuple[str, float], ...]]:
    """Kind -> SI signature, computed from SI_UNIT."""
    return {kind: _unit_info(unit).signature for kind, unit in SI_UNIT.items()}


def _matches(signature: tuple[tuple[str, float], ...], kind: str) -> bool:
    """Whether a parsed signature is acceptable for a kind (angle/ratio interchangeable)."""
    if signature == _kind_signatures()[kind]:
        return True
    if kind in _ANGLE_OR_RATIO:
        return signature in ((), (("radian", 1.0),))
    return False


def _describe(signature: tuple[tuple[str, float], ...]) -> str:
    """Name the dimension of a signature: a kind name if one matches exactly, else a formula."""
    for kind, sig in _kind_signatures().items():
        if kind not in _ALIASES and sig == signature:
            return kind
    names = {
        "radian": "angle",
        "meter": "length",
        "second": "time",
        "kilogram": "mass",
        "kelvin": "temperature",
        "ampere": "current",
        "mole": "substance",
        "candela": "luminosity",
    }
    parts = []
    for name, power in signature:
        label = names.get(name, name)
        parts.append(label if power == 1.0 else f"{label}^{power:g}")
    return " * ".join(parts) if parts else "ratio"


def _quote(text: str) -> str:
    """Quote user text for a message, escaping control characters (keeps µ, °, √ readable)."""
    return json.dumps(text, ensure_ascii=False)


def _expected(kind: str) -> str:
    return f'expected {kind} (e.g. "{KIND_EXAMPLES[kind]}")'


def _check_kind(kind: str, field: str) -> None:
    if not isinstance(kind, str) or kind not in SI_UNIT:
        raise UnitError(
            f"{field}: unknown quantity kind {kind!r}; allowed kinds: {', '.join(UNIT_KINDS)}"
        )


def _lookup_unit(unit: str, *, field: str, kind: str | None, text: str) -> _UnitInfo:
    """Parse a unit string, turning internal failures into UnitError with a helpful message
    that quotes `text` (the quantity string, or the unit itself)."""
    try:
        return _unit_info(unit)
    except (_UnknownUnitError, _UnitSyntaxError) as exc:
        # The message is built only here: tables convert thousands of values without error.
        tail = f"; {_expected(kind)}" if kind is not None else ""
        context = _quote(text)
        if isinstance(exc, _UnknownUnitError):
            raise UnitError(f"{field}: unknown unit {exc} in {context}{tail}") from None
        raise UnitError(f"{field}: cannot parse {context} as a unit ({exc}){tail}") from None


def parse_quantity(text: str | float | int, kind: str, *, field: str = "value") -> float:
    """Parse a number or a quantity string into an SI float of the given kind.

    Parameters
    ----------
    text : str or float or int
        A string made of a number and a unit, e.g. ``"0.01 deg/hr"``, ``"50 ug"``,
        ``"0.005 deg/sqrt(hr)"`` (spaces around the number and the operators are optional). A
        number without a unit is accepted only for the ``ratio`` kind and for zero.
    kind : str
        The expected quantity kind, one of :data:`UNIT_KINDS` (see the module docstring).
    field : str, optional
        Dotted name of the field being parsed (``"gyro.bias.x"``), used in error messages.

    Returns
    -------
    float
        The value in the SI unit of `kind` (:data:`SI_UNIT`).

    Raises
    ------
    UnitError
        If `kind` is unknown, `text` is empty, a boolean, not finite, not a number or a string,
        cannot be parsed, names an unknown or ambiguous unit, or has the wrong dimension.

    Examples
    --------
    >>> parse_quantity("0.01 deg/hr", "angular_rate")  # doctest: +ELLIPSIS
    4.848136811...e-08
    >>> parse_quantity("50 ug", "acceleration")  # 50e-6 * 9.80665 m/s^2
    0.0004903325
    """
    _check_kind(kind, field)
    if isinstance(text, bool | np.bool_):
        raise UnitError(
            f"{field}: {bool(text)!r} is a boolean, expected a number or a quantity string; "
            f"{_expected(kind)}"
        )
    if isinstance(text, numbers.Real):
        value = float(text)
        if not math.isfinite(value):
            raise UnitError(f"{field}: {value!r} is not finite; {_expected(kind)}")
        return _bare(value, repr(text), kind, field)
    if not isinstance(text, str):
        raise UnitError(
            f"{field}: expected a number or a quantity string, got {type(text).__name__} "
            f"{text!r}; {_expected(kind)}"
        )
    if not text.strip():
        raise UnitError(f"{field}: empty quantity string {_quote(text)}; {_expected(kind)}")
    if len(text) > MAX_QUANTITY_LENGTH:
        raise UnitError(
            f"{field}: quantity string of {len(text)} characters (at most "
            f"{MAX_QUANTITY_LENGTH}) starting {_quote(text[:40])}; {_expected(kind)}"
        )
    match = _NUMBER_RE.match(text)
    if match is None:
        raise UnitError(f"{field}: {_quote(text)} does not start with a number; {_expected(kind)}")
    number, unit = match.group("num"), match.group("unit")
    magnitude = float(number)
    if not math.isfinite(magnitude):
        raise UnitError(f"{field}: {_quote(text)} is not finite; {_expected(kind)}")
    if not unit:
        return _bare(magnitude, _quote(text), kind, field)
    info = _lookup_unit(unit, field=field, kind=kind, text=text)
    if not _matches(info.signature, kind):
        raise UnitError(
            f"{field}: {_quote(text)} has dimension of {_describe(info.signature)}, "
            f"{_expected(kind)}"
        )
    value = magnitude * info.factor
    if not math.isfinite(value):
        raise UnitError(f"{field}: {_quote(text)} overflows in SI; {_expected(kind)}")
    return value


def _bare(value: float, shown: str, kind: str, field: str) -> float:
    """A number given without a unit: a ratio, or zero of any kind; anything else is refused."""
    if kind == "ratio" or value == 0.0:
        return value
    raise UnitError(
        f"{field}: {shown} has no unit; expected {kind} with its unit, e.g. "
        f'"{KIND_EXAMPLES[kind]}" (a bare number is not read as SI: write '
        f'"{value:g} {SI_UNIT[kind]}" if SI is meant)'
    )


def _factor(unit: str, kind: str | None, field: str) -> float:
    """SI value of one `unit`, optionally checked against `kind`."""
    if kind is not None:
        _check_kind(kind, field)
    if not isinstance(unit, str):
        raise UnitError(f"{field}: expected a unit string, got {type(unit).__name__} {unit!r}")
    info = _lookup_unit(unit, field=field, kind=kind, text=unit)
    if kind is not None and not _matches(info.signature, kind):
        raise UnitError(
            f"{field}: unit {_quote(unit)} has dimension of {_describe(info.signature)}, "
            f"{_expected(kind)}"
        )
    return info.factor


def _scale(value: Any, factor: float, divide: bool) -> float | NDArray[np.float64]:
    """Multiply (or divide) a scalar or array by a unit factor; scalars stay Python floats."""
    if type(value) is float or type(value) is np.float64:  # the common cases, checked first
        scalar = float(value)
        return scalar / factor if divide else scalar * factor
    if isinstance(value, bool | np.bool_):
        raise UnitError(f"value: {value!r} is a boolean, expected a number or an array")
    if isinstance(value, numbers.Real):
        return float(value) / factor if divide else float(value) * factor
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise UnitError(f"value: expected a number or a numeric array, got {value!r}") from exc
    result: NDArray[np.float64] = array / factor if divide else array * factor
    return result


@overload
def to_unit(value_si: float, unit: str, *, kind: str | None = ..., field: str = ...) -> float: ...
@overload
def to_unit(
    value_si: ArrayLike, unit: str, *, kind: str | None = ..., field: str = ...
) -> NDArray[np.float64]: ...
def to_unit(
    value_si: ArrayLike, unit: str, *, kind: str | None = None, field: str = "unit"
) -> float | NDArray[np.float64]:
    """Convert SI values into a named unit.

    Parameters
    ----------
    value_si : float or array_like
        Values in SI (any shape).
    unit : str
        Target unit, e.g. ``"ft/s"``, ``"nmi"``, ``"deg"``, ``"deg/hr"``, ``"ug"`` (micro-g: ``g``
        is standard gravity, see the module docstring). ``""`` or ``"1"`` is dimensionless.
    kind : str, optional
        If given, `unit` must be a unit of this kind (:data:`UNIT_KINDS`).
    field : str, optional
        Name used in error messages.

    Returns
    -------
    float or ndarray
        ``value_si`` expressed in `unit`: a float for a scalar input, else a float array of the
        same shape.

    Raises
    ------
    UnitError
        If `unit` cannot be parsed, is an offset unit, or does not match `kind`.
    """
    return _scale(value_si, _factor(unit, kind, field), divide=True)


@overload
def from_unit(value: float, unit: str, *, kind: str | None = ..., field: str = ...) -> float: ...
@overload
def from_unit(
    value: ArrayLike, unit: str, *, kind: str | None = ..., field: str = ...
) -> NDArray[np.float64]: ...
def from_unit(
    value: ArrayLike, unit: str, *, kind: str | None = None, field: str = "unit"
) -> float | NDArray[np.float64]:
    """Convert values given in a named unit into SI.

    Parameters
    ----------
    value : float or array_like
        Values in `unit` (any shape).
    unit : str
        Source unit, e.g. ``"ft"``, ``"deg/hr"``, ``"ug"`` (see :func:`to_unit`).
    kind : str, optional
        If given, `unit` must be a unit of this kind (:data:`UNIT_KINDS`).
    field : str, optional
        Name used in error messages.

    Returns
    -------
    float or ndarray
        The values in SI: a float for a scalar input, else a float array of the same shape.

    Raises
    ------
    UnitError
        If `unit` cannot be parsed, is an offset unit, or does not match `kind`.
    """
    return _scale(value, _factor(unit, kind, field), divide=False)


def format_quantity(
    value_si: float, unit: str, *, precision: int = 4, kind: str | None = None
) -> str:
    """Format an SI value in a named unit, e.g. ``"0.01 deg/hr"``.

    Parameters
    ----------
    value_si : float
        Value in SI.
    unit : str
        Display unit (see :func:`to_unit`); ``""`` or ``"1"`` prints the bare number.
    precision : int, optional
        Significant digits (``%g`` style), at least 1.
    kind : str, optional
        If given, `unit` must be a unit of this kind.

    Returns
    -------
    str
        ``"<number> <unit>"``, which :func:`parse_quantity` reads back.

    Raises
    ------
    UnitError
        If `unit` is bad (see :func:`to_unit`) or `precision` is not a positive integer.
    """
    if isinstance(precision, bool) or not isinstance(precision, int) or precision < 1:
        raise UnitError(f"precision: expected a positive integer, got {precision!r}")
    value = to_unit(float(value_si), unit, kind=kind)
    number = f"{value:.{precision}g}"
    return number if unit.strip() in ("", "1") else f"{number} {unit.strip()}"
