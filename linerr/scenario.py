"""Scenario files: the mission profile, sensors, analysis options and limits in one TOML file.

A scenario is loaded into a frozen, validated :class:`Scenario`. Every command uses the bundled
scenario ``thesis`` when it is given no file; ``linerr scenario show thesis`` prints it so a user
can copy and edit it.

Layout of a scenario file (every table except ``[profile]`` is optional)::

    [scenario]
    name = "thesis"
    description = "Reynolds (1979) F-4 tactical mission"

    [earth]
    model = "thesis"                  # "thesis" (spherical, eqs. 11-13) or "wgs84"

    [profile]                         # the segment language, see docs/profile.md
    preset = "thesis"                 # a bundled profile, or start/segment tables inline

    [sensors]                         # see docs/sensors.md
    set = "thesis-laser"

    [analysis]
    duration = "30 min"               # omit to use the profile's own length
    sensor_rate = "50 Hz"
    nav_rate = "5 Hz"
    output_rate = "1 Hz"
    algorithm = "thesis"              # "thesis" or "exact"
    vertical_time_constant = "100 s"  # third-order baro loop, triple pole at -1/tau
    monte_carlo_runs = 1000
    seed = 1979

    [alignment]                       # how the navigator starts, see docs/alignment.md
    mode = "truth"                    # "truth" (the thesis), "stationary" or "given"

    [[limits]]                        # one table per limit
    output = "horizontal_position"
    rate = "1 nmi/hr"                 # limit = max(rate * t, floor)
    floor = "0.2 nmi"
    [[limits]]
    output = "v_north"
    max = "3 ft/s"

Errors are :class:`~linerr.errors.ScenarioError` whose message starts with the file name and the key
path (``thesis.toml: analysis.nav_rate: ...``) and says what is allowed.
"""

from __future__ import annotations

import hashlib
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

from linerr.alignment import Alignment, parse_alignment
from linerr.errors import LinerrError, ScenarioError
from linerr.limits import Limit
from linerr.tomlfile import parse_toml_text, read_toml_file
from linerr.units import parse_quantity

__all__ = [
    "ALLOCATION_TABLE",
    "OUTPUT_NAMES",
    "AnalysisOptions",
    "Scenario",
    "bundled_scenario_names",
    "bundled_scenario_text",
    "load_scenario",
    "parse_scenario",
    "replace_sensors_table",
]

#: Navigation outputs that limits and reports may name.
OUTPUT_NAMES: tuple[str, ...] = (
    "roll",
    "pitch",
    "yaw",
    "v_north",
    "v_east",
    "v_up",
    "lat",
    "lon",
    "alt",
    "horizontal_position",
    "cep",
)

_ALGORITHMS = ("thesis", "exact")
_EARTH_MODELS = ("thesis", "spherical", "wgs84")
_TOP_LEVEL = (
    "scenario",
    "earth",
    "profile",
    "sensors",
    "analysis",
    "limits",
    "allocation",
    "structure",
    "alignment",
    "gravity",
    "baro",
)


def _fail(where: str, path: str, message: str) -> ScenarioError:
    prefix = f"{where}: " if where else ""
    return ScenarioError(f"{prefix}{path}: {message}")


def _check_keys(table: Mapping[str, Any], allowed: tuple[str, ...], where: str, path: str) -> None:
    for key in table:
        if key not in allowed:
            raise _fail(
                where,
                f"{path}.{key}" if path else key,
                f"unknown key; allowed: {', '.join(allowed)}",
            )


def _table(raw: Mapping[str, Any], key: str, where: str) -> dict[str, Any]:
    value = raw.get(key, {})
    if not isinstance(value, dict):
        raise _fail(where, key, f"must be a table, got {type(value).__name__} {value!r}")
    return value


