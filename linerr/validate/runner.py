"""Run the whole validation of a scenario: cases, computational error, Monte Carlo, analytic cases
and the thesis comparison, into one :class:`ValidationResult`."""

from __future__ import annotations

import time as _time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from linerr.errors import LinerrError
from linerr.validate.analytic import AnalyticResult, run_analytic_cases
from linerr.validate.cases import (
    CaseResult,
    build_cases,
    deterministic_sources,
    nonlinear_outputs,
    run_case,
)
from linerr.validate.metrics import NRMS_BAR, OUTPUT_CLASS, VALIDATION_OUTPUTS, noise_floors
from linerr.validate.montecarlo import (
    MC_BAR_OUTPUTS,
    McOutput,
    compare_monte_carlo,
    compare_paired_monte_carlo,
    constant_draws,
)
from linerr.validate.structural import StructuralCase, run_structural_cases
from linerr.validate.thesis import ThesisClaim, thesis_claims

__all__ = ["MC_BAR_OUTPUTS", "ValidationResult", "run_validation"]

FloatArray = NDArray[np.float64]
Progress = Callable[[int, int, str], None]

GROUP_OVERLAY = ("gyro", "accel", "all")


@dataclass(frozen=True)
class MonteCarloSeed:
    """Chi-square comparisons of one seed: the plain one (``outputs``) and the paired one
    (``paired``: each run minus its constants' linear response against the other sources'
    covariance, :func:`linerr.validate.montecarlo.compare_paired_monte_carlo`; None without
    sensors)."""

    seed: int | None
    outputs: dict[str, McOutput]
    horizontal_rms_ratio: dict[str, float]
    seconds: float
    paired: dict[str, McOutput] | None = None


