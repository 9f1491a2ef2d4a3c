"""The linear-versus-nonlinear case list of any scenario, and running one case.

Cases (for every deterministic sensor term of the scenario's set, i.e. kinds ``constant`` and
``lag``, and every baro reference term of its ``[baro]`` table, :mod:`linerr.baro`):

* ``source``: each term alone at its tolerance (``sign * tolerance``);
* ``group``: the thesis's groups ``gyro``, ``accel`` (and ``baro``), ``all`` and each term group
  (``gyro.bias``, ``accel.misalignment``, ``baro.lag``, ...) at tolerance;
* ``group_50``: each of those groups with every term at 50 %;
* ``source_10x``: each term alone at 10 x its tolerance, to show where linearity starts to fail
  (reported, not held to the bar).

The nonlinear error of a case is its run minus the ideal-sensor run with the same algorithm,
rates and vertical channel, so the algorithm's computational error (reported separately) is not
charged to the linear model. Random walk and quantization are stochastic: they have no
deterministic response and are validated by the Monte Carlo comparison; the nonlinear case runs
switch on exactly the case's deterministic terms.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from linerr.validate.metrics import NRMS_BAR, OUTPUT_CLASS, VALIDATION_OUTPUTS, compare

__all__ = [
    "CASE_KINDS",
    "Case",
    "CaseResult",
    "build_cases",
    "deterministic_sources",
    "linear_outputs",
    "nonlinear_outputs",
    "run_case",
]

FloatArray = NDArray[np.float64]

CASE_KINDS: tuple[str, ...] = ("source", "group", "group_50", "source_10x")
"""Kinds of case; the bar applies to every kind except ``source_10x``."""

DETERMINISTIC_KINDS = ("constant", "lag")


@dataclass(frozen=True)
class Case:
    """One linear-versus-nonlinear case.

    Attributes
    ----------
    label : str
        Unique label (``"gyro.bias.x"``, ``"gyro"``, ``"gyro@50%"``, ``"gyro.bias.x@10x"``).
    kind : str
        One of :data:`CASE_KINDS`.
    source : str
        Source name or group prefix (``"all"`` for every term).
    names : tuple of str
        The deterministic terms switched on.
    scale : float
        Factor on their tolerances.
    """

    label: str
    kind: str
    source: str
    names: tuple[str, ...]
    scale: float

    @property
    def bar_applies(self) -> bool:
        """True when the NRMS bar applies (every kind except ``source_10x``)."""
        return self.kind != "source_10x"


@dataclass(frozen=True)
class CaseResult:
    """Metrics of one case and output (SI; lat / lon as ground distance, m).

    Attributes
    ----------
    case : Case
    duration : float
        Profile length, s.
    output : str
    nrms, peak_diff, final_diff, rms_nonlinear, peak_nonlinear, floor : float
    scored : bool
        Nonlinear RMS above the noise floor.
    bar : float or None
        NRMS bar of the output class (None for ``source_10x`` cases).
    passed : bool or None
        When scored and the bar applies: ``nrms <= bar`` or the RMS difference within the
        floor (:meth:`linerr.validate.metrics.Comparison.verdict`); else None.
    rms_diff : float
        ``rms(lin - nl)``, SI.
    agreement : str
        How the verdict was reached: ``"nrms"``, ``"within one pulse"``, ``"fails"``,
        ``"not scored"`` or ``"no bar"``.
    """

    case: Case
    duration: float
    output: str
    nrms: float
    peak_diff: float
    final_diff: float
    rms_nonlinear: float
    peak_nonlinear: float
    floor: float
    scored: bool
    bar: float | None
    passed: bool | None = field(default=None)
    rms_diff: float = 0.0
    agreement: str = "not scored"


def deterministic_sources(sensor_set: Any) -> tuple[str, ...]:
    """Names of the set's deterministic terms (``constant`` and ``lag``), in set order.

    Parameters
    ----------
    sensor_set : SensorSet

    Returns
    -------
    tuple of str
    """
    if sensor_set is None:
        return ()
    return tuple(str(s.name) for s in sensor_set.sources if s.kind in DETERMINISTIC_KINDS)


def _groups(names: Sequence[str]) -> list[str]:
    out: list[str] = []
    for sensor in ("gyro", "accel", "baro"):
        if any(n.startswith(sensor + ".") for n in names):
            out.append(sensor)
    if names:
        out.append("all")
    for n in names:
        g = n.rsplit(".", 1)[0]
        if g not in out:
            out.append(g)
    return out


def _select(names: Sequence[str], prefix: str) -> tuple[str, ...]:
    if prefix == "all":
        return tuple(names)
    return tuple(n for n in names if n == prefix or n.startswith(prefix + "."))


def build_cases(
    sensor_set: Any,
    *,
    include_10x: bool = True,
    include_50: bool = True,
    baro: Any = None,
) -> list[Case]:
    """The case list of a sensor set (and baro reference errors).

    Parameters
    ----------
    sensor_set : SensorSet or None
    include_10x, include_50 : bool
        Include the ``source_10x`` and ``group_50`` cases.
    baro : linerr.baro.BaroErrors, optional
        Baro reference errors; each term that is on is a source of its own.

    Returns
    -------
    list of Case
        Sources, groups, groups at 50 %, sources at 10 x (in that order).
    """
    names = deterministic_sources(sensor_set)
    if baro is not None:
        names = names + tuple(baro.tolerances)
    cases = [Case(n, "source", n, (n,), 1.0) for n in names]
    groups = _groups(names)
    cases += [Case(g, "group", g, _select(names, g), 1.0) for g in groups]
    if include_50:
        cases += [Case(f"{g}@50%", "group_50", g, _select(names, g), 0.5) for g in groups]
    if include_10x:
        cases += [Case(f"{n}@10x", "source_10x", n, (n,), 10.0) for n in names]
    return cases


def _ground(lat_err: FloatArray, lon_err: FloatArray, lat: FloatArray, alt: FloatArray, earth: Any):
    R_N, R_E = earth.radii(lat)
    return lat_err * (R_N + alt), lon_err * (R_E + alt) * np.cos(lat)


def nonlinear_outputs(result: Any) -> dict[str, FloatArray]:
    """A simulation's errors with lat / lon as ground distance.

    Parameters
    ----------
    result : SimulationResult

    Returns
    -------
    dict of str to ndarray
        Output -> history, SI (lat / lon in m).
    """
    e = result.errors
    north, east = _ground(e["lat"], e["lon"], result.truth_lat, result.truth_alt, result.earth)
    out = {o: np.asarray(e[o], dtype=float) for o in VALIDATION_OUTPUTS}
    out["lat"], out["lon"] = north, east
    return out


def difference(run: Mapping[str, FloatArray], ideal: Mapping[str, FloatArray]) -> dict:
    """Run minus ideal run per output; horizontal position as the ground distance of the
    lat / lon differences (not the difference of the two runs' horizontal positions)."""
    out = {o: np.asarray(run[o]) - np.asarray(ideal[o]) for o in VALIDATION_OUTPUTS}
    out["horizontal_position"] = np.hypot(out["lat"], out["lon"])
    return out


def linear_outputs(responses: Any, names: Sequence[str], scale: float, n: int) -> dict:
    """Linear histories of a combination of sources.

    Parameters
    ----------
    responses : Responses
    names : sequence of str
        Sources of the combination, each at its signed tolerance.
    scale : float
        Factor on every tolerance.
    n : int
        Number of leading instants returned.

    Returns
    -------
    dict of str to ndarray
        Output -> history, SI, with lat / lon as ground distance (m).
    """
    lin = responses.combine(list(names), float(scale))
    out = {o: np.asarray(lin[o], dtype=float)[:n] for o in VALIDATION_OUTPUTS}
    out["lat"] = np.asarray(lin["north"], dtype=float)[:n]
    out["lon"] = np.asarray(lin["east"], dtype=float)[:n]
    out["horizontal_position"] = np.hypot(out["lat"], out["lon"])
    return out


def run_case(
    case: Case,
    trajectory: Any,
    sensor_set: Any,
    responses: Any,
    ideal: Mapping[str, FloatArray],
    floors: Mapping[str, float],
    *,
    sim_options: Mapping[str, Any] | None = None,
    keep_histories: bool = False,
    baro: Any = None,
) -> tuple[list[CaseResult], dict[str, tuple[FloatArray, FloatArray]] | None]:
    """Run one case through the simulator and compare it with the linear responses.

    Parameters
    ----------
    case : Case
    trajectory : Trajectory
    sensor_set : SensorSet
    responses : linerr.propagate.Responses
        Of the same trajectory and sensor set.
    ideal : mapping
        :func:`nonlinear_outputs` of the ideal-sensor run.
    floors : mapping
        :func:`linerr.validate.metrics.noise_floors`.
    sim_options : mapping, optional
        Keyword arguments of :func:`linerr.nav.simulate` (algorithm, rates, vertical).
    keep_histories : bool
        Also return output -> (linear, nonlinear) histories.
    baro : linerr.baro.BaroErrors, optional
        The scenario's baro reference errors: the case's ``baro.*`` terms are switched on in
        the run (at the case's scale), the others off.

    Returns
    -------
    results : list of CaseResult
        One per :data:`VALIDATION_OUTPUTS` entry.
    histories : dict or None
    """
    from linerr.nav import simulate

    opts = dict(sim_options or {})
    scale = None if case.scale == 1.0 else float(case.scale)
    sensor_names = [n for n in case.names if not n.startswith("baro.")]
    baro_names = [n for n in case.names if n.startswith("baro.")]
    if baro_names:
        opts["baro"] = baro.subset(baro_names, case.scale)
    if sensor_names:
        res = simulate(trajectory, sensor_set, only=sensor_names, scale=scale, **opts)
    else:
        res = simulate(trajectory, None, **opts)
    nl = difference(nonlinear_outputs(res), ideal)
    n = len(res.time_s)
    lin = linear_outputs(responses, case.names, case.scale, n)
    duration = float(res.time_s[-1])
    results: list[CaseResult] = []
    for o in VALIDATION_OUTPUTS:
        c = compare(lin[o], nl[o], floors[o])
        bar = NRMS_BAR[OUTPUT_CLASS[o]] if case.bar_applies else None
        passed, agreement = c.verdict(bar)
        results.append(
            CaseResult(
                case=case,
                duration=duration,
                output=o,
                nrms=c.nrms,
                peak_diff=c.peak_diff,
                final_diff=c.final_diff,
                rms_nonlinear=c.rms_nonlinear,
                peak_nonlinear=c.peak_nonlinear,
                floor=c.floor,
                scored=c.scored,
                bar=bar,
                passed=passed,
                rms_diff=c.rms_diff,
                agreement=agreement,
            )
        )
    hist = {o: (lin[o], nl[o]) for o in VALIDATION_OUTPUTS} if keep_histories else None
    return results, hist