def _quantity(
    table: Mapping[str, Any],
    key: str,
    kind: str,
    where: str,
    path: str,
    default: str | float | None,
    *,
    positive: bool = True,
) -> float:
    text = table.get(key, default)
    full = f"{path}.{key}"
    if isinstance(text, bool) or not isinstance(text, str | int | float):
        raise _fail(where, full, f"must be a quantity string such as {default!r}, got {text!r}")
    try:
        value = parse_quantity(text, kind, field=full)
    except LinerrError as exc:  # its message starts with the key path already
        raise ScenarioError(f"{where}: {exc}" if where else str(exc)) from None
    if positive and not value > 0.0:
        raise _fail(where, full, f"must be positive, got {text!r}")
    return value


def _integer(
    table: Mapping[str, Any],
    key: str,
    where: str,
    path: str,
    default: int,
    low: int,
    high: int | None = None,
) -> int:
    value = table.get(key, default)
    if isinstance(value, bool) or not isinstance(value, int):
        raise _fail(where, f"{path}.{key}", f"must be an integer, got {value!r}")
    if value < low:
        raise _fail(where, f"{path}.{key}", f"must be >= {low}, got {value}")
    if high is not None and value > high:
        raise _fail(where, f"{path}.{key}", f"must be <= {high:,}, got {value:,}")
    return value


def _in_range(
    table: Mapping[str, Any],
    key: str,
    value: float,
    low: tuple[float, str],
    high: tuple[float, str],
    where: str,
) -> None:
    """Refuse an analysis value outside its plausible range (stated in the message)."""
    if not low[0] <= value <= high[0]:
        raise _fail(
            where,
            f"analysis.{key}",
            f"{table.get(key)!r} is outside the range linerr accepts, {low[1]} to {high[1]}",
        )


MAX_RUNS = 1_000_000
"""Most Monte Carlo runs a scenario may ask for."""
_SENSOR_RATE_RANGE = ((1.0, "1 Hz"), (10_000.0, "10 kHz"))
_VERTICAL_TAU_RANGE = ((1.0, "1 s"), (1e5, "1e5 s"))


@dataclass(frozen=True)
class AnalysisOptions:
    """Analysis options of a scenario, SI.

    Attributes
    ----------
    duration : float or None
        Length of the analysed flight, s; ``None`` uses the profile's own length. Longer than the
        profile extends its final straight-and-level flight.
    sensor_rate, nav_rate, output_rate : float
        Sensor increment rate, navigation (low-speed loop) rate and output rate, Hz.
    algorithm : str
        Nonlinear mechanization, ``"thesis"`` or ``"exact"``.
    vertical_time_constant : float
        Time constant of the third-order baro-damped vertical channel (triple pole at -1/tau), s.
    monte_carlo_runs : int
        Default number of Monte Carlo runs.
    seed : int
        Default seed of every random draw.
    """

    duration: float | None = None
    sensor_rate: float = 50.0
    nav_rate: float = 5.0
    output_rate: float = 1.0
    algorithm: str = "thesis"
    vertical_time_constant: float = 100.0
    monte_carlo_runs: int = 1000
    seed: int = 1979


_LIMIT_KIND = {
    "roll": "angle",
    "pitch": "angle",
    "yaw": "angle",
    "v_north": "velocity",
    "v_east": "velocity",
    "v_up": "velocity",
    "lat": "length",
    "lon": "length",
    "alt": "length",
    "horizontal_position": "length",
    "cep": "length",
}