@dataclass(frozen=True)
class ValidationResult:
    """Everything the validation measured (SI; lat / lon as ground distance, m).

    Attributes
    ----------
    scenario : dict
        ``name``, ``source``, ``sha256``, ``sensor_set``, ``algorithm``.
    durations : tuple of float
        Profile lengths of the linear-versus-nonlinear cases, s.
    cases : list of CaseResult
    floors : dict of str to float
        Noise floors per output.
    computational_error : dict of float to dict
        Duration -> output -> peak ``abs(error)`` of the ideal-sensor run.
    overlays : dict
        (duration, case label) -> (time, output -> (linear, nonlinear)) for the groups.
    monte_carlo : list of MonteCarloSeed
    mc_n_runs : int
    mc_duration : float
    mc_confidence : float
    analytic : list of AnalyticResult
    thesis : list of ThesisClaim
    seconds : dict of str to float
        Wall time of each part.
    structure : list of StructuralCase
        Structural-mode error and the fraction each linear treatment explains (empty when
        skipped); reported, not held to a bar.
    """

    scenario: dict[str, Any]
    durations: tuple[float, ...]
    cases: list[CaseResult]
    floors: dict[str, float]
    computational_error: dict[float, dict[str, float]]
    overlays: dict[tuple[float, str], tuple[FloatArray, dict[str, tuple[FloatArray, FloatArray]]]]
    monte_carlo: list[MonteCarloSeed]
    mc_n_runs: int
    mc_duration: float
    mc_confidence: float
    analytic: list[AnalyticResult]
    thesis: list[ThesisClaim]
    seconds: dict[str, float] = field(default_factory=dict)
    structure: list[StructuralCase] = field(default_factory=list)

    # ------------------------------------------------------------------ summaries
    def failures(self) -> list[CaseResult]:
        """Scored cases held to the bar that exceed it."""
        return [c for c in self.cases if c.passed is False]

    def worst_nrms(self, *, kinds: Sequence[str] | None = None) -> dict[str, dict[str, Any]]:
        """The worst scored NRMS per output class.

        Parameters
        ----------
        kinds : sequence of str, optional
            Case kinds to include (default: the cases with a bar).

        Returns
        -------
        dict
            Output class -> the worst case: ``nrms``, ``case`` (label), ``output``, ``duration_s``
            and the ``bar``. Cases that pass within one pulse
            (:meth:`linerr.validate.metrics.Comparison.verdict`) are listed apart
            (:meth:`within_one_pulse`), not here.
        """
        out: dict[str, dict[str, Any]] = {}
        for c in self.cases:
            if not c.scored or c.agreement == "within one pulse":
                continue
            if kinds is None and c.bar is None:
                continue
            if kinds is not None and c.case.kind not in kinds:
                continue
            cls = OUTPUT_CLASS[c.output]
            if cls not in out or c.nrms > out[cls]["nrms"]:
                out[cls] = {
                    "nrms": c.nrms,
                    "case": c.case.label,
                    "output": c.output,
                    "duration_s": c.duration,
                    "bar": NRMS_BAR[cls],
                }
        return out

    def within_one_pulse(self) -> list[CaseResult]:
        """Scored cases above their NRMS bar whose RMS difference is within the noise floor."""
        return [c for c in self.cases if c.agreement == "within one pulse"]

    def mc_fraction(self, output: str, *, paired: bool = False) -> float:
        """Smallest fraction of instants inside the chi-square band, over the seeds.

        Parameters
        ----------
        output : str
        paired : bool
            The paired test's fraction (default the plain test's).

        Returns
        -------
        float
            NaN without Monte Carlo (or without a paired test).
        """
        tests = [s.paired if paired else s.outputs for s in self.monte_carlo]
        vals = [t[output].fraction_inside for t in tests if t is not None]
        return float(min(vals)) if vals else float("nan")

    def _mc_rule(self, paired: bool) -> bool | None:
        if not self.monte_carlo:
            return None
        tests = [s.paired if paired else s.outputs for s in self.monte_carlo]
        if any(t is None for t in tests):
            return None
        # paired: an output whose residual sigma stays below its noise floor (e.g. altitude once
        # the constants are removed, without baro terms) has nothing to test and passes
        return all(
            t[o].passed or (paired and t[o].n_tested == 0)
            for t in tests
            if t is not None
            for o in MC_BAR_OUTPUTS
        )

    @property
    def mc_plain_passed(self) -> bool | None:
        """The plain test (the verdict): on every seed every position / velocity output is
        inside the family's simultaneous band at every tested time
        (:mod:`linerr.validate.montecarlo`)."""
        return self._mc_rule(False)

    @property
    def mc_paired_passed(self) -> bool | None:
        """The paired test, same rule; None without one (reported, not yet the verdict: its
        residual also holds each run's second-order response to its constants, which the
        noise-only covariance it is compared with leaves out; on a short flight, where the noise
        is small, that part dominates: the 60-s fuzz scenario fails it on v_east)."""
        return self._mc_rule(True)

    @property
    def mc_passed(self) -> bool | None:
        """The Monte Carlo verdict: the plain test's (the paired test is reported beside it)."""
        return self.mc_plain_passed

    @property
    def passed(self) -> bool:
        """Cases, Monte Carlo and analytic cases all pass."""
        return (
            not self.failures()
            and self.mc_passed is not False
            and all(a.passed for a in self.analytic)
        )

    # ------------------------------------------------------------------ export
    def to_dict(self, units: str = "report") -> dict[str, Any]:
        """JSON-ready form.

        Parameters
        ----------
        units : {"report", "si"}
            ft, ft/s, nmi, deg (lat / lon as ground distance) or SI (rad, m/s, m; lat / lon as
            ground distance in m).

        Returns
        -------
        dict
            ``cases`` (list: ``case``, ``kind``, ``source``, ``scale``, ``duration_s``,
            ``output``, ``nrms``, ``peak_diff``, ``final_diff``, ``rms_nonlinear``, ``floor``,
            ``scored``, ``bar``, ``passed``); ``monte_carlo`` (``n_runs``, ``seeds``,
            ``duration_s``, ``confidence``, ``band``, ``fraction_inside`` (output -> smallest
            over the seeds), ``per_seed``, ``bar_fraction``, ``passed``);
            ``computational_error`` (output -> peak over the longest duration, ideal sensors)
            and ``computational_error_by_duration``; ``analytic``; ``thesis``; ``summary``;
            ``units``; ``scenario``; ``floors``; ``seconds``.
        """
        conv = _converter(units)
        unit_of = {o: conv(o, None)[1] for o in VALIDATION_OUTPUTS}
        cases = [
            {
                "case": c.case.label,
                "kind": c.case.kind,
                "source": c.case.source,
                "scale": c.case.scale,
                "duration_s": c.duration,
                "output": c.output,
                "nrms": _finite(c.nrms),
                "peak_diff": conv(c.output, c.peak_diff)[0],
                "final_diff": conv(c.output, c.final_diff)[0],
                "rms_nonlinear": conv(c.output, c.rms_nonlinear)[0],
                "floor": conv(c.output, c.floor)[0],
                "scored": c.scored,
                "bar": c.bar,
                "passed": c.passed,
                "rms_diff": conv(c.output, c.rms_diff)[0],
                "agreement": c.agreement,
            }
            for c in self.cases
        ]
        longest = max(self.computational_error) if self.computational_error else None
        comp = (
            {o: conv(o, v)[0] for o, v in self.computational_error[longest].items()}
            if longest is not None
            else {}
        )
        mc: dict[str, Any] = {"n_runs": self.mc_n_runs, "seeds": [], "per_seed": []}
        if self.monte_carlo:
            first = next(iter(self.monte_carlo[0].outputs.values()))
            mc.update(
                {
                    "seeds": [s.seed for s in self.monte_carlo],
                    "duration_s": self.mc_duration,
                    "confidence": self.mc_confidence,
                    "band": [first.band[0], first.band[1]],
                    "band_of": "linear sigma / sample sigma",
                    "fraction_inside": {
                        o: _finite(self.mc_fraction(o)) for o in self.monte_carlo[0].outputs
                    },
                    "bar_outputs": list(MC_BAR_OUTPUTS),
                    "passed": self.mc_passed,
                    "plain_passed": self.mc_plain_passed,
                    "paired_passed": self.mc_paired_passed,
                    "paired_fraction_inside": {
                        o: _finite(self.mc_fraction(o, paired=True))
                        for o in self.monte_carlo[0].outputs
                    },
                    "verdict_of": "plain test; the paired test (each run minus its constant "
                    "draws' linear response against the other sources' covariance) is reported",
                    "multiple_comparison_rule": "simultaneous band: on every seed, max |z| over "
                    "every tested time of the position and velocity outputs <= the family's "
                    f"{100 * self.mc_confidence:g} % multiplier-bootstrap critical value (z the "
                    "studentized log ratio of sample to linear variance; see "
                    "linerr.validate.montecarlo); the fraction inside the pointwise band is "
                    "reported",
                    "per_seed": [
                        {
                            "seed": s.seed,
                            "seconds": s.seconds,
                            "fraction_inside": {
                                o: _finite(v.fraction_inside) for o, v in s.outputs.items()
                            },
                            "max_statistic": {
                                o: _finite(v.max_statistic) for o, v in s.outputs.items()
                            },
                            "critical": {o: _finite(v.critical) for o, v in s.outputs.items()},
                            "outputs": {o: v.summary() for o, v in s.outputs.items()},
                            "paired": None
                            if s.paired is None
                            else {o: v.summary() for o, v in s.paired.items()},
                            "horizontal_position_rms_ratio": s.horizontal_rms_ratio,
                        }
                        for s in self.monte_carlo
                    ],
                }
            )
        worst = self.worst_nrms()
        worst10 = self.worst_nrms(kinds=("source_10x",))
        return {
            "units": unit_of,
            "unit_system": units,
            "scenario": self.scenario,
            "durations_s": list(self.durations),
            "floors": {o: conv(o, v)[0] for o, v in self.floors.items()},
            "cases": cases,
            "monte_carlo": mc,
            "computational_error": comp,
            "computational_error_by_duration": {
                f"{d:g}": {o: conv(o, v)[0] for o, v in e.items()}
                for d, e in self.computational_error.items()
            },
            "analytic": [a.to_dict() for a in self.analytic],
            "thesis": [c.to_dict() for c in self.thesis],
            "structure": [c.to_dict() for c in self.structure],
            "summary": {
                "passed": self.passed,
                "n_cases": len({(c.case.label, c.duration) for c in self.cases}),
                "n_scored": sum(c.scored for c in self.cases),
                "failures": [
                    {
                        "case": c.case.label,
                        "output": c.output,
                        "duration_s": c.duration,
                        "nrms": _finite(c.nrms),
                        "bar": c.bar,
                    }
                    for c in self.failures()
                ],
                "worst_nrms": worst,
                "worst_nrms_10x": worst10,
                "within_one_pulse": [
                    {
                        "case": c.case.label,
                        "output": c.output,
                        "duration_s": c.duration,
                        "nrms": _finite(c.nrms),
                        "rms_diff": conv(c.output, c.rms_diff)[0],
                        "floor": conv(c.output, c.floor)[0],
                    }
                    for c in self.within_one_pulse()
                ],
                "monte_carlo_passed": self.mc_passed,
                "analytic_passed": all(a.passed for a in self.analytic),
            },
            "seconds": self.seconds,
        }


