"""Bridges between the allocator and the rest of linerr.

:func:`response_table_from_budget` turns the linear model's :class:`~linerr.propagate.ErrorBudget`
into the allocator's neutral :class:`~linerr.allocate.ResponseTable`; :func:`nonlinear_verifier`
builds the callable :meth:`AllocationProblem.verify` uses to re-check a chosen tolerance set in the
nonlinear simulator, with the signs that make the tightest linear constraint worst.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from linerr.allocate.table import HORIZONTAL_COMPONENTS, ResponseTable
from linerr.errors import LinerrError

__all__ = [
    "Mission",
    "ScenarioAllocation",
    "allocate_missions",
    "allocate_scenario",
    "build_problem",
    "monte_carlo_runs_needed",
    "monte_carlo_statistics",
    "monte_carlo_verifier",
    "nonlinear_verifier",
    "response_table_from_budget",
    "usable_limits",
    "worst_case_signs",
]

Array = NDArray[np.float64]

#: Outputs of the table built from a budget (lat / lon errors as ground distance, m).
BUDGET_OUTPUTS: tuple[str, ...] = ("v_north", "v_east", *HORIZONTAL_COMPONENTS)
_LINEAR_ROWS = ("v_north", "v_east", "north", "east")


def response_table_from_budget(budget: Any, sensor_set: Any) -> ResponseTable:
    """Adapt an :class:`~linerr.propagate.ErrorBudget` into a :class:`ResponseTable`.

    Parameters
    ----------
    budget : linerr.propagate.ErrorBudget
        Linear responses and covariance along a trajectory.
    sensor_set : linerr.sensors.SensorSet
        The set the budget was made for (display units of the tolerances).

    Returns
    -------
    ResponseTable
        Outputs ``v_north``, ``v_east`` (m/s) and ``pos_north``, ``pos_east`` (ground distance,
        m); sources: the deterministic terms with a nonzero tolerance, per-unit responses in SI;
        noise sources: every white-noise (random walk), Gauss-Markov (bias instability) and
        quantization term with a nonzero tolerance, as decidable noise groups (their output
        variances and north-east covariance per unit squared density, one sigma or pulse
        weight: a variance scales with its square, :mod:`linerr.propagate.covariance`). The
        gravity disturbance is the environment, not a choice: its variance is a fixed part of
        the noise variance, as are the one-sigma initial errors of a ``given`` alignment
        (``init.*`` sources). A ``stationary`` alignment needs nothing here: its part is in
        every sensor source's response and noise variance already.
    """
    from linerr.errormodel.layout import LINEAR_OUTPUTS

    r = budget.responses
    cov = budget.covariance
    rows = [LINEAR_OUTPUTS.index(o) for o in _LINEAR_ROWS]
    cols: list[int] = []
    names: list[str] = []
    nominal: list[float] = []
    signs: list[float] = []
    units: list[str] = []
    for c, name in enumerate(r.names):
        i = r.sources.index(name)
        tol = float(r.sources.tolerance[i])
        # initial conditions are not bought; the baro reference's terms act on the vertical
        # channel only (docs/allocation.md): neither is a decision variable
        if r.sources.kinds[i] == "init" or r.sources.sensors[i] == "baro" or tol <= 0.0:
            continue
        cols.append(c)
        names.append(name)
        nominal.append(tol)
        signs.append(1.0 if r.sources.sign[i] >= 0 else -1.0)
        units.append(sensor_set.source(name).sheet_unit if name in sensor_set else "")
    unit_response = np.ascontiguousarray(r.linear[:, rows, :][:, :, cols])
    n_t = len(r.time)
    fixed_var = np.zeros((n_t, len(rows)))
    fixed_cross = np.zeros(n_t)
    for c, name in enumerate(r.names):  # a given alignment's one-sigma initial errors: a fixed,
        i = r.sources.index(name)  # zero-mean variance (not decided; like a noise term)
        tol = float(r.sources.tolerance[i])
        if r.sources.kinds[i] == "init" and tol > 0.0:
            y = r.linear[:, rows, c] * tol
            fixed_var += y**2
            fixed_cross += y[:, 2] * y[:, 3]
    noise_names: list[str] = []
    noise_nominal: list[float] = []
    noise_units: list[str] = []
    unit_var: list[Array] = []
    unit_cross: list[Array] = []
    for k, i in enumerate(cov.noise_index):
        name = cov.names[i]
        tol = float(r.sources.tolerance[r.sources.index(name)])
        var = np.asarray(cov.noise_variance[k][:, rows])
        environment = r.sources.sensors[r.sources.index(name)] == "gravity"
        # a source switched off contributes nothing, and the gravity field is not bought: both
        # stay out of the decision variables (the field's variance is a fixed part of the limit)
        if tol <= 0.0 or environment:
            fixed_var += var
            fixed_cross += np.asarray(cov.noise_cross[k])
            continue
        noise_names.append(name)
        noise_nominal.append(tol)
        noise_units.append(sensor_set.source(name).sheet_unit if name in sensor_set else "")
        unit_var.append(var / tol**2)
        unit_cross.append(np.asarray(cov.noise_cross[k]) / tol**2)
    n_n = len(noise_names)
    return ResponseTable(
        time=np.asarray(r.time),
        outputs=BUDGET_OUTPUTS,
        sources=tuple(names),
        unit_response=unit_response,
        nominal=np.array(nominal),
        units=tuple(units),
        signs=np.array(signs),
        noise_variance=fixed_var,
        noise_sources=tuple(noise_names),
        noise_unit_variance=np.stack(unit_var, axis=-1) if n_n else None,
        noise_nominal=np.array(noise_nominal) if n_n else None,
        noise_units=tuple(noise_units),
        noise_cross=fixed_cross,
        noise_unit_cross=np.stack(unit_cross, axis=-1) if n_n else None,
    )


def worst_case_signs(
    table: ResponseTable, tolerances: Mapping[str, float], output: str, time: float
) -> dict[str, float]:
    """Signs of the constant sources that make one output's error largest at one time.

    For a scalar output the worst signs are ``sign(response_j)``; for the horizontal position
    they are the vertex of the zonotope ``sum_j s_j r_j t_j`` farthest from the origin (exact,
    :func:`linerr.allocate.evaluate.worst_signs`).

    Parameters
    ----------
    table : ResponseTable
    tolerances : mapping
        Source name -> tolerance, SI.
    output : str
        A table output, or ``"horizontal_position"``.
    time : float
        Elapsed time, s (the nearest table instant is used).

    Returns
    -------
    dict
        Source name -> +1.0 or -1.0.
    """
    from linerr.allocate.evaluate import worst_signs

    k = int(np.argmin(np.abs(table.time - time)))
    tol = np.array([tolerances[n] for n in table.sources])
    if output in ("horizontal_position", "cep"):
        s = worst_signs(table, tol, k)
    else:
        r = table.unit_response[k, table.outputs.index(output)]
        s = np.where(r >= 0.0, 1.0, -1.0)
    return {n: float(v) for n, v in zip(table.sources, s, strict=True)}


def nonlinear_verifier(
    trajectory: Any,
    sensor_set: Any,
    signs: Mapping[str, float],
    **simulate_options: Any,
) -> Callable[[Mapping[str, float]], dict[str, Array]]:
    """Build ``nonlinear(tolerances)`` for :meth:`AllocationProblem.verify`.

    The returned callable runs the nonlinear simulator once with every listed source at
    ``signs[name] * tolerance`` (noise terms off: the deterministic form of the limits) and
    returns its navigation errors, computational error included: the spec must hold for what
    the navigator actually outputs.

    Parameters
    ----------
    trajectory : linerr.profile.Trajectory
    sensor_set : linerr.sensors.SensorSet
    signs : mapping
        Source name -> +1 / -1 (for example :func:`worst_case_signs` at the binding limit).
    **simulate_options
        Passed to :func:`linerr.nav.simulate` (algorithm, output_rate, vertical, nav_rate).

    Returns
    -------
    callable
        ``tolerances -> {"time", "v_north", "v_east", "pos_north", "pos_east"}``, SI.
    """
    from linerr.nav import simulate
    from linerr.sensors import Draw

    # the deterministic form has no random terms: the gravity disturbance (a random field) is
    # left to the Monte Carlo check, like the noise terms
    simulate_options = {k: v for k, v in simulate_options.items() if k != "gravity"}

    def run(tolerances: Mapping[str, float]) -> dict[str, Array]:
        # a lag's time constant has no sign: it stays positive whatever the worst-case signs say
        values = {
            n: (1.0 if sensor_set.source(n).kind == "lag" else signs.get(n, 1.0)) * float(t)
            for n, t in tolerances.items()
        }
        draw = Draw(set_name=sensor_set.name, values=values, mode="explicit")
        result = simulate(trajectory, sensor_set, draw, **simulate_options)
        out: dict[str, Array] = {"time": np.asarray(result.time_s)}
        for name in ("v_north", "v_east"):
            out[name] = np.asarray(result.errors[name])
        # lat / lon errors (rad) as ground distance, m, as the linear table has them
        earth = trajectory.earth
        lat = np.interp(result.time_s, trajectory.time, trajectory.lat)
        alt = np.interp(result.time_s, trajectory.time, trajectory.alt)
        r_n, r_e = earth.radii(lat)
        out["pos_north"] = np.asarray(result.errors["lat"]) * (r_n + alt)
        out["pos_east"] = np.asarray(result.errors["lon"]) * (r_e + alt) * np.cos(lat)
        return out

    return run


def monte_carlo_statistics(
    mc: Any, trajectory: Any, *, position_probability: float, velocity_probability: float
) -> dict[str, Array]:
    """The statistics the statistical limits bound, from a Monte Carlo's histories: ``z(p) x``
    the sample sigma of each velocity axis, and the radius holding probability ``p`` of the
    Gaussian with the sample 2x2 horizontal covariance (``cep`` for 0.5); SI. What
    :func:`monte_carlo_verifier`'s callable returns, for a batch already run.

    Parameters
    ----------
    mc : linerr.nav.MonteCarloResult
    trajectory : linerr.profile.Trajectory
        The batch's trajectory (latitude and altitude for the ground distances).
    position_probability, velocity_probability : float

    Returns
    -------
    dict
        ``{"time", "statistic", "v_north", "v_east", "horizontal_position", "cep"}``.
    """
    from linerr.allocate.probability import axis_factor, radial_factor
    from linerr.propagate.cep import cep

    def radius(pnn: Array, pee: Array, pne: Array, p: float) -> Array:
        mid = 0.5 * (pnn + pee)
        rad = np.sqrt(0.25 * (pnn - pee) ** 2 + pne**2)
        if p == 0.5:
            return np.asarray(cep(mid + rad, np.maximum(mid - rad, 0.0)))
        from linerr.allocate.probability import radial_probability

        hi = radial_factor(p) * np.sqrt(np.maximum(pnn + pee, 1e-300))
        lo = np.zeros_like(hi)
        for _ in range(45):
            m = 0.5 * (lo + hi)
            below = radial_probability(m, pnn, pee, pne) < p
            lo, hi = np.where(below, m, lo), np.where(below, hi, m)
        return hi

    n_runs = int(np.asarray(mc.histories["lat"]).shape[0])
    t = np.asarray(mc.time_s)
    lat = np.interp(t, trajectory.time, trajectory.lat)
    alt = np.interp(t, trajectory.time, trajectory.alt)
    r_n, r_e = trajectory.earth.radii(lat)
    north = np.asarray(mc.histories["lat"]) * (r_n + alt)
    east = np.asarray(mc.histories["lon"]) * (r_e + alt) * np.cos(lat)
    north = north - north.mean(axis=0)
    east = east - east.mean(axis=0)
    d = n_runs - 1
    pnn, pee = (north**2).sum(axis=0) / d, (east**2).sum(axis=0) / d
    pne = (north * east).sum(axis=0) / d
    z = axis_factor(velocity_probability)
    return {
        "time": t,
        "statistic": np.ones(1),
        "v_north": z * np.asarray(mc.std["v_north"]),
        "v_east": z * np.asarray(mc.std["v_east"]),
        "horizontal_position": radius(pnn, pee, pne, position_probability),
        "cep": radius(pnn, pee, pne, 0.5),
    }


def monte_carlo_verifier(
    trajectory: Any,
    sensor_set: Any,
    *,
    position_probability: float,
    velocity_probability: float,
    sigma_multiple: Mapping[str, float],
    n_runs: int,
    seed: int,
    progress: Callable[[int, int], None] | None = None,
    **simulate_options: Any,
) -> Callable[[Mapping[str, float]], dict[str, Array]]:
    """Build ``nonlinear(tolerances)`` for the statistical form: a seeded Monte Carlo batch.

    Every constant source is drawn as a zero-mean normal with sigma = its chosen tolerance over
    its declared sigma multiple; noise terms run at their chosen densities (scaled with the
    ratio of their group). The callable returns, per output, the statistic the limit bounds:
    ``z(p) x`` the sample sigma of each velocity axis, and the radius holding probability ``p``
    of the Gaussian with the sample 2x2 horizontal covariance (``cep`` for 0.5).

    Parameters
    ----------
    trajectory, sensor_set
        As for :func:`nonlinear_verifier`.
    position_probability, velocity_probability : float
        The statistical readings of the limits.
    sigma_multiple : mapping
        Constant source -> how many sigma its tolerance is.
    n_runs : int
        Monte Carlo runs.
    seed : int
        Root seed.
    progress : callable, optional
        ``progress(done, total)``.
    **simulate_options
        Passed to :func:`linerr.nav.monte_carlo`.

    Returns
    -------
    callable
        ``tolerances -> {"time", "statistic", "v_north", "v_east", "horizontal_position",
        "cep"}``, SI.
    """
    from linerr.nav import monte_carlo

    def run(tolerances: Mapping[str, float]) -> dict[str, Array]:
        scale = {}
        for name, tol in tolerances.items():
            nominal = sensor_set.source(name).tolerance
            k = float(sigma_multiple.get(name, 1.0))
            scale[name] = float(tol) / nominal / k if nominal > 0.0 else 1.0
        mc = monte_carlo(
            trajectory,
            sensor_set,
            n_runs,
            seed=seed,
            scale=scale,
            progress=progress,
            **simulate_options,
        )
        return monte_carlo_statistics(
            mc,
            trajectory,
            position_probability=position_probability,
            velocity_probability=velocity_probability,
        )

    return run


MC_CONFIDENCE_Z = 2.5758293035489004
"""Two-sided 99 % normal quantile of the Monte Carlo sizing."""


def monte_carlo_runs_needed(margin: float) -> int | None:
    """Runs whose 99 % relative half-width of a sample sigma, ``z / sqrt(2 N)``, is below
    `margin` (None when the margin is not positive: no Monte Carlo can resolve it)."""
    if not margin > 0.0:
        return None
    return math.ceil(0.5 * (MC_CONFIDENCE_Z / margin) ** 2)


@dataclass(frozen=True)
class ScenarioAllocation:
    """An allocation on a scenario, with its verification.

    Attributes
    ----------
    table : ResponseTable
        The linear responses the problem was built from.
    problem : AllocationProblem
        The built problem (re-solve with :meth:`AllocationProblem.solve` for new limits; it
        carries the design margin).
    result : AllocationResult
    verification : Verification or None
        Linear re-evaluation, fragility and nonlinear check (None for an infeasible spec).
    nonlinear_check : str
        What the nonlinear check was (deterministic run with which signs, or Monte Carlo).
    design_margin : float
        Fraction by which the limits were tightened for the solve; margins are against the
        scenario's own limits.
    sampling_tolerance : float
        For a Monte Carlo check, the 99 % relative half-width of a sample sigma of that many
        runs (0 for a deterministic check): a nonlinear margin above ``-sampling_tolerance`` is
        consistent with the spec being met.
    monte_carlo : dict
        Sizing of the Monte Carlo: runs needed to resolve the linear margin, runs made, whether
        they resolve it.
    """

    table: ResponseTable
    problem: Any
    result: Any
    verification: Any
    nonlinear_check: str
    design_margin: float = 0.0
    sampling_tolerance: float = 0.0
    monte_carlo: dict[str, Any] | None = None

    @property
    def confirmed(self) -> bool | None:
        """Whether the nonlinear check confirms the spec (None when it was not run)."""
        if self.verification is None or self.verification.nonlinear_margin is None:
            return None
        return bool(self.verification.nonlinear_margin >= -self.sampling_tolerance)

    def to_dict(self) -> dict[str, Any]:
        """``linerr allocate`` JSON: the result's keys, plus the verification's."""
        out = self.result.to_dict()
        out["design_margin"] = self.design_margin
        if self.verification is not None:
            out["verified"] = {
                **self.verification.to_dict(),
                "nonlinear_check": self.nonlinear_check,
                "sampling_tolerance": self.sampling_tolerance,
                "confirmed": self.confirmed,
                "monte_carlo": self.monte_carlo,
            }
        return out


def build_problem(
    table: ResponseTable,
    sensor_set: Any,
    limits: Sequence[Any],
    options: Any,
    *,
    method: str | None = None,
    noise_sigma: float | None = None,
    design_margin: float | None = None,
    missions: Sequence[tuple[ResponseTable, Sequence[Any]]] = (),
    mission_labels: Sequence[str] | None = None,
) -> Any:
    """An :class:`AllocationProblem` from a table and a scenario's :class:`AllocationOptions`."""
    from linerr.allocate.grades import fit_catalogue_cost
    from linerr.allocate.problem import AllocationProblem, default_groups

    floors, ceilings = options.bounds(sensor_set)
    cost = options.cost
    if getattr(options, "cost_kind", "power") == "catalogue":
        groups = options.decide if options.decide is not None else default_groups(table)
        cost = fit_catalogue_cost(table, groups, base=options.cost)
    return AllocationProblem(
        table,
        limits,
        decide=options.decide,
        method=options.method if method is None else method,
        noise_sigma=options.noise_sigma if noise_sigma is None else noise_sigma,
        position_probability=options.position_probability,
        velocity_probability=options.velocity_probability,
        tolerance_sigma=dict(options.tolerance_sigma) or None,
        directions=options.directions,
        design_margin=options.design_margin if design_margin is None else design_margin,
        cost=cost,
        floors=floors or None,
        ceilings=ceilings or None,
        floor_ratio=options.floor_ratio,
        ceiling_ratio=options.ceiling_ratio,
        missions=missions,
        mission_labels=mission_labels,
    )