def _parse_limits(raw: Any, where: str) -> tuple[Limit, ...]:
    if raw is None:
        return ()
    if not isinstance(raw, list):
        raise _fail(where, "limits", "must be an array of tables ([[limits]]), got " + repr(raw))
    limits = []
    for index, entry in enumerate(raw):
        path = f"limits[{index}]"
        if not isinstance(entry, dict):
            raise _fail(where, path, f"must be a table, got {entry!r}")
        _check_keys(entry, ("output", "max", "rate", "floor", "start", "end"), where, path)
        output = entry.get("output")
        if not isinstance(output, str) or output not in _LIMIT_KIND:
            raise _fail(
                where,
                f"{path}.output",
                f"unknown output {output!r}; allowed: {', '.join(_LIMIT_KIND)}",
            )
        kind = _LIMIT_KIND[output]
        has_max, has_rate = "max" in entry, "rate" in entry
        if has_max == has_rate:
            raise _fail(where, path, "give exactly one of 'max' or 'rate'")
        rate_kind = "position_rate" if kind == "length" else "angular_rate"
        if has_rate and kind == "velocity":
            raise _fail(where, f"{path}.rate", "a rate limit applies to positions and angles only")
        limit = Limit(
            output=output,
            max=_quantity(entry, "max", kind, where, path, None) if has_max else None,
            rate=_quantity(entry, "rate", rate_kind, where, path, None) if has_rate else None,
            floor=_quantity(entry, "floor", kind, where, path, 0.0, positive=False),
            start=_quantity(entry, "start", "time", where, path, 0.0, positive=False),
            end=_quantity(entry, "end", "time", where, path, None) if "end" in entry else math.inf,
        )
        if limit.floor < 0.0:
            raise _fail(where, f"{path}.floor", f"must not be negative, got {entry['floor']!r}")
        if limit.start < 0.0 or limit.end <= limit.start:
            window = f"[{entry.get('start', 0)!r}, {entry.get('end', 'the end')!r}]"
            raise _fail(where, path, f"time window {window} (start, end) is empty or negative")
        limits.append(limit)
    return tuple(limits)


#: Keys of the ``[allocation]`` table and the plain type each must have (the allocator,
#: ``linerr.allocate.options``, checks the values' meaning).
ALLOCATION_TABLE: dict[str, tuple[type, ...]] = {
    "method": (str,),
    "position_probability": (int, float),
    "velocity_probability": (int, float),
    "tolerance_sigma": (dict,),
    "directions": (int,),
    "noise_sigma": (int, float),
    "design_margin": (int, float),
    "decide": (list,),
    "cost": (str,),
    "exponent": (int, float),
    "floor_ratio": (int, float),
    "ceiling_ratio": (int, float),
    "weights": (dict,),
    "floors": (dict,),
    "ceilings": (dict,),
    "missions": (list,),
}


def _check_allocation(table: Mapping[str, Any], where: str) -> None:
    """Plain-data check of ``[allocation]``: known keys, each value of its kind."""
    _check_keys(table, tuple(ALLOCATION_TABLE), where, "allocation")
    for key, value in table.items():
        kinds = ALLOCATION_TABLE[key]
        if isinstance(value, bool) or not isinstance(value, kinds):
            names = " or ".join("table" if k is dict else k.__name__ for k in kinds)
            raise _fail(where, f"allocation.{key}", f"must be a {names}, got {value!r}")


