"""The ``[allocation]`` table of a scenario: limit form, costs and technology bounds.

Layout (every key optional)::

    [allocation]
    method = "statistical"         # "statistical" (default), "worst_case" or "signed" (thesis)
    position_probability = 0.5     # statistical: P(radial error <= L) (0.5: CEP)
    velocity_probability = 0.6827  # statistical: P(|v error| <= L) per axis (one sigma)
    noise_sigma = 3.0              # worst_case/signed: noise terms at k sigma
    directions = 64                # worst_case/signed: N directions of the horizontal norm
    design_margin = 0.02           # limits tightened by 2 % for the solve
    [allocation.tolerance_sigma]   # statistical: a tolerance is this many sigma (default 1)
    "accel.bias" = 3.0
    decide = ["gyro.bias", "gyro.misalignment", "accel.bias"]   # default: one group per term
    cost = "catalogue"             # fitted to the bundled grades; "power": weight x
                                   # (nominal / tolerance)^exponent; "log"
    exponent = 1.0
    floor_ratio = 0.01             # default technology floor, tolerance / nominal
    ceiling_ratio = 1.0            # default ceiling (never looser than the data sheet)
    [allocation.weights]           # cost weight per source, group prefix or wildcard
    "gyro.bias" = 3.0
    [allocation.floors]            # technology floors in data-sheet units (or a bare ratio)
    "gyro.bias" = "0.002 deg/hr"
    [allocation.ceilings]
    "accel.misalignment" = "1e-4 rad"

Floors and ceilings given as strings are parsed with the unit kind of the terms they match (a
pattern must not mix kinds); a bare number is a ratio to each matching source's nominal.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from linerr.allocate.costs import COST_KINDS, CostModel
from linerr.allocate.defaults import DEFAULT_DIRECTIONS, DEFAULT_NOISE_SIGMA, METHODS
from linerr.allocate.probability import (
    DEFAULT_POSITION_PROBABILITY,
    DEFAULT_VELOCITY_PROBABILITY,
    axis_factor,
)
from linerr.errors import LinerrError, ScenarioError

__all__ = ["ALLOCATION_KEYS", "AllocationOptions", "parse_allocation_options", "scenario_options"]

_KEYS = (
    "method",
    "position_probability",
    "velocity_probability",
    "tolerance_sigma",
    "directions",
    "noise_sigma",
    "design_margin",
    "decide",
    "cost",
    "exponent",
    "floor_ratio",
    "ceiling_ratio",
    "weights",
    "floors",
    "ceilings",
    "missions",
)
ALLOCATION_KEYS = _KEYS
"""Keys of a scenario's ``[allocation]`` table."""


@dataclass(frozen=True)
class AllocationOptions:
    """Validated allocation options (see the module docstring for the TOML layout).

    Attributes
    ----------
    method : str
        Limit form, one of :data:`linerr.allocate.METHODS`.
    position_probability, velocity_probability : float
        Statistical readings of the horizontal and per-axis velocity limits.
    tolerance_sigma : mapping
        Pattern -> how many sigma a constant term's tolerance is (statistical).
    directions : int
        N of the horizontal direction rows (deterministic methods).
    noise_sigma, design_margin : float
        Noise allowance (sigma) of the deterministic methods, limit tightening (fraction).
    decide : tuple of str or None
        Decision groups (None: one per term).
    cost : CostModel
        The hand-given part of the cost (weights, exponent).
    cost_kind : str
        ``"catalogue"`` (default: the power cost fitted to the bundled grade catalogue, per term
        group, :func:`linerr.allocate.fit_catalogue_cost`; groups it does not price keep
        :attr:`cost`), ``"power"`` or ``"log"``.
    floor_ratio, ceiling_ratio : float
        Default bounds, tolerance / nominal.
    floors, ceilings : mapping
        Pattern -> data-sheet string or ratio (resolved by :meth:`bounds`).
    missions : tuple of str
        Further scenarios (bundled names or paths) whose missions the same tolerance set must
        meet (``linerr allocate`` loads them).
    """

    method: str = "statistical"
    position_probability: float = DEFAULT_POSITION_PROBABILITY
    velocity_probability: float = DEFAULT_VELOCITY_PROBABILITY
    tolerance_sigma: Mapping[str, float] = field(default_factory=dict)
    directions: int = DEFAULT_DIRECTIONS
    noise_sigma: float = DEFAULT_NOISE_SIGMA
    design_margin: float = 0.02
    decide: tuple[str, ...] | None = None
    cost: CostModel = field(default_factory=CostModel)
    cost_kind: str = "catalogue"
    floor_ratio: float = 0.01
    ceiling_ratio: float = 1.0
    floors: Mapping[str, str | float] = field(default_factory=dict)
    ceilings: Mapping[str, str | float] = field(default_factory=dict)
    missions: tuple[str, ...] = ()

    @property
    def k(self) -> float:
        """Sigma multiple of the statistical velocity reading (z of ``velocity_probability``)."""
        return axis_factor(self.velocity_probability)

    def bounds(self, sensor_set: Any) -> tuple[dict[str, float], dict[str, float]]:
        """Floors and ceilings per source name, SI, for :class:`AllocationProblem`.

        Raises
        ------
        LinerrError
            A pattern that matches no source, a string whose unit does not fit the matched
            terms, or a pattern that mixes terms of different unit kinds.
        """
        return (
            _resolve(self.floors, sensor_set, "allocation.floors"),
            _resolve(self.ceilings, sensor_set, "allocation.ceilings"),
        )