USABLE_OUTPUTS = ("v_north", "v_east", "horizontal_position", "cep")


def usable_limits(limits: Sequence[Any]) -> list[Any]:
    """The limits the allocator can use (velocity, horizontal position, CEP)."""
    usable = [lim for lim in limits if lim.output in USABLE_OUTPUTS]
    if not usable:
        raise LinerrError(
            "allocation needs at least one v_north, v_east, horizontal_position or cep limit; "
            "the scenario has none"
        )
    return usable


def allocate_scenario(
    trajectory: Any,
    sensor_set: Any,
    budget: Any,
    limits: Sequence[Any],
    *,
    options: Any = None,
    method: str | None = None,
    noise_sigma: float | None = None,
    nonlinear: bool = True,
    monte_carlo_runs: int | str | None = None,
    max_monte_carlo_runs: int = 4000,
    seed: int = 1979,
    design_margin: float | None = None,
    progress: Callable[[int, int], None] | None = None,
    **simulate_options: Any,
) -> ScenarioAllocation:
    """Allocate tolerances for a scenario and verify them.

    Parameters
    ----------
    trajectory : linerr.profile.Trajectory
    sensor_set : linerr.sensors.SensorSet
    budget : linerr.propagate.ErrorBudget
        The linear budget of ``sensor_set`` along ``trajectory``.
    limits : sequence of linerr.limits.Limit
        The spec; velocity, horizontal-position and CEP limits are used.
    options : AllocationOptions, optional
        The scenario's ``[allocation]`` table (:func:`linerr.allocate.scenario_options`); the
        keyword arguments below override its fields when given.
    method : {"statistical", "worst_case", "signed"}
        See :data:`linerr.allocate.METHODS`.
    noise_sigma : float
        k of the k-sigma noise allowance of the deterministic methods.
    nonlinear : bool
        Check the answer in the nonlinear simulator: ``worst_case``: one run at the exact worst
        sign pattern of the tightest limit; ``signed``: one run with the set's signs;
        ``statistical``: a Monte Carlo when ``monte_carlo_runs`` asks for one.
    monte_carlo_runs : int, "auto" or None
        Statistical check: a number of runs, ``"auto"`` (sized so the 99 % half-width of a
        sample sigma resolves the linear margin, at most ``max_monte_carlo_runs``) or None (no
        Monte Carlo; the runs it would need are reported).
    max_monte_carlo_runs : int
        Cap of ``"auto"``.
    seed : int
        Monte Carlo seed.
    design_margin : float
        The limits are tightened by this fraction for the solve (default the options', 2 %:
        the validated linear-versus-nonlinear agreement is <= 1 % NRMS and the thesis
        algorithm's computational error about 0.3 % of the 30-min position limit). Margins are
        reported against the scenario's own limits.
    progress : callable, optional
        ``progress(done, total)`` of the Monte Carlo check.
    **simulate_options
        Passed to the simulator (algorithm, output_rate, vertical, nav_rate).

    Returns
    -------
    ScenarioAllocation
    """
    from linerr.allocate.options import AllocationOptions

    opts = AllocationOptions() if options is None else options
    usable = usable_limits(limits)
    table = response_table_from_budget(budget, sensor_set)
    problem = build_problem(
        table,
        sensor_set,
        usable,
        opts,
        method=method,
        noise_sigma=noise_sigma,
        design_margin=design_margin,
    )
    margin = problem.design_margin
    deterministic = problem.method != "statistical"
    # a deterministic method verifies once, with its nonlinear run, below
    result = problem.solve(verify=not (nonlinear and deterministic))
    if not result.feasible:
        return ScenarioAllocation(table, problem, result, None, "none (infeasible spec)", margin)
    ver = result.verified
    needed = monte_carlo_runs_needed(ver.linear_margin) if ver is not None else None
    mc: dict[str, Any] = {"runs_needed": needed, "confidence": 0.99, "runs": 0}
    if not nonlinear:
        return ScenarioAllocation(table, problem, result, ver, "not run", margin, 0.0, mc)
    tolerances = {n: t.value for n, t in result.tolerances.items()}
    sampling = 0.0
    if problem.method == "statistical":
        if monte_carlo_runs is None:
            mc["why"] = (
                "no Monte Carlo asked for (--runs N or auto); a probability cannot be checked by "
                "one deterministic run"
            )
            return ScenarioAllocation(
                table,
                problem,
                result,
                ver,
                "not run (statistical: needs a Monte Carlo)",
                margin,
                0.0,
                mc,
            )
        if monte_carlo_runs == "auto":
            n_runs = max_monte_carlo_runs if needed is None else min(needed, max_monte_carlo_runs)
        else:
            n_runs = int(monte_carlo_runs)
        n_runs = max(n_runs, 2)
        sampling = MC_CONFIDENCE_Z / math.sqrt(2.0 * n_runs)
        mc.update(
            runs=n_runs,
            half_width=sampling,
            resolves=bool(needed is not None and n_runs >= needed),
        )
        if not mc["resolves"]:
            mc["why"] = (
                f"{n_runs} runs resolve a margin of {sampling:.3g} (99 %); the linear margin is "
                f"{ver.linear_margin:.3g}, which needs "
                + (f"{needed} runs" if needed is not None else "a positive margin")
            )
        ksig = {n: float(k) for n, k in zip(table.sources, problem.sigma_multiple, strict=True)}
        check = f"{n_runs}-run Monte Carlo, seed {seed}, the limits' statistics"
        run = monte_carlo_verifier(
            trajectory,
            sensor_set,
            position_probability=problem.position_probability,
            velocity_probability=problem.velocity_probability,
            sigma_multiple=ksig,
            n_runs=n_runs,
            seed=seed,
            progress=progress,
            **simulate_options,
        )
    elif problem.method == "signed":
        assert table.signs is not None
        signs = {n: float(s) for n, s in zip(table.sources, table.signs, strict=True)}
        check = "one deterministic run, every term at its tolerance with the set's signs"
        run = nonlinear_verifier(trajectory, sensor_set, signs, **simulate_options)
    else:
        worst = ver.linear_worst if ver is not None else None
        output = "horizontal_position" if worst is None else worst.output
        time = float(table.time[-1]) if worst is None else worst.time
        signs = worst_case_signs(table, tolerances, output, time)
        check = f"one deterministic run at the exact worst sign pattern of {output} at {time:g} s"
        run = nonlinear_verifier(trajectory, sensor_set, signs, **simulate_options)
    from dataclasses import replace

    verified = problem.verify(result, run)
    if ver is not None:
        verified = replace(verified, fragility=ver.fragility)
    result = replace(result, verified=verified)
    if needed is None:
        mc["runs_needed"] = monte_carlo_runs_needed(verified.linear_margin)
    return ScenarioAllocation(table, problem, result, verified, check, margin, sampling, mc)


