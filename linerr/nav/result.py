"""Result objects of the nonlinear reference simulator."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

import numpy as np
from numpy.typing import NDArray

from linerr.earth import EarthModel
from linerr.outputs import EULER_PITCH_LIMIT, OUTPUT_NAMES, OUTPUT_SI_UNITS
from linerr.vertical import VerticalChannel

__all__ = [
    "EULER_PITCH_LIMIT",
    "OUTPUT_NAMES",
    "SI_UNITS",
    "MonteCarloResult",
    "SimulationResult",
]

FloatArray = NDArray[np.float64]

SI_UNITS: Mapping[str, str] = MappingProxyType({k: OUTPUT_SI_UNITS[k] for k in OUTPUT_NAMES})
"""SI unit of each error output as stored in the results."""


def _json_list(a: Any) -> Any:
    """``tolist()`` with NaN (the Euler errors near pitch 90 deg) as None, for strict JSON."""
    arr = np.asarray(a, dtype=float)
    if np.isfinite(arr).all():
        return arr.tolist()
    out = arr.astype(object)
    out[~np.isfinite(arr)] = None
    return out.tolist()


def _frozen(a: np.ndarray) -> bool:
    """``a`` and every array it views are read-only (no array can write into its memory)."""
    view: Any = a
    while isinstance(view, np.ndarray):
        if view.flags.writeable:
            return False
        view = view.base
    return True


def _readonly(a: Any) -> FloatArray:
    """A read-only float64 array of ``a``: a copy, unless ``a`` already is a read-only float64
    array whose memory no array can write into (the Monte Carlo hands over its histories,
    190 MB for 1,000 thesis runs, this way: views of its frozen history block)."""
    if isinstance(a, np.ndarray) and a.dtype == np.float64 and _frozen(a):
        return a
    arr = np.array(a, dtype=float)
    arr.flags.writeable = False
    return arr


def _ground(
    name: str, values: FloatArray, lat: FloatArray, alt: FloatArray, earth: EarthModel
) -> FloatArray:
    """Latitude / longitude angle errors (rad) as ground distance (m)."""
    R_N, R_E = earth.radii(lat)
    if name == "lat":
        return np.asarray(values * (R_N + alt), dtype=float)
    return np.asarray(values * (R_E + alt) * np.cos(lat), dtype=float)


def _convert(
    errors: Mapping[str, FloatArray],
    units: str,
    lat: FloatArray,
    alt: FloatArray,
    earth: EarthModel,
) -> tuple[dict[str, FloatArray], dict[str, str]]:
    """Errors in SI (``units="si"``) or in the thesis's report units (``units="report"``)."""
    from linerr.errors import LinerrError

    if units == "si":
        return {k: np.asarray(v) for k, v in errors.items()}, {k: SI_UNITS[k] for k in errors}
    if units != "report":
        raise LinerrError(f"units = {units!r} is not allowed; use 'si' or 'report'")
    from linerr.units import REPORT_UNITS, to_unit

    out: dict[str, FloatArray] = {}
    unit_map: dict[str, str] = {}
    for k, v in errors.items():
        vals = np.asarray(v)
        if k in ("lat", "lon"):
            vals = _ground(k, vals, lat, alt, earth)
        unit = REPORT_UNITS[k]
        out[k] = np.asarray(to_unit(vals, unit), dtype=float)
        unit_map[k] = unit
    return out, unit_map