def _resolve(table: Mapping[str, str | float], sensor_set: Any, path: str) -> dict[str, float]:
    from linerr.sensors import match_sources, term_spec
    from linerr.units import parse_quantity

    out: dict[str, float] = {}
    for pattern, value in table.items():
        names = match_sources(sensor_set, [pattern], where=f"{path}.{pattern}")
        sources = [sensor_set.source(n) for n in names]
        if isinstance(value, str):
            kinds = {term_spec(s.sensor, s.term).quantity for s in sources}
            if len(kinds) != 1:
                raise LinerrError(
                    f"{path}.{pattern}: the pattern matches terms of different units "
                    f"({', '.join(sorted(kinds))}); give a ratio or a narrower pattern"
                )
            si = parse_quantity(value, kinds.pop(), field=f"{path}.{pattern}")
            out.update({s.name: si for s in sources})
        else:
            out.update({s.name: float(value) * s.tolerance for s in sources})
    return out


MAX_EXPONENT = 8.0  # cost ~ ratio^-p: beyond this the objective spans more than 1e16 over the
# floor-to-ceiling range (0.01 to 1) and the solver's arithmetic fails
MAX_WEIGHT = 1e9  # relative costs; a larger spread than this is a unit mistake


def _number(
    raw: Mapping[str, Any],
    key: str,
    default: float,
    where: str,
    *,
    low: float,
    high: float = math.inf,
    low_open: bool = False,
) -> float:
    value = raw.get(key, default)
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ScenarioError(f"{where}.{key}: must be a number, got {value!r}")
    value = float(value)
    ok = (value > low if low_open else value >= low) and value <= high and math.isfinite(value)
    if not ok:
        lo = f"> {low:g}" if low_open else f">= {low:g}"
        hi = "" if math.isinf(high) else f" and <= {high:g}"
        raise ScenarioError(f"{where}.{key}: must be {lo}{hi}, got {value!r}")
    return value


def _bound_table(raw: Any, where: str) -> dict[str, str | float]:
    if not isinstance(raw, Mapping):
        raise ScenarioError(f"{where}: must be a table of pattern = value, got {raw!r}")
    out: dict[str, str | float] = {}
    for pattern, value in raw.items():
        if isinstance(value, bool) or not isinstance(value, str | int | float):
            raise ScenarioError(
                f'{where}.{pattern}: must be a data-sheet value such as "0.002 deg/hr" or a '
                f"ratio to nominal, got {value!r}"
            )
        if not isinstance(value, str) and not (math.isfinite(value) and value > 0):
            raise ScenarioError(f"{where}.{pattern}: a ratio must be > 0, got {value!r}")
        out[str(pattern)] = value
    return out