def _parse_analysis(raw: Mapping[str, Any], where: str) -> AnalysisOptions:
    table = _table(raw, "analysis", where)
    defaults = AnalysisOptions()
    _check_keys(
        table,
        (
            "duration",
            "sensor_rate",
            "nav_rate",
            "output_rate",
            "algorithm",
            "vertical_time_constant",
            "monte_carlo_runs",
            "seed",
        ),
        where,
        "analysis",
    )
    path = "analysis"
    duration = (
        _quantity(table, "duration", "time", where, path, None) if "duration" in table else None
    )
    sensor_rate = _quantity(table, "sensor_rate", "frequency", where, path, "50 Hz")
    nav_rate = _quantity(table, "nav_rate", "frequency", where, path, "5 Hz")
    output_rate = _quantity(table, "output_rate", "frequency", where, path, "1 Hz")
    ratio = sensor_rate / nav_rate
    if not math.isfinite(ratio) or abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
        raise _fail(
            where,
            "analysis.nav_rate",
            "sensor_rate / nav_rate must be a whole number >= 1, "
            f"got {sensor_rate:g} / {nav_rate:g}",
        )
    if output_rate > nav_rate:
        raise _fail(
            where,
            "analysis.output_rate",
            f"must not exceed nav_rate ({nav_rate:g} Hz), got {output_rate:g} Hz",
        )
    _in_range(table, "sensor_rate", sensor_rate, *_SENSOR_RATE_RANGE, where)
    if duration is not None:
        shortest = 2.0 / output_rate
        if duration < shortest:
            raise _fail(
                where,
                "analysis.duration",
                f"{table['duration']!r} is shorter than two output intervals "
                f"({shortest:g} s at output_rate {output_rate:g} Hz)",
            )
    tau = _quantity(table, "vertical_time_constant", "time", where, path, "100 s")
    tau_low = max(_VERTICAL_TAU_RANGE[0][0], 10.0 / nav_rate)
    _in_range(
        table,
        "vertical_time_constant",
        tau,
        (tau_low, f"{tau_low:g} s (and 10 navigation periods)"),
        _VERTICAL_TAU_RANGE[1],
        where,
    )
    algorithm = table.get("algorithm", defaults.algorithm)
    if algorithm not in _ALGORITHMS:
        raise _fail(
            where,
            "analysis.algorithm",
            f"unknown algorithm {algorithm!r}; allowed: {', '.join(_ALGORITHMS)}",
        )
    return AnalysisOptions(
        duration=duration,
        sensor_rate=sensor_rate,
        nav_rate=nav_rate,
        output_rate=output_rate,
        algorithm=algorithm,
        vertical_time_constant=tau,
        monte_carlo_runs=_integer(
            table, "monte_carlo_runs", where, path, defaults.monte_carlo_runs, 1, MAX_RUNS
        ),
        seed=_integer(table, "seed", where, path, defaults.seed, 0),
    )


