"""Errors of the barometric reference altitude of the third-order vertical channel.

The vertical channel (:mod:`linerr.vertical`) follows a reference altitude ``h_ref``; a
barometric altimeter gives it with three classic error terms (plus white noise):

``baro.bias.alt``
    a constant altitude error ``b`` (m);
``baro.scale_factor.alt``
    an error proportional to the altitude above a reference altitude ``h0``:
    ``s (h - h0)`` (``s`` a ratio: ppm, % of altitude);
``baro.lag.alt``
    a first-order lag ``1 / (tau s + 1)`` of the measurement (the static-pressure line and the
    altimeter's filter).

so that the reference is ``h_ref = lag(h + b + s (h - h0))`` (``h`` the true altitude). The
nonlinear simulator applies exactly that (:func:`corrupted_reference`); the linear model takes
the reference error ``dh_ref = h_ref - h`` to first order in the bias and scale factor
(:func:`reference_error_per_unit`): ``dh_ref = b + s (h - h0) - tau L(dh/dt)``. The lag term is
exact: ``1/(tau s + 1) - 1 = -tau s/(tau s + 1)``, so a lagged altitude is off by ``tau`` times
the *lagged* altitude rate ``L(dh/dt)``. Its response per unit of ``tau`` is taken at the
nominal lag (the secant in ``tau``; the one coupling left out, ``s tau L(dh/dt)``, is second order).
A first-order ``-tau dh/dt`` would be off by ``tau^2 d2h/dt2``: 2.8 % NRMS of the lag's v_up
response on the thesis mission at 0.5 s. It enters the vertical
loop through the gains: ``dh' = ... + k1 dh_ref``, ``dv_up' = ... + k2 dh_ref``,
``x3' = ... - k3 dh_ref``.

A scenario sets the terms in a ``[baro]`` table (:func:`parse_baro`), every value with its unit::

    [baro]
    bias = "30 ft"               # one sigma (a magnitude; the deterministic run uses +bias)
    scale_factor = "0.2 %"       # of the altitude above reference_altitude
    reference_altitude = "0 ft"  # altitude where the scale-factor error vanishes
    lag = "0.5 s"                # time constant of the first-order lag

Bias and scale factor are random constants (drawn N(0, tolerance^2) in a Monte Carlo), the lag a
nominal parameter (kept in every run), as for the inertial sensors.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from linerr.errors import LinerrError

__all__ = [
    "BARO_KEYS",
    "BARO_KINDS",
    "BARO_QUANTITIES",
    "BARO_SOURCES",
    "BaroErrors",
    "baro_toml",
    "corrupted_reference",
    "describe_baro",
    "lag_coefficients",
    "parse_baro",
    "reference_error_per_unit",
]

FloatArray = NDArray[np.float64]

BARO_SOURCES: tuple[str, ...] = ("baro.bias.alt", "baro.scale_factor.alt", "baro.lag.alt")
"""Source names of the baro terms (budget rows, validation cases), in order. They follow the
``<sensor>.<term>.<axis>`` form of the inertial sources, the one axis being ``alt``, so the
prefix ``baro`` (or ``baro.bias``) names a group."""

BARO_KINDS: Mapping[str, str] = {
    "baro.bias.alt": "constant",
    "baro.scale_factor.alt": "constant",
    "baro.lag.alt": "lag",
}
"""Source -> kind (as :data:`linerr.sensors.KINDS`)."""

BARO_QUANTITIES: Mapping[str, str] = {
    "bias": "length",
    "scale_factor": "ratio",
    "reference_altitude": "length",
    "lag": "time",
    "noise": "length",
}
"""``[baro]`` key -> :mod:`linerr.units` quantity kind."""

BARO_KEYS: tuple[str, ...] = ("bias", "scale_factor", "reference_altitude", "lag", "noise")
"""Keys of the ``[baro]`` table."""

_DISPLAY = {"bias": "ft", "scale_factor": "ppm", "reference_altitude": "ft", "lag": "s"}

_PLAUSIBLE = {"bias": 3000.0, "scale_factor": 0.2, "lag": 60.0, "noise": 3000.0}
# SI bounds well beyond any altimeter (1 km bias or noise, 20 % of altitude, a one-minute lag):
# a larger value is a typing or unit mistake, and past them the first-order model means nothing.


@dataclass(frozen=True)
class BaroErrors:
    """Reference-altitude (barometric altimeter) errors.

    Attributes
    ----------
    bias : float
        Constant altitude error, m (a magnitude: one sigma; the deterministic value is +bias).
    noise : float
        White noise, 1 sigma per navigation epoch, m (needs a random generator; simulator only).
    scale_factor : float
        Error per metre of altitude above ``reference_altitude`` (a ratio; one sigma).
    reference_altitude : float
        Altitude where the scale-factor error vanishes, m.
    lag : float
        Time constant of the first-order lag of the measurement, s (>= 0; 0 = no lag).
    """

    bias: float = 0.0
    noise: float = 0.0
    scale_factor: float = 0.0
    reference_altitude: float = 0.0
    lag: float = 0.0

    def __post_init__(self) -> None:
        units = {"scale_factor": "", "lag": "s"}
        for name in BARO_KEYS:
            v = getattr(self, name)
            unit = units.get(name, "m")
            if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
                raise LinerrError(f"baro.{name} = {v!r} {unit} is not allowed; it must be finite")
            object.__setattr__(self, name, float(v))
        for name in ("noise", "lag"):
            if getattr(self, name) < 0.0:
                raise LinerrError(
                    f"baro.{name} = {getattr(self, name)!r} {units.get(name, 'm')} is not "
                    f"allowed; it must be >= 0"
                )

    @property
    def tolerances(self) -> dict[str, float]:
        """Source name -> tolerance (SI) of the terms that are on (non-zero), in order."""
        vals = dict(zip(BARO_SOURCES, (self.bias, self.scale_factor, self.lag), strict=True))
        return {n: abs(v) for n, v in vals.items() if v != 0.0}

    @property
    def signs(self) -> dict[str, float]:
        """Source name -> sign of the deterministic value (+1 for a tolerance given >= 0)."""
        b, s, lag = BARO_SOURCES
        return {
            b: math.copysign(1.0, self.bias),
            s: math.copysign(1.0, self.scale_factor),
            lag: 1.0,
        }

    def subset(self, names: Iterable[str], scale: float = 1.0) -> BaroErrors:
        """The errors with only the named sources on, each times ``scale`` (noise off).

        Parameters
        ----------
        names : iterable of str
            Baro source names (:data:`BARO_SOURCES`); others are ignored.
        scale : float
            Factor on the selected terms (>= 0).

        Returns
        -------
        BaroErrors
        """
        keep = set(names)
        b, s, lag = BARO_SOURCES
        return BaroErrors(
            bias=self.bias * scale if b in keep else 0.0,
            scale_factor=self.scale_factor * scale if s in keep else 0.0,
            reference_altitude=self.reference_altitude,
            lag=self.lag * scale if lag in keep else 0.0,
        )

    def random(self, rng: np.random.Generator) -> BaroErrors:
        """One Monte Carlo draw: bias and scale factor N(0, tolerance^2), lag and noise kept.

        Two standard normals are drawn (bias, then scale factor) whether the terms are on or not.
        """
        n = rng.standard_normal(2)
        return replace(
            self,
            bias=abs(self.bias) * float(n[0]),
            scale_factor=abs(self.scale_factor) * float(n[1]),
        )


def parse_baro(table: Mapping[str, Any] | None, *, where: str = "baro") -> BaroErrors | None:
    """Parse a ``[baro]`` table (every value a string with its unit).

    Parameters
    ----------
    table : mapping or None
        ``bias``, ``scale_factor``, ``reference_altitude``, ``lag``, ``noise`` (all optional).
    where : str
        Key-path prefix of error messages.

    Returns
    -------
    BaroErrors or None
        None for an absent or empty table.

    Raises
    ------
    LinerrError
        Unknown key, a value without a unit or of the wrong dimension, a negative lag, bias,
        scale factor or noise (tolerances are magnitudes), or an implausibly large value.
    """
    from linerr.units import parse_quantity

    if not table:
        return None
    if not isinstance(table, Mapping):
        raise LinerrError(f"{where}: expected a table of keys {', '.join(BARO_KEYS)}")
    unknown = [k for k in table if k not in BARO_KEYS]
    if unknown:
        raise LinerrError(f"{where}.{unknown[0]}: unknown key; allowed {', '.join(BARO_KEYS)}")
    values: dict[str, float] = {}
    for key, raw in table.items():
        path = f"{where}.{key}"
        if not isinstance(raw, str):
            raise LinerrError(
                f"{path} = {raw!r} is not allowed; give a number with its unit, e.g. "
                f'"{_example(key)}"'
            )
        v = float(parse_quantity(raw, BARO_QUANTITIES[key], field=path))
        if key != "reference_altitude" and v < 0.0:
            raise LinerrError(
                f'{path} = "{raw}" is not allowed; it must be >= 0 (a tolerance is a magnitude, '
                "a time constant positive)"
            )
        if key in _PLAUSIBLE and v > _PLAUSIBLE[key]:
            raise LinerrError(
                f'{path} = "{raw}" is implausibly large (above {_PLAUSIBLE[key]:g} SI); check the '
                "unit"
            )
        values[key] = v
    return BaroErrors(**values)


def _example(key: str) -> str:
    return {
        "bias": "30 ft",
        "scale_factor": "0.2 %",
        "reference_altitude": "0 ft",
        "lag": "0.5 s",
        "noise": "3 ft",
    }[key]


_DISPLAY["noise"] = "ft"


def _shown(baro: BaroErrors, key: str) -> str:
    from linerr.units import to_unit

    v = float(to_unit(getattr(baro, key), _DISPLAY[key], kind=BARO_QUANTITIES[key]))
    return f"{v:.6g} {_DISPLAY[key]}"


def baro_toml(baro: BaroErrors) -> str:
    """The complete ``[baro]`` table of `baro`, every key with its unit
    (``linerr scenario show --expand``).

    Parameters
    ----------
    baro : BaroErrors

    Returns
    -------
    str
        TOML text; parsing it with :func:`parse_baro` gives `baro` back (to display rounding).
    """
    notes = {
        "bias": "one sigma; the deterministic run uses +bias (baro.bias.alt)",
        "scale_factor": "of the altitude above reference_altitude (baro.scale_factor.alt)",
        "reference_altitude": "where the scale-factor error vanishes",
        "lag": "first-order lag time constant of the measurement (baro.lag.alt)",
        "noise": "white, one sigma per navigation epoch (simulator only)",
    }
    lines = ["[baro]"]
    for key in BARO_KEYS:
        lines.append(f'{key} = "{_shown(baro, key)}"'.ljust(36) + f"# {notes[key]}")
    return "\n".join(lines) + "\n"


def describe_baro(baro: BaroErrors | None) -> str:
    """One line for ``linerr scenario check``."""
    if baro is None:
        return "none: the reference altitude is the true altitude"
    return ", ".join(f"{key} {_shown(baro, key)}" for key in BARO_KEYS)


def lag_coefficients(tau: float, T: float) -> tuple[float, float, float]:
    """``(a0, a1, beta)`` of the exact first-order-hold response of ``1/(tau s + 1)``.

    Parameters
    ----------
    tau : float
        Time constant, s (> 0).
    T : float
        Sample interval, s (> 0).

    Returns
    -------
    a0, a1, beta : float
        ``y_k = a0 x_k + a1 x_{k-1} + beta y_{k-1}`` is exact for an input linear between
        samples.
    """
    r = T / tau
    beta = math.exp(-r)
    c = -math.expm1(-r) / r
    return 1.0 - c, c - beta, beta


def corrupted_reference(
    alt: FloatArray, climb_rate: float, epoch: float, baro: BaroErrors
) -> FloatArray:
    """The baro reference at the navigation epochs: ``lag(h + b + s (h - h0))``.

    Parameters
    ----------
    alt : ndarray, shape (n,)
        True altitude at the epochs, m.
    climb_rate : float
        True altitude rate at the first epoch, m/s (the lag starts in steady state,
        ``y_0 = x_0 - tau dh/dt``).
    epoch : float
        Interval between epochs, s.
    baro : BaroErrors

    Returns
    -------
    ndarray, shape (n,)
        Reference altitude, m (noise not included).
    """
    h = np.asarray(alt, dtype=float)
    x = h + baro.bias + baro.scale_factor * (h - baro.reference_altitude)
    if baro.lag <= 0.0:
        return x
    a0, a1, beta = lag_coefficients(baro.lag, float(epoch))
    y = np.empty_like(x)
    y[0] = x[0] - baro.lag * (1.0 + baro.scale_factor) * float(climb_rate)
    for k in range(1, x.size):
        y[k] = a0 * x[k] + a1 * x[k - 1] + beta * y[k - 1]
    return y


def reference_error_per_unit(
    alt: FloatArray, climb_rate: FloatArray, reference_altitude: float
) -> dict[str, FloatArray]:
    """First-order reference-altitude error per unit of each baro coefficient.

    Parameters
    ----------
    alt, climb_rate : ndarray, shape (n,)
        True altitude (m) and its rate (m/s) at the instants wanted.
    reference_altitude : float
        ``h0``, m.

    Returns
    -------
    dict of str to ndarray
        ``baro.bias.alt`` -> 1 (m per m), ``baro.scale_factor.alt`` -> ``h - h0`` (m per unit
        ratio), ``baro.lag.alt`` -> ``-dh/dt`` (m per s).
    """
    h = np.asarray(alt, dtype=float)
    b, s, lag = BARO_SOURCES
    return {
        b: np.ones_like(h),
        s: h - float(reference_altitude),
        lag: -np.asarray(climb_rate, dtype=float),
    }