def parse_allocation_options(
    raw: Mapping[str, Any], *, where: str = "allocation"
) -> AllocationOptions:
    """Validate a scenario's ``[allocation]`` table.

    Parameters
    ----------
    raw : mapping
        The table (``{}`` gives the defaults).
    where : str
        Key path prefix of error messages.

    Returns
    -------
    AllocationOptions

    Raises
    ------
    ScenarioError
        Naming the key path, the value and what is allowed.
    """
    if not isinstance(raw, Mapping):
        raise ScenarioError(f"{where}: must be a table, got {raw!r}")
    for key in raw:
        if key not in _KEYS:
            raise ScenarioError(f"{where}.{key}: unknown key; allowed: {', '.join(_KEYS)}")
    method = raw.get("method", "statistical")
    if method not in METHODS:
        raise ScenarioError(
            f"{where}.method: unknown method {method!r}; allowed: {', '.join(METHODS)}"
        )
    cost_kind = raw.get("cost", "catalogue")
    if cost_kind not in (*COST_KINDS, "catalogue"):
        raise ScenarioError(
            f"{where}.cost: unknown cost {cost_kind!r}; allowed: catalogue, {', '.join(COST_KINDS)}"
        )
    decide = raw.get("decide")
    if decide is not None and (
        not isinstance(decide, list) or not decide or not all(isinstance(d, str) for d in decide)
    ):
        raise ScenarioError(f"{where}.decide: must be a non-empty list of names, got {decide!r}")
    weights = raw.get("weights", {})
    if not isinstance(weights, Mapping):
        raise ScenarioError(f"{where}.weights: must be a table of pattern = weight")
    clean_weights: dict[str, float] = {}
    for pattern, w in weights.items():
        if isinstance(w, bool) or not isinstance(w, int | float) or not 0 <= w <= MAX_WEIGHT:
            raise ScenarioError(
                f"{where}.weights.{pattern}: must be a number from 0 to {MAX_WEIGHT:g} (a relative "
                f"cost), got {w!r}"
            )
        clean_weights[str(pattern)] = float(w)
    exponent = _number(raw, "exponent", 1.0, where, low=0.0, low_open=True, high=MAX_EXPONENT)
    floor_ratio = _number(raw, "floor_ratio", 0.01, where, low=0.0, low_open=True)
    ceiling_ratio = _number(raw, "ceiling_ratio", 1.0, where, low=0.0, low_open=True)
    if floor_ratio > ceiling_ratio:
        raise ScenarioError(
            f"{where}.floor_ratio: {floor_ratio:g} is above ceiling_ratio {ceiling_ratio:g}"
        )
    try:
        kind = "power" if cost_kind == "catalogue" else cost_kind
        cost = CostModel(kind=kind, p=exponent, weights=clean_weights)
    except LinerrError as exc:
        raise ScenarioError(f"{where}: {exc}") from None
    directions = raw.get("directions", DEFAULT_DIRECTIONS)
    if (
        isinstance(directions, bool)
        or not isinstance(directions, int)
        or directions < 8
        or (directions % 2)
    ):
        raise ScenarioError(f"{where}.directions: must be an even integer >= 8, got {directions!r}")
    tsig = raw.get("tolerance_sigma", {})
    if not isinstance(tsig, Mapping):
        raise ScenarioError(f"{where}.tolerance_sigma: must be a table of pattern = multiple")
    clean_tsig: dict[str, float] = {}
    for pattern, k in tsig.items():
        if isinstance(k, bool) or not isinstance(k, int | float) or not (0 < k < math.inf):
            raise ScenarioError(
                f"{where}.tolerance_sigma.{pattern}: must be a number > 0 (1: the tolerance is "
                f"one sigma; 3: a maximum read as 3 sigma), got {k!r}"
            )
        clean_tsig[str(pattern)] = float(k)
    prob = {
        key: _number(raw, key, default, where, low=0.0, high=1.0, low_open=True)
        for key, default in (
            ("position_probability", DEFAULT_POSITION_PROBABILITY),
            ("velocity_probability", DEFAULT_VELOCITY_PROBABILITY),
        )
    }
    for key, value in prob.items():
        if value >= 1.0:
            raise ScenarioError(f"{where}.{key}: must be < 1, got {value!r}")
    missions = raw.get("missions", [])
    if not isinstance(missions, list) or not all(isinstance(m, str) and m for m in missions):
        raise ScenarioError(
            f"{where}.missions: must be a list of scenario names or paths, got {missions!r}"
        )
    return AllocationOptions(
        cost_kind=cost_kind,
        missions=tuple(missions),
        method=method,
        position_probability=prob["position_probability"],
        velocity_probability=prob["velocity_probability"],
        tolerance_sigma=clean_tsig,
        directions=directions,
        noise_sigma=_number(raw, "noise_sigma", DEFAULT_NOISE_SIGMA, where, low=0.0),
        design_margin=_number(raw, "design_margin", 0.02, where, low=0.0, high=0.5),
        decide=None if decide is None else tuple(decide),
        cost=cost,
        floor_ratio=floor_ratio,
        ceiling_ratio=ceiling_ratio,
        floors=_bound_table(raw.get("floors", {}), f"{where}.floors"),
        ceilings=_bound_table(raw.get("ceilings", {}), f"{where}.ceilings"),
    )


def scenario_options(scenario: Any) -> AllocationOptions:
    """The :class:`AllocationOptions` of a :class:`linerr.scenario.Scenario`'s ``[allocation]``.

    The scenario holds the table as validated plain data; the allocator interprets it here (so
    the scenario module never imports the allocator).
    """
    return parse_allocation_options(scenario.allocation_raw, where=f"{scenario.source}: allocation")