@dataclass(frozen=True)
class Scenario:
    """A validated scenario.

    Attributes
    ----------
    name, description : str
        Identification.
    earth_model : str
        Earth model name, see :func:`linerr.earth.get_earth`.
    profile_raw, sensors_raw : dict
        The ``[profile]`` and ``[sensors]`` tables as written; :meth:`profile` and :meth:`sensors`
        parse them (validated already at load time).
    analysis : AnalysisOptions
        Rates, duration, algorithm, Monte Carlo defaults.
    limits : tuple of Limit
        Accuracy limits.
    allocation_raw : dict
        The optional ``[allocation]`` table (limit form, costs, technology bounds), checked here
        as plain data (known keys, value types); the allocator interprets it
        (:func:`linerr.allocate.scenario_options`), so this module never imports it.
    structure_raw : dict
        The optional ``[structure]`` table (structural modes, docs/structure.md); ``{}`` when
        absent. :meth:`structure` parses it.
    alignment : linerr.alignment.Alignment
        The ``[alignment]`` table: ``truth`` (default), ``stationary`` or ``given``
        (docs/alignment.md); :meth:`budget`, :meth:`simulate`, :meth:`validate` and
        :meth:`allocate` honour it.
    gravity_raw : dict
        The optional ``[gravity]`` table (gravity anomaly and deflection of the vertical,
        :mod:`linerr.gravity`); ``{}`` when absent (no disturbance). :meth:`gravity` parses it.
    baro_raw : dict
        The optional ``[baro]`` table (errors of the vertical channel's barometric reference,
        :mod:`linerr.baro`); ``{}`` when absent (the reference is the true altitude).
        :meth:`baro` parses it.
    source : str
        Where the scenario came from (file path or ``bundled:NAME``).
    sha256 : str
        Hash of the scenario text, recorded in every report for reproducibility.
    """

    name: str
    description: str
    earth_model: str
    profile_raw: dict[str, Any] = field(repr=False)
    sensors_raw: dict[str, Any] = field(repr=False)
    analysis: AnalysisOptions
    limits: tuple[Limit, ...]
    source: str
    sha256: str
    structure_raw: dict[str, Any] = field(default_factory=dict, repr=False)
    allocation_raw: dict[str, Any] = field(default_factory=dict, repr=False)
    alignment: Alignment = field(default_factory=Alignment)
    gravity_raw: dict[str, Any] = field(default_factory=dict, repr=False)
    baro_raw: dict[str, Any] = field(default_factory=dict, repr=False)

    def with_alignment(self, alignment: Alignment | Mapping[str, Any]) -> Scenario:
        """The same scenario with another alignment (for example the thesis both ways).

        Parameters
        ----------
        alignment : Alignment or mapping
            An :class:`~linerr.alignment.Alignment`, or an ``[alignment]`` table as written
            (``{"mode": "stationary", "duration": "10 min"}``), validated as at load time.

        Returns
        -------
        Scenario
            A copy; its ``sha256`` still identifies the file it came from.
        """
        import dataclasses

        if not isinstance(alignment, Alignment):
            alignment = parse_alignment(alignment, self.source)
        return dataclasses.replace(self, alignment=alignment)

    def earth(self) -> Any:
        """Return the :class:`linerr.earth.EarthModel` the scenario names."""
        from linerr.earth import get_earth

        return get_earth(self.earth_model)

    def profile(self) -> Any:
        """Return the parsed profile (:func:`linerr.profile.parse_profile`)."""
        from linerr.profile import parse_profile

        return parse_profile(self.profile_raw, where=f"{self.source}: profile", earth=self.earth())

    def sensors(self) -> Any:
        """Return the sensor set (:func:`linerr.sensors.load_sensor_set`)."""
        from linerr.sensors import load_sensor_set

        return load_sensor_set(self.sensors_raw, where=f"{self.source}: sensors")

    def gravity(self) -> Any:
        """The gravity disturbance of the ``[gravity]`` table
        (:class:`linerr.gravity.GravityDisturbance`), or None when the table is absent."""
        from linerr.gravity import parse_gravity

        return parse_gravity(self.gravity_raw or None, where=f"{self.source}: gravity")

    def structure(self) -> dict[str, Any]:
        """The parsed ``[structure]`` table (:func:`linerr.structure.parse_structure`).

        Returns
        -------
        dict
            ``enabled``, ``spec``, ``station``, ``stations``, ``coupling``, ``lever_arm``; the
            defaults (modes enabled only for the report's study) when the table is absent.
        """
        from linerr.structure import parse_structure

        return parse_structure(self.structure_raw, where=f"{self.source}: structure")

    def baro(self) -> Any:
        """The baro reference's errors (:class:`linerr.baro.BaroErrors`), or None without a
        ``[baro]`` table."""
        from linerr.baro import parse_baro

        return parse_baro(self.baro_raw, where=f"{self.source}: baro")

    def trajectory(self, *, sensor_rate: float | None = None, duration: float | None = None) -> Any:
        """Generate the scenario's truth trajectory with exact increments.

        Parameters
        ----------
        sensor_rate : float, optional
            Increment rate, Hz; default ``analysis.sensor_rate``.
        duration : float, optional
            Flight length, s; default ``analysis.duration`` (or the profile's own length).

        Returns
        -------
        linerr.profile.Trajectory
        """
        from linerr.profile import generate_trajectory

        return generate_trajectory(
            self.profile(),
            self.earth(),
            sensor_rate=self.analysis.sensor_rate if sensor_rate is None else sensor_rate,
            duration=self.analysis.duration if duration is None else duration,
        )

    # ------------------------------------------------------------------------- the study API
    def vertical(self) -> Any:
        """The scenario's baro-damped vertical channel (:class:`linerr.vertical.VerticalChannel`:
        triple pole at ``-1 / analysis.vertical_time_constant``)."""
        from linerr.vertical import VerticalChannel

        return VerticalChannel.from_time_constant(
            self.analysis.vertical_time_constant, float(self.earth().schuler_frequency(0.0, 0.0))
        )

    def simulator_options(self) -> dict[str, Any]:
        """Keyword options of :func:`linerr.nav.simulate` and :func:`linerr.nav.monte_carlo` that
        the scenario sets: algorithm, navigation and output rates, vertical channel, and the
        alignment when it is not ``truth``, the gravity disturbance (``gravity``, only when
        the scenario has a ``[gravity]`` table) and the baro reference's errors (``baro``, only
        when it has a ``[baro]`` table)."""
        options: dict[str, Any] = {
            "algorithm": self.analysis.algorithm,
            "output_rate": self.analysis.output_rate,
            "vertical": self.vertical(),
        }
        if self.alignment.mode != "truth":
            options["alignment"] = self.alignment
        baro = self.baro()
        if baro is not None:
            options["baro"] = baro
        if self.analysis.algorithm != "exact":
            options["nav_rate"] = self.analysis.nav_rate
        gravity = self.gravity()
        if gravity is not None:
            options["gravity"] = gravity
        return options

    def budget(self, *, duration: float | None = None, trajectory: Any = None) -> Any:
        """The linear error budget of the scenario (:func:`linerr.propagate.error_budget`).

        Parameters
        ----------
        duration : float, optional
            Flight length, s (default the scenario's).
        trajectory : linerr.profile.Trajectory, optional
            A trajectory already made from this scenario (saves its generation).

        Returns
        -------
        linerr.propagate.ErrorBudget
            Every source's response and the covariance at the scenario's output rate, with its
            vertical channel; ``.to_xarray()``, ``.to_pandas()``, ``.to_netcdf(path)`` export it.
        """
        from linerr.propagate import error_budget

        traj = self.trajectory(duration=duration) if trajectory is None else trajectory
        return error_budget(
            traj,
            self.sensors(),
            output_rate=self.analysis.output_rate,
            vertical=self.vertical(),
            alignment=None if self.alignment.mode == "truth" else self.alignment,
            gravity=self.gravity(),
            baro=self.baro(),
        )

    def simulate(
        self,
        *,
        duration: float | None = None,
        trajectory: Any = None,
        seed: int | None = None,
        **options: Any,
    ) -> Any:
        """One run of the nonlinear reference simulator (:func:`linerr.nav.simulate`).

        Parameters
        ----------
        duration : float, optional
            Flight length, s (default the scenario's).
        trajectory : linerr.profile.Trajectory, optional
            A trajectory already made from this scenario.
        seed : int, optional
            Seed of the random terms (default ``analysis.seed``).
        **options
            Passed on (``only``, ``scale``, ``algorithm``, ...); the scenario's algorithm, rates,
            vertical channel and alignment are the defaults. A ``given`` alignment starts the
            navigator with each initial error at +1 sigma (the deterministic reading, as every
            sensor term at its signed tolerance) unless ``initial`` is passed or ``only``
            selects sensor terms.

        Returns
        -------
        linerr.nav.SimulationResult
        """
        from linerr.nav import simulate

        traj = self.trajectory(duration=duration) if trajectory is None else trajectory
        kwargs = {**self.simulator_options(), **options}
        if kwargs.get("algorithm") == "exact":
            kwargs.pop("nav_rate", None)
        if self.alignment.mode == "given" and "initial" not in kwargs and "only" not in kwargs:
            kwargs["initial"] = self.alignment.init_tolerances()
        rng = self.analysis.seed if seed is None else seed
        return simulate(traj, self.sensors(), rng=rng, **kwargs)

    def validate(self, **options: Any) -> Any:
        """Linear model against the simulator, Monte Carlo and closed forms
        (:func:`linerr.validate.run_validation`; ``n_runs`` defaults to the scenario's
        ``monte_carlo_runs``).

        Returns
        -------
        linerr.validate.ValidationResult
        """
        from linerr.validate import run_validation

        options.setdefault("n_runs", self.analysis.monte_carlo_runs)
        return run_validation(self, **options)

    def allocate(self, *, duration: float | None = None, **options: Any) -> Any:
        """Minimum-cost tolerances for the scenario's limits, as ``linerr allocate`` runs them
        (its ``[allocation]`` table, method, margins, verification options).

        Parameters
        ----------
        duration : float, optional
            Flight length, s (default the scenario's).
        **options
            Override the scenario's choices (``method``, ``design_margin``, ``nonlinear``, ...;
            see :func:`linerr.allocate.allocate_scenario`).

        Returns
        -------
        linerr.allocate.ScenarioAllocation
        """
        from linerr.allocate import allocate_scenario, scenario_options

        traj = self.trajectory(duration=duration)
        kwargs: dict[str, Any] = {
            "options": scenario_options(self),
            "seed": self.analysis.seed,
            **self.simulator_options(),
            **options,
        }
        budget = self.budget(trajectory=traj)
        return allocate_scenario(traj, self.sensors(), budget, self.limits, **kwargs)

    def report(self, out_dir: str | Path = "linerr-report", **options: Any) -> Path:
        """Write the HTML report (:func:`linerr.report.write_report`); returns ``index.html``."""
        from linerr.report import write_report

        return Path(write_report(self, out_dir, **options))