@dataclass(frozen=True)
class Mission:
    """One mission of a several-missions allocation.

    Attributes
    ----------
    label : str
    trajectory, sensor_set, budget
        As for :func:`allocate_scenario` (every mission must use the same sensor set).
    limits : sequence of Limit
    simulate_options : dict
        Options of the nonlinear simulator for this mission.
    """

    label: str
    trajectory: Any
    sensor_set: Any
    budget: Any
    limits: Sequence[Any]
    simulate_options: Mapping[str, Any]


def allocate_missions(
    missions: Sequence[Mission],
    *,
    options: Any = None,
    method: str | None = None,
    noise_sigma: float | None = None,
    nonlinear: bool = True,
    design_margin: float | None = None,
) -> ScenarioAllocation:
    """One tolerance set that meets every listed mission's limits.

    The rows of every mission enter one problem; the answer is verified on each mission (raw
    linear margins and fragility over every mission's limits; for ``worst_case`` and
    ``signed`` one nonlinear run per mission at that mission's worst sign pattern or with the
    set's signs). A statistical several-missions allocation runs no Monte Carlo (say so).

    Parameters
    ----------
    missions : sequence of Mission
        Two or more (one works too).
    options, method, noise_sigma, nonlinear, design_margin
        As for :func:`allocate_scenario`.

    Returns
    -------
    ScenarioAllocation
        ``table`` is the first mission's; ``problem.tables`` has them all.
    """
    from dataclasses import replace

    from linerr.allocate.options import AllocationOptions

    if not missions:
        raise LinerrError("missions: give at least one mission")
    opts = AllocationOptions() if options is None else options
    tables = [response_table_from_budget(m.budget, m.sensor_set) for m in missions]
    limits = [usable_limits(m.limits) for m in missions]
    problem = build_problem(
        tables[0],
        missions[0].sensor_set,
        limits[0],
        opts,
        method=method,
        noise_sigma=noise_sigma,
        design_margin=design_margin,
        missions=list(zip(tables[1:], limits[1:], strict=True)),
        mission_labels=[m.label for m in missions],
    )
    margin = problem.design_margin
    deterministic = problem.method != "statistical"
    result = problem.solve(verify=not (nonlinear and deterministic))
    if not result.feasible:
        return ScenarioAllocation(
            tables[0], problem, result, None, "none (infeasible spec)", margin
        )
    if not (nonlinear and deterministic):
        why = "not run" if not nonlinear else "not run (statistical: needs a Monte Carlo)"
        return ScenarioAllocation(tables[0], problem, result, result.verified, why, margin)
    tolerances = {n: t.value for n, t in result.tolerances.items()}
    x = np.array([result.ratios[g] for g in problem.groups])
    _, _, per = problem.worst(x)
    runs = []
    checks = []
    for k, m in enumerate(missions):
        table = tables[k]
        if problem.method == "signed":
            assert table.signs is not None
            signs = {n: float(s) for n, s in zip(table.sources, table.signs, strict=True)}
            checks.append(f"{m.label}: the set's signs")
        else:
            mine = [e for e in per if problem.mission_of_limit[e.limit_index] == k]
            worst = max(mine, key=lambda e: e.relative)
            signs = worst_case_signs(table, tolerances, worst.output, worst.time)
            checks.append(f"{m.label}: worst signs of {worst.output} at {worst.time:g} s")
        runs.append(nonlinear_verifier(m.trajectory, m.sensor_set, signs, **m.simulate_options))
    verified = problem.verify(result, runs)
    result = replace(result, verified=verified)
    check = "one deterministic run per mission (" + "; ".join(checks) + ")"
    return ScenarioAllocation(tables[0], problem, result, verified, check, margin)