@dataclass(frozen=True)
class SimulationResult:
    """Navigation minus truth of one nonlinear run.

    Attributes
    ----------
    time_s : ndarray, shape (n_time,)
        Output instants, s (the first is 0).
    errors : Mapping[str, ndarray]
        Output name (:data:`OUTPUT_NAMES`) -> error history ``(n_time,)`` in SI
        (:data:`SI_UNITS`): Euler errors rad (wrapped to (-pi, pi]; NaN where the truth
        ``|pitch| > EULER_PITCH_LIMIT``, 89 deg), velocity errors m/s (NED,
        ``v_up = -v_down``), ``lat``/``lon`` rad, ``alt`` m, ``horizontal_position`` m (ground
        distance of the latitude / longitude errors), ``att_n``/``att_e``/``att_d`` rad (the
        attitude-error vector in NED, ``C_n_b(nav) = (I - [phi x]) C_n_b(true)``, nav attitude
        relative to its computed local-level frame; never singular).
    algorithm : str
        ``"thesis"`` or ``"exact"``.
    sensor_rate, nav_rate, output_rate : float
        Hz.
    sources : tuple of str
        Names of the sensor error sources that were on (empty for ideal sensors).
    vertical : VerticalChannel
        The vertical channel used.
    truth_lat, truth_alt : ndarray, shape (n_time,)
        Truth latitude (rad) and altitude (m) at the output instants (for unit conversion).
    earth : EarthModel
        Earth model of the trajectory (and of the navigator).
    nav : Mapping[str, ndarray]
        Navigator outputs at the output instants: ``lat``, ``lon``, ``alt``, ``wander`` (n_time,),
        ``vel_n`` (n_time, 3), ``euler`` (n_time, 3), SI.
    """

    time_s: FloatArray
    errors: Mapping[str, FloatArray]
    algorithm: str
    sensor_rate: float
    nav_rate: float
    output_rate: float
    sources: tuple[str, ...]
    vertical: VerticalChannel
    truth_lat: FloatArray
    truth_alt: FloatArray
    earth: EarthModel
    nav: Mapping[str, FloatArray] = field(default_factory=dict)

    def __post_init__(self) -> None:
        object.__setattr__(self, "time_s", _readonly(self.time_s))
        object.__setattr__(self, "truth_lat", _readonly(self.truth_lat))
        object.__setattr__(self, "truth_alt", _readonly(self.truth_alt))
        object.__setattr__(
            self, "errors", MappingProxyType({k: _readonly(v) for k, v in self.errors.items()})
        )
        object.__setattr__(
            self, "nav", MappingProxyType({k: _readonly(v) for k, v in self.nav.items()})
        )

    @property
    def units(self) -> Mapping[str, str]:
        """SI unit of every error output."""
        return MappingProxyType({k: SI_UNITS[k] for k in self.errors})

    def errors_in(self, units: str = "si") -> tuple[dict[str, FloatArray], dict[str, str]]:
        """Errors converted to ``"si"`` or ``"report"`` units (ft, ft/s, nmi, deg).

        Returns
        -------
        errors : dict of str to ndarray
        units : dict of str to str
            In report units ``lat`` and ``lon`` are ground distances (nmi).
        """
        return _convert(self.errors, units, self.truth_lat, self.truth_alt, self.earth)

    def to_dict(self, units: str = "si") -> dict[str, Any]:
        """JSON-ready export.

        Parameters
        ----------
        units : {"si", "report"}
            Unit system of ``errors``.

        Returns
        -------
        dict
            ``time_s`` (list), ``errors`` (output -> list), ``units`` (output -> unit string),
            ``algorithm``, ``sensor_rate``, ``nav_rate``, ``output_rate``, ``sources``,
            ``vertical`` (gains and poles).
        """
        errs, unit_map = self.errors_in(units)
        return {
            "time_s": self.time_s.tolist(),
            "errors": {k: _json_list(v) for k, v in errs.items()},
            "units": unit_map,
            "algorithm": self.algorithm,
            "sensor_rate": self.sensor_rate,
            "nav_rate": self.nav_rate,
            "output_rate": self.output_rate,
            "sources": list(self.sources),
            "vertical": _vertical_dict(self.vertical),
        }


def _vertical_dict(vc: VerticalChannel) -> dict[str, Any]:
    return {
        "k1": vc.k1,
        "k2": vc.k2,
        "k3": vc.k3,
        "poles": [[p.real, p.imag] for p in vc.poles],
    }


@dataclass(frozen=True)
class MonteCarloResult:
    """Per-run histories and sample statistics of a Monte Carlo set.

    Attributes
    ----------
    time_s : ndarray, shape (n_time,)
        Output instants, s.
    histories : Mapping[str, ndarray]
        Output name -> ``(n_runs, n_time)`` error histories, SI (:data:`SI_UNITS`).
    mean, std : Mapping[str, ndarray]
        Sample mean and sample standard deviation (``ddof=1``) over runs, ``(n_time,)``.
    n_runs : int
    seed : int or None
        Root seed; run ``i`` used :func:`linerr.nav.run_generator`, SFC64 seeded with
        ``numpy.random.SeedSequence(seed).spawn(n_runs)[i]``.
    algorithm : str
    sources : tuple of str
    truth_lat, truth_alt : ndarray, shape (n_time,)
    earth : EarthModel
    """

    time_s: FloatArray
    histories: Mapping[str, FloatArray]
    mean: Mapping[str, FloatArray]
    std: Mapping[str, FloatArray]
    n_runs: int
    seed: int | None
    algorithm: str
    sources: tuple[str, ...]
    truth_lat: FloatArray
    truth_alt: FloatArray
    earth: EarthModel

    def __post_init__(self) -> None:
        for name in ("time_s", "truth_lat", "truth_alt"):
            object.__setattr__(self, name, _readonly(getattr(self, name)))
        for name in ("histories", "mean", "std"):
            d = getattr(self, name)
            object.__setattr__(
                self, name, MappingProxyType({k: _readonly(v) for k, v in d.items()})
            )

    @property
    def units(self) -> Mapping[str, str]:
        """SI unit of every error output."""
        return MappingProxyType({k: SI_UNITS[k] for k in self.histories})

    def to_dict(self, units: str = "si", *, include_runs: bool = False) -> dict[str, Any]:
        """JSON-ready export: ``time_s``, ``mean``, ``std`` (output -> list), ``units``, and with
        ``include_runs`` the per-run ``histories`` (output -> list of lists).
        """
        mean, unit_map = _convert(self.mean, units, self.truth_lat, self.truth_alt, self.earth)
        # std of a linear conversion is the converted std (all conversions are linear scalings)
        std, _ = _convert(self.std, units, self.truth_lat, self.truth_alt, self.earth)
        out: dict[str, Any] = {
            "time_s": self.time_s.tolist(),
            "n_runs": self.n_runs,
            "seed": self.seed,
            "algorithm": self.algorithm,
            "sources": list(self.sources),
            "mean": {k: _json_list(v) for k, v in mean.items()},
            "std": {k: _json_list(np.abs(v)) for k, v in std.items()},
            "units": unit_map,
        }
        if include_runs:
            hist = {}
            for k, v in self.histories.items():
                conv, _ = _convert({k: v}, units, self.truth_lat, self.truth_alt, self.earth)
                hist[k] = _json_list(conv[k])
            out["histories"] = hist
        return out