def parse_scenario(
    raw: Mapping[str, Any],
    *,
    source: str = "<scenario>",
    text: str = "",
    base_dir: str | Path | None = None,
) -> Scenario:
    """Validate a scenario given as a TOML-like mapping.

    Parameters
    ----------
    raw : mapping
        The parsed TOML document.
    source : str
        Name used in error messages (a file name or ``bundled:NAME``).
    text : str
        The original text, hashed into :attr:`Scenario.sha256`.
    base_dir : str or Path, optional
        Folder that relative file names inside the scenario (``[sensors] set = "my.toml"``) are
        resolved against: the scenario file's folder. Default: the working directory.

    Returns
    -------
    Scenario

    Raises
    ------
    ScenarioError
        With the source, the key path and what is allowed.
    """
    where = source
    _check_keys(raw, _TOP_LEVEL, where, "")
    meta = _table(raw, "scenario", where)
    _check_keys(meta, ("name", "description"), where, "scenario")
    name = meta.get("name", Path(source).stem)
    description = meta.get("description", "")
    for key, value in (("name", name), ("description", description)):
        if not isinstance(value, str):
            raise _fail(where, f"scenario.{key}", f"must be a string, got {value!r}")
    earth_table = _table(raw, "earth", where)
    _check_keys(earth_table, ("model",), where, "earth")
    earth_model = earth_table.get("model", "thesis")
    if earth_model not in _EARTH_MODELS:
        raise _fail(
            where,
            "earth.model",
            f"unknown model {earth_model!r}; allowed: {', '.join(_EARTH_MODELS)}",
        )
    if "profile" not in raw:
        raise _fail(where, "profile", 'missing; give [profile] preset = "thesis" or segments')
    scenario = Scenario(
        name=name,
        description=description,
        earth_model=earth_model,
        profile_raw=_table(raw, "profile", where),
        sensors_raw=_resolve_sensor_paths(
            _table(raw, "sensors", where) or {"set": "thesis-laser"}, base_dir
        ),
        analysis=_parse_analysis(raw, where),
        limits=_parse_limits(raw.get("limits"), where),
        source=source,
        sha256=hashlib.sha256(text.encode()).hexdigest(),
        structure_raw=_table(raw, "structure", where),
        allocation_raw=_table(raw, "allocation", where),
        alignment=parse_alignment(_table(raw, "alignment", where), where),
        gravity_raw=_table(raw, "gravity", where),
        baro_raw=_table(raw, "baro", where),
    )
    # Validate the delegated sections now, so a bad scenario fails at load time, not mid-run.
    _check_work(scenario, where)
    scenario.profile()
    scenario.sensors()
    if scenario.structure_raw:
        scenario.structure()
    scenario.gravity()
    scenario.baro()
    _check_allocation(scenario.allocation_raw, where)
    return scenario