def _finite(x: float) -> float | None:
    return float(x) if np.isfinite(x) else None


def _peak(values: Any) -> float:
    """Peak magnitude over the finite samples (Euler errors are NaN near pitch 90 deg)."""
    a = np.abs(np.asarray(values, dtype=float))
    a = a[np.isfinite(a)]
    return float(a.max()) if a.size else 0.0


def _converter(units: str) -> Callable[[str, Any], tuple[Any, str]]:
    if units not in ("report", "si"):
        raise LinerrError(f"units = {units!r} is not allowed; use 'report' or 'si'")
    from linerr.units import REPORT_UNITS, to_unit

    si = {"attitude": "rad", "velocity": "m/s", "position": "m"}

    def conv(output: str, value: Any) -> tuple[Any, str]:
        if units == "si":
            unit = si[OUTPUT_CLASS[output]]
            return (None if value is None else float(value)), unit
        unit = REPORT_UNITS[output]
        return (None if value is None else float(to_unit(float(value), unit))), unit

    return conv


def _load(scenario: Any) -> Any:
    """The scenario object (validation sits below scenario loading: it takes a loaded one)."""
    if all(hasattr(scenario, key) for key in ("analysis", "trajectory", "sensors", "limits")):
        return scenario
    raise LinerrError(
        f"scenario = {scenario!r}: give a loaded scenario, e.g. "
        "linerr.scenario.load_scenario('thesis'), or call Scenario.validate()"
    )