def _resolve_sensor_paths(table: dict[str, Any], base_dir: str | Path | None) -> dict[str, Any]:
    """Make a relative ``set = "file.toml"`` absolute against the scenario file's folder."""
    base = table.get("set")
    if base_dir is None or not isinstance(base, str) or not base.endswith(".toml"):
        return table
    path = Path(base).expanduser()
    if path.is_absolute():
        return table
    return {**table, "set": str(Path(base_dir) / path)}


def _check_work(scenario: Scenario, where: str) -> None:
    """Refuse, at load time, a flight whose trajectory would not fit in memory."""
    from linerr.profile.segments import check_sample_count

    a = scenario.analysis
    if a.duration is not None:
        try:
            check_sample_count(a.duration, a.sensor_rate, field="analysis.duration")
        except LinerrError as exc:
            raise ScenarioError(f"{where}: {exc}") from None


def replace_sensors_table(text: str, sensors_toml: str, table: str = "sensors") -> str:
    """Scenario TOML text with its ``[sensors]`` table (and sub-tables) replaced.

    Parameters
    ----------
    text : str
        A scenario's TOML text.
    sensors_toml : str
        The new ``[sensors]`` table (:func:`linerr.sensors.sensor_set_toml`).
    table : str, optional
        The table replaced (default ``"sensors"``; ``"baro"`` for :func:`linerr.baro.baro_toml`).

    Returns
    -------
    str
        The text with the old ``[sensors]``/``[sensors.*]`` sections removed and the new table in
        their place (at the end when the scenario had none); comments elsewhere are kept.
    """
    out: list[str] = []
    inserted = False
    skipping = False
    for line in text.splitlines(keepends=True):
        stripped = line.strip()
        if stripped.startswith("["):
            header = stripped.strip("[]").split("]")[0].strip()
            is_sensors = header == table or header.startswith(table + ".")
            if is_sensors and not inserted:
                out.append(sensors_toml.rstrip("\n") + "\n\n")
                inserted = True
            skipping = is_sensors
        if not skipping:
            out.append(line)
    if not inserted:
        out.append("\n" + sensors_toml)
    return "".join(out)