def run_validation(
    scenario: Any,
    *,
    n_runs: int = 1000,
    seeds: Sequence[int] = (1, 2, 3),
    durations: Sequence[float] | None = None,
    mc_duration: float | None = None,
    confidence: float = 0.99,
    include_10x: bool = True,
    analytic: bool = True,
    thesis: bool | None = None,
    workers: int = 2,
    scheduler: str | None = None,
    structure: bool = True,
    progress: Progress | None = None,
    trajectory: Any = None,
    budget: Any = None,
) -> ValidationResult:
    """Validate the linear model of a scenario against the nonlinear simulator.

    Parameters
    ----------
    scenario : linerr.scenario.Scenario
        A loaded scenario (:func:`linerr.scenario.load_scenario`, or call
        :meth:`linerr.scenario.Scenario.validate`).
    n_runs : int
        Monte Carlo runs per seed (0 skips the Monte Carlo; otherwise >= 2).
    seeds : sequence of int
        Root seeds of the Monte Carlo (one Monte Carlo per seed).
    durations : sequence of float, optional
        Profile lengths (s) of the linear-versus-nonlinear cases; default the scenario's own.
    mc_duration : float, optional
        Profile length of the Monte Carlo, s; default the first duration.
    confidence : float
        Pointwise confidence of the chi-square band.
    include_10x : bool
        Run the 10 x tolerance cases.
    analytic : bool
        Run the analytic cases.
    thesis : bool, optional
        Evaluate the thesis's claims (30 and 84 min); default when the scenario is named
        ``thesis``.
    workers : int
        Processes of the Monte Carlo.
    scheduler : str, optional
        Run the Monte Carlo through :func:`linerr.scaleout.monte_carlo` on this backend
        (``"processes"``, ``"inprocess"``, ``"local"`` for a Dask LocalCluster, or
        ``"tcp://HOST:PORT"``); default the simulator's own process pool. The statistics are the
        same either way (per-run seeds do not depend on the backend).
    structure : bool
        Run the structural-mode case (both sensing models at the scenario's instrument station,
        on the first duration): how much of the nonlinear structural-mode error the linear
        first-order and rectification treatments explain (reported, not scored).
    progress : callable, optional
        ``progress(done, total, label)`` after every step. The library never prints.
    trajectory, budget : optional
        The scenario's own trajectory and linear budget at its flight length, already made
        (the report's): used for that duration instead of being made again.

    Returns
    -------
    ValidationResult

    Raises
    ------
    LinerrError
        Bad ``n_runs``, ``durations`` or scenario.
    """
    from linerr.nav import monte_carlo, simulate
    from linerr.propagate import error_budget
    from linerr.vertical import VerticalChannel

    if isinstance(n_runs, bool) or not isinstance(n_runs, int) or n_runs < 0 or n_runs == 1:
        raise LinerrError(f"n_runs = {n_runs!r} is not allowed; use 0 (no Monte Carlo) or >= 2")
    sc = _load(scenario)
    a = sc.analysis
    earth = sc.earth()
    ss = sc.sensors()
    gravity = sc.gravity()  # random: in the covariance and the Monte Carlo, not the NRMS cases
    baro = sc.baro()
    vertical = VerticalChannel.from_time_constant(
        a.vertical_time_constant, float(earth.schuler_frequency(0.0, 0.0))
    )
    sim_opts: dict[str, Any] = {
        "algorithm": a.algorithm,
        "output_rate": a.output_rate,
        "vertical": vertical,
    }
    if a.algorithm != "exact":
        sim_opts["nav_rate"] = a.nav_rate
    align = getattr(sc, "alignment", None)
    align = None if align is None or align.mode == "truth" else align
    if align is not None:
        sim_opts["alignment"] = align
    durs: list[float | None] = list(durations) if durations else [a.duration]
    for d in durs:
        if d is not None and not (np.isfinite(d) and d > 0):
            raise LinerrError(f"durations: {d!r} s is not allowed; give positive lengths in s")
    use_thesis = (sc.name == "thesis") if thesis is None else bool(thesis)
    cases = build_cases(ss, include_10x=include_10x, baro=baro)
    n_mc = len(seeds) if n_runs else 0
    total = len(durs) * (2 + len(cases)) + n_mc + int(analytic) + int(use_thesis) + int(structure)
    done = 0

    def step(label: str) -> None:
        nonlocal done
        done += 1
        if progress is not None:
            progress(done, total, label)

    floors = noise_floors(ss, earth)
    seconds: dict[str, float] = {}
    results: list[CaseResult] = []
    comp: dict[float, dict[str, float]] = {}
    overlays: dict[tuple[float, str], Any] = {}
    trajs: dict[float, Any] = {}
    budgets: dict[float, Any] = {}
    for d in durs:
        t0 = _time.perf_counter()
        reuse = trajectory is not None and budget is not None and d == a.duration
        tr = trajectory if reuse else sc.trajectory(duration=d)
        dur = float(tr.time[-1])
        bud = (
            budget
            if reuse
            else error_budget(
                tr,
                ss,
                output_rate=a.output_rate,
                vertical=vertical,
                alignment=align,
                gravity=gravity,
                baro=baro,
            )
        )
        trajs[dur], budgets[dur] = tr, bud
        step(f"linear model, {dur:g} s")
        ideal_res = simulate(tr, None, **sim_opts)
        ideal = nonlinear_outputs(ideal_res)
        comp[dur] = {o: _peak(ideal[o]) for o in VALIDATION_OUTPUTS}
        step(f"ideal-sensor run, {dur:g} s")
        for case in cases:
            keep = case.kind == "group" and case.source in GROUP_OVERLAY
            res, hist = run_case(
                case,
                tr,
                ss,
                bud.responses,
                ideal,
                floors,
                sim_options=sim_opts,
                keep_histories=keep,
                baro=baro,
            )
            results.extend(res)
            if hist is not None:
                overlays[(dur, case.label)] = (np.asarray(ideal_res.time_s), hist)
            step(f"{case.label}, {dur:g} s")
        seconds[f"cases_{dur:g}s"] = _time.perf_counter() - t0

    mc_seeds: list[MonteCarloSeed] = []
    mc_dur = 0.0
    if n_runs:
        t0 = _time.perf_counter()
        first = next(iter(trajs))
        if mc_duration is None or abs(mc_duration - first) < 1e-9:
            tr_mc, bud_mc = trajs[first], budgets[first]
        else:
            tr_mc = sc.trajectory(duration=mc_duration)
            bud_mc = error_budget(
                tr_mc,
                ss,
                output_rate=a.output_rate,
                vertical=vertical,
                alignment=align,
                gravity=gravity,
                baro=baro,
            )
        mc_dur = float(tr_mc.time[-1])
        for seed in seeds:
            t1 = _time.perf_counter()
            if scheduler is None:
                mc = monte_carlo(
                    tr_mc,
                    ss,
                    n_runs,
                    seed=seed,
                    workers=workers,
                    gravity=gravity,
                    baro=baro,
                    **sim_opts,
                )
            else:
                from linerr.scaleout import monte_carlo as chunked_monte_carlo

                mc = chunked_monte_carlo(
                    tr_mc,
                    ss,
                    n_runs,
                    seed=seed,
                    scheduler=scheduler,
                    workers=workers,
                    keep_histories=True,
                    gravity=gravity,
                    baro=baro,
                    **sim_opts,
                ).as_nav_result()
            outs, hp = compare_monte_carlo(mc, bud_mc.covariance, floors, confidence=confidence)
            paired = None
            if ss is not None and seed is not None:
                r = bud_mc.responses
                # the sensor constants (replayable from each run's generator; other constant
                # sources, e.g. a given alignment's initial errors, stay in the covariance)
                sensor_names = {str(x.name) for x in ss.sources}
                if baro is not None:
                    sensor_names |= {"baro.bias.alt", "baro.scale_factor.alt"}
                const = [
                    n
                    for n in r.names
                    if r.sources.kinds[r.sources.index(n)] == "constant" and n in sensor_names
                ]
                W = constant_draws(ss, const, seed, n_runs, alignment=align, baro=baro)
                paired = compare_paired_monte_carlo(
                    mc, r, bud_mc.covariance, W, const, floors, confidence=confidence
                )
            mc_seeds.append(MonteCarloSeed(seed, outs, hp, _time.perf_counter() - t1, paired))
            step(f"Monte Carlo seed {seed}")
        seconds["monte_carlo"] = _time.perf_counter() - t0

    an: list[AnalyticResult] = []
    if analytic:
        t0 = _time.perf_counter()
        an = run_analytic_cases(
            n_runs=max(n_runs, 200) if n_runs else 200,
            seed=seeds[0] if seeds else 1,
            workers=workers,
        )
        seconds["analytic"] = _time.perf_counter() - t0
        step("analytic cases")

    struct: list[StructuralCase] = []
    if structure:
        t0 = _time.perf_counter()
        first = next(iter(trajs))
        struct = run_structural_cases(trajs[first], sc.structure(), floors, vertical=vertical)
        seconds["structure"] = _time.perf_counter() - t0
        step("structural modes")

    claims: list[ThesisClaim] = []
    if use_thesis:
        t0 = _time.perf_counter()

        def budget_for(d: float) -> tuple[Any, Any]:
            for k in budgets:
                if abs(k - d) < 1e-6:
                    return trajs[k], budgets[k]
            tr = sc.trajectory(duration=d)
            return tr, error_budget(
                tr,
                ss,
                output_rate=a.output_rate,
                vertical=vertical,
                alignment=align,
                gravity=gravity,
                baro=baro,
            )

        tr30, b30 = budget_for(1800.0)
        _, b84 = budget_for(5040.0)
        limits = _spec_limits(sc)
        claims = thesis_claims(b30, b84, tr30, limits, struct if structure else None)
        seconds["thesis"] = _time.perf_counter() - t0
        step("thesis comparison")

    return ValidationResult(
        scenario={
            "name": sc.name,
            "source": sc.source,
            "sha256": sc.sha256,
            "sensor_set": getattr(ss, "name", ""),
            "algorithm": a.algorithm,
            "alignment": (align.to_dict() if align is not None else {"mode": "truth"}),
            "n_deterministic_sources": len(deterministic_sources(ss)),
        },
        durations=tuple(trajs),
        cases=results,
        floors=floors,
        computational_error=comp,
        overlays=overlays,
        monte_carlo=mc_seeds,
        mc_n_runs=int(n_runs),
        mc_duration=mc_dur,
        mc_confidence=float(confidence),
        analytic=an,
        thesis=claims,
        seconds=seconds,
        structure=struct,
    )


def _spec_limits(sc: Any) -> dict[str, float]:
    """Velocity and position-rate limits of the scenario (the thesis's defaults otherwise)."""
    out: dict[str, float] = {}
    for lim in getattr(sc, "limits", ()):
        if lim.output in ("v_north", "v_east") and lim.max is not None:
            out["velocity"] = min(out.get("velocity", np.inf), float(lim.max))
        if lim.output == "horizontal_position" and lim.rate is not None:
            out["position_rate"] = float(lim.rate)
            out["position_floor"] = float(lim.floor)
    return out