def bundled_scenario_names() -> tuple[str, ...]:
    """Return the names of the scenarios shipped with linerr."""
    folder = resources.files("linerr.data").joinpath("scenarios")
    return tuple(
        sorted(p.name.removesuffix(".toml") for p in folder.iterdir() if p.name.endswith(".toml"))
    )


def bundled_scenario_text(name: str) -> str:
    """Return the TOML text of a bundled scenario.

    Raises
    ------
    ScenarioError
        If ``name`` is not a bundled scenario.
    """
    names = bundled_scenario_names()
    if name not in names:
        raise ScenarioError(f"unknown bundled scenario {name!r}; bundled: {', '.join(names)}")
    path = resources.files("linerr.data").joinpath("scenarios", f"{name}.toml")
    return path.read_text(encoding="utf-8")


def load_scenario(spec: str | Path | None = None) -> Scenario:
    """Load a scenario from a file path or a bundled name.

    Parameters
    ----------
    spec : str, Path or None
        A path to a ``.toml`` file, or the name of a bundled scenario; ``None`` means ``"thesis"``.

    Returns
    -------
    Scenario

    Raises
    ------
    ScenarioError
        If the file is missing, is not valid TOML, or fails validation.
    """
    if spec is None:
        spec = "thesis"
    path = Path(spec)
    if path.suffix == ".toml" or path.exists():
        if not path.exists():
            raise ScenarioError(f"{path}: scenario file not found")
        raw, text = read_toml_file(path)
        return parse_scenario(raw, source=str(path), text=text, base_dir=path.resolve().parent)
    text = bundled_scenario_text(str(spec))
    source = f"bundled:{spec}"
    return parse_scenario(parse_toml_text(text, source), source=source, text=text)
