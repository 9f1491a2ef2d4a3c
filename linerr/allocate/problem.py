"""The allocation problem: cheapest tolerance ratios that keep every output inside its limit.

See docs/allocation.md for the formulation. In short: one decision variable per group, the ratio
``x_g = tol / nominal`` (constant terms and noise terms alike); every limit becomes one row per
output time (and direction) built by :mod:`linerr.allocate.rows`:

- ``statistical`` (default): every term zero-mean random; a horizontal limit holds with
  probability ``position_probability`` (0.5: CEP) through the convex sufficient condition
  ``kappa(p) sqrt(trace P) <= L``, a velocity limit per axis with ``velocity_probability``
  (one sigma); linear in ``v = x**2``.
- ``worst_case``: the limits hold for every value of every term within +-tolerance; the
  horizontal norm as N direction rows tightened by ``cos(pi/N)`` (certified), noise terms as
  ``noise_sigma`` sigma.
- ``signed``: the thesis's single deterministic run with the table's signs: a replication, not
  sign-robust.

:class:`AllocationProblem` compiles one cvxpy program whose rows are Parameters and solves it by
constraint generation (:mod:`linerr.allocate.program`); new limit values only rescale the rows.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import replace

import numpy as np
from numpy.typing import NDArray

from linerr.allocate.costs import CostModel
from linerr.allocate.defaults import (
    DEFAULT_CEILING_RATIO,
    DEFAULT_DIRECTIONS,
    DEFAULT_FLOOR_RATIO,
    DEFAULT_NOISE_SIGMA,
    METHODS,
)
from linerr.allocate.probability import (
    DEFAULT_POSITION_PROBABILITY,
    DEFAULT_VELOCITY_PROBABILITY,
    axis_factor,
    radial_factor,
)
from linerr.allocate.program import (
    SOLVER_FALLBACKS,
    RowProgram,
    initial_rows,
    solve_by_generation,
)
from linerr.allocate.result import (
    AllocationResult,
    Comparison,
    Exceedance,
    Tolerance,
    Verification,
    _display_unit,
    _to_display,
)
from linerr.allocate.rows import (
    HORIZONTAL_OUTPUTS,
    Rows,
    build_rows,
    concat_rows,
    limit_bounds,
    rebound,
)
from linerr.allocate.table import HORIZONTAL_COMPONENTS, ResponseTable, match_group
from linerr.errors import LinerrError
from linerr.limits import Limit

__all__ = [
    "CEP_PER_DRMS",
    "DEFAULT_CEILING_RATIO",
    "DEFAULT_DIRECTIONS",
    "DEFAULT_FLOOR_RATIO",
    "DEFAULT_NOISE_SIGMA",
    "METHODS",
    "AllocationProblem",
    "NonlinearRun",
    "default_groups",
    "describe_method",
    "validate_limits",
]

Array = NDArray[np.float64]

CEP_PER_DRMS = math.sqrt(math.log(2.0))
"""Largest ratio CEP / sqrt(sigma_N^2 + sigma_E^2) of a zero-mean Gaussian (0.8326, circular)."""

NonlinearRun = Callable[[Mapping[str, float]], Mapping[str, Array]]
"""A nonlinear check: tolerances (source -> SI) -> {"time": (n,), output -> (n,) error SI}."""

_BINDING_SLACK = 1e-4  # relative slack under which a row counts as binding
_MAX_BINDING = 50
_BUFFER = 96  # rows in the compiled program's buffer (it grows when constraint generation needs)


def describe_method(
    method: str, position_probability: float, velocity_probability: float, noise_sigma: float
) -> str:
    """One sentence: what "meets the spec" means for `method`."""
    if method == "statistical":
        return (
            "statistical: every term a zero-mean random constant (its tolerance read as the "
            "declared multiple of sigma), noise terms white; each horizontal limit holds with "
            f"probability >= {position_probability:g} of the radial error at every time, each "
            f"velocity limit per axis with probability >= {velocity_probability:.4g}"
        )
    if method == "worst_case":
        return (
            "worst_case: guaranteed for every value of every constant term within +-tolerance "
            f"(every sign), at every time sample, with the noise terms at {noise_sigma:g} sigma"
        )
    return (
        "signed (thesis replication, NOT sign-robust): one deterministic run with the data "
        f"set's signs, noise at {noise_sigma:g} sigma; another sign or a smaller term may fail"
    )


def default_groups(table: ResponseTable) -> tuple[str, ...]:
    """One group per term prefix (``gyro.bias``, ``gyro.random_walk``...), in table order."""
    seen: dict[str, None] = {}
    for name in table.all_sources:
        seen[name.rsplit(".", 1)[0] if "." in name else name] = None
    return tuple(seen)


def validate_limits(limits: Sequence[Limit], table: ResponseTable) -> tuple[Limit, ...]:
    """Check that every limit is usable with `table`.

    Raises
    ------
    LinerrError
        Negative or zero bound, negative rate or floor, an output the table lacks, or a time
        window containing no table time.
    """
    out = tuple(limits)
    if not out:
        raise LinerrError("limits: no limit given; an allocation needs at least one")
    for i, lim in enumerate(out):
        if not isinstance(lim, Limit):
            raise LinerrError(f"limits[{i}]: expected linerr.limits.Limit, got {lim!r}")
        where = f"limits[{i}] ({lim.output})"
        if lim.rate is None and lim.max is None:
            raise LinerrError(f"{where}: give max or rate")
        if lim.rate is not None and not lim.rate > 0:
            raise LinerrError(f"{where}.rate: must be > 0, got {lim.rate!r}")
        if lim.max is not None and lim.rate is None and not lim.max > 0:
            raise LinerrError(f"{where}.max: a limit must be > 0, got {lim.max!r}")
        if lim.floor < 0:
            raise LinerrError(f"{where}.floor: must not be negative, got {lim.floor!r}")
        if lim.output in HORIZONTAL_OUTPUTS:
            for comp in HORIZONTAL_COMPONENTS:
                if comp not in table.outputs:
                    raise LinerrError(
                        f"{where}: needs outputs {HORIZONTAL_COMPONENTS} in the response table; "
                        f"it has {', '.join(table.outputs)}"
                    )
        elif lim.output not in table.outputs:
            raise LinerrError(
                f"{where}: output {lim.output!r} is not in the response table; "
                f"outputs: {', '.join(table.outputs)}"
            )
        active = (table.time >= lim.start) & (table.time <= lim.end)
        if not np.any(active):
            raise LinerrError(
                f"{where}: window [{lim.start:g}, {lim.end:g}] s contains no table time "
                f"({table.time[0]:g} ... {table.time[-1]:g} s)"
            )
        bounds = limit_bounds(lim, table.time[active])[0]
        if not np.all(bounds > 0):
            raise LinerrError(
                f"{where}: bound is 0 at t = {table.time[active][np.argmin(bounds)]:g} s; "
                "give a floor > 0 or start the window later"
            )
    return out


def _check_same_sources(table: ResponseTable, other: ResponseTable, k: int) -> None:
    """Several missions share one tolerance set: the same sources and nominal tolerances."""
    for what in ("sources", "noise_sources"):
        if getattr(table, what) != getattr(other, what):
            raise LinerrError(
                f"missions[{k}]: its {what} differ from the first mission's; one tolerance set "
                "needs the same sensor set on every mission"
            )
    if not np.allclose(table.all_nominal, other.all_nominal, rtol=1e-12, atol=0.0):
        raise LinerrError(
            f"missions[{k}]: its nominal tolerances differ from the first mission's; one "
            "tolerance set needs the same sensor set on every mission"
        )


def _probability(value: float, name: str) -> float:
    if not (isinstance(value, int | float) and 0.0 < value < 1.0):
        raise LinerrError(f"{name}: a probability must be in (0, 1), got {value!r}")
    return float(value)


class AllocationProblem:
    """Minimum-cost tolerances meeting a set of limits, built once and re-solved cheaply.

    Parameters
    ----------
    table : ResponseTable
        Linear responses (see :class:`~linerr.allocate.ResponseTable`).
    limits : sequence of linerr.limits.Limit
        Output limits (``horizontal_position``, ``cep``, ``v_north``, ...), as specified: the
        design margin is applied here and every margin is reported against these.
    decide : sequence of str, optional
        Decision groups: each a source name, prefix (``gyro.misalignment``,
        ``gyro.random_walk``) or wildcard; every source of a group scales with one ratio.
        Default :func:`default_groups` (one per term, noise terms included). Sources in no group
        are held fixed.
    fixed : mapping of str to float, optional
        SI tolerances of fixed sources (by name or pattern); default their nominal.
    method : str
        ``"statistical"`` (default), ``"worst_case"`` or ``"signed"`` (see :data:`METHODS`).
    noise_sigma : float
        k of the k-sigma white-noise allowance of ``worst_case`` and ``signed``.
    position_probability, velocity_probability : float
        Statistical readings: probability of the horizontal radial error (0.5: CEP) and of
        each velocity axis (0.6827: one sigma) being within the limit at every time.
    tolerance_sigma : mapping of str to float, optional
        Data-sheet meaning of constant terms, by name or pattern: the tolerance is this many
        sigma (default 1: one-sigma values; 3: a maximum read as 3 sigma). Statistical only.
    directions : int
        N of the horizontal direction rows (even, >= 8).
    design_margin : float
        Fraction by which every limit is tightened for the solve, 0 <= m < 0.5.
    cost : CostModel, optional
        Default ``CostModel()`` = sum of ``(nominal/tol)`` per source.
    floors, ceilings : mapping of str to float, optional
        Technology bounds, SI, by name or pattern; a group's bound is the tightest of its members.
    floor_ratio, ceiling_ratio : float
        Default bounds, tolerance / nominal, for sources not in `floors` / `ceilings`.
    solver : str
        cvxpy solver (default CLARABEL; SCS, then ECOS if installed, are tried on failure).
    missions : sequence of (ResponseTable, sequence of Limit), optional
        Further missions the same tolerance set must meet (several missions at once): each its
        own table (the same sources and nominal tolerances as `table`) and limits. Their limits
        follow `limits` in :attr:`limits` (indices in that order).
    mission_labels : sequence of str, optional
        A label per mission, `table`'s first (default ``mission 0``, ``mission 1``...).

    Raises
    ------
    LinerrError
        Unknown method, a source or group that does not exist, a source in two groups, a floor
        above its ceiling, negative values, bad limits (:func:`validate_limits`).
    """

    def __init__(
        self,
        table: ResponseTable,
        limits: Sequence[Limit],
        *,
        decide: Sequence[str] | None = None,
        fixed: Mapping[str, float] | None = None,
        method: str = "statistical",
        noise_sigma: float = DEFAULT_NOISE_SIGMA,
        position_probability: float = DEFAULT_POSITION_PROBABILITY,
        velocity_probability: float = DEFAULT_VELOCITY_PROBABILITY,
        tolerance_sigma: Mapping[str, float] | None = None,
        directions: int = DEFAULT_DIRECTIONS,
        design_margin: float = 0.0,
        cost: CostModel | None = None,
        floors: Mapping[str, float] | None = None,
        ceilings: Mapping[str, float] | None = None,
        floor_ratio: float = DEFAULT_FLOOR_RATIO,
        ceiling_ratio: float = DEFAULT_CEILING_RATIO,
        solver: str = "CLARABEL",
        missions: Sequence[tuple[ResponseTable, Sequence[Limit]]] = (),
        mission_labels: Sequence[str] | None = None,
    ) -> None:
        if method not in METHODS:
            raise LinerrError(f"method: unknown method {method!r}; allowed: {', '.join(METHODS)}")
        if not (math.isfinite(noise_sigma) and noise_sigma >= 0):
            raise LinerrError(f"noise_sigma: must be >= 0, got {noise_sigma!r}")
        if isinstance(directions, bool) or not isinstance(directions, int) or directions < 8:
            raise LinerrError(f"directions: must be an even integer >= 8, got {directions!r}")
        if directions % 2:
            raise LinerrError(f"directions: must be even, got {directions}")
        if not (0.0 <= design_margin < 0.5):
            raise LinerrError(f"design_margin: must be in [0, 0.5), got {design_margin!r}")
        if not (0 < floor_ratio <= ceiling_ratio < math.inf):
            raise LinerrError(
                f"floor_ratio/ceiling_ratio: need 0 < floor <= ceiling < inf, got "
                f"{floor_ratio!r}, {ceiling_ratio!r}"
            )
        self.table = table
        self.method = method
        self.noise_sigma = float(noise_sigma)
        self.position_probability = _probability(position_probability, "position_probability")
        self.velocity_probability = _probability(velocity_probability, "velocity_probability")
        self.directions = directions
        self.design_margin = float(design_margin)
        self.cost_model = cost if cost is not None else CostModel()
        self.solver = solver.upper()
        names = table.all_sources
        nominal = table.all_nominal
        n_all = len(names)
        self.groups = tuple(decide) if decide is not None else default_groups(table)
        if not self.groups:
            raise LinerrError("decide: no decision group given")
        member = np.full(n_all, -1, dtype=np.int64)
        for g, pat in enumerate(self.groups):
            for i in match_group(table, pat):
                if member[i] >= 0:
                    raise LinerrError(
                        f"decide: source {names[i]!r} is in two groups, "
                        f"{self.groups[member[i]]!r} and {pat!r}"
                    )
                member[i] = g
        self._member = member
        n_g = len(self.groups)
        G = np.zeros((n_all, n_g))
        G[member >= 0, member[member >= 0]] = 1.0
        self._G = G
        phi = np.where(member >= 0, 0.0, 1.0)
        for pat, value in (fixed or {}).items():
            if not (math.isfinite(value) and value >= 0):
                raise LinerrError(f"fixed[{pat!r}]: tolerance must be >= 0 (SI), got {value!r}")
            for i in match_group(table, pat):
                if member[i] >= 0:
                    raise LinerrError(
                        f"fixed[{pat!r}]: source {names[i]!r} is a decision variable "
                        f"(group {self.groups[member[i]]!r}); remove it from decide or fixed"
                    )
                phi[i] = value / nominal[i]
        self._phi = phi
        ksig = np.ones(len(table.sources))
        for pat, value in (tolerance_sigma or {}).items():
            if not (math.isfinite(value) and value > 0):
                raise LinerrError(f"tolerance_sigma[{pat!r}]: must be > 0, got {value!r}")
            hit = [i for i in match_group(table, pat) if i < len(table.sources)]
            if not hit:
                raise LinerrError(
                    f"tolerance_sigma[{pat!r}]: matches only noise terms; a noise density or "
                    "pulse weight is already a one-sigma quantity"
                )
            ksig[hit] = float(value)
        self.sigma_multiple = ksig
        self._set_bounds(floors, ceilings, floor_ratio, ceiling_ratio)
        self.weight = np.array(
            [
                sum(self.cost_model.source_weight(names[i]) for i in np.flatnonzero(member == g))
                for g in range(n_g)
            ]
        )
        self.exponents = self.cost_model.group_exponents(self.groups)
        self._program: RowProgram | None = None
        self._active: NDArray[np.int64] | None = None
        self.tables: tuple[ResponseTable, ...] = (table, *[m[0] for m in missions])
        for k, other in enumerate(self.tables[1:], start=1):
            _check_same_sources(table, other, k)
        labels = (
            tuple(mission_labels)
            if mission_labels is not None
            else tuple(f"mission {k}" for k in range(len(self.tables)))
        )
        if len(labels) != len(self.tables):
            raise LinerrError(
                f"mission_labels: {len(labels)} labels for {len(self.tables)} missions"
            )
        self.mission_labels = labels
        per = [validate_limits(limits, table)]
        per += [validate_limits(lims, tb) for tb, lims in missions]
        self._counts = tuple(len(p) for p in per)
        self._build(tuple(lim for p in per for lim in p))

    def _set_bounds(
        self,
        floors: Mapping[str, float] | None,
        ceilings: Mapping[str, float] | None,
        floor_ratio: float,
        ceiling_ratio: float,
    ) -> None:
        table, member = self.table, self._member
        names, nominal = table.all_sources, table.all_nominal
        n_all, n_g = len(names), len(self.groups)
        lo_src = np.full(n_all, float(floor_ratio))
        hi_src = np.full(n_all, float(ceiling_ratio))
        for label, spec, arr in (("floors", floors, lo_src), ("ceilings", ceilings, hi_src)):
            for pat, value in (spec or {}).items():
                if not (math.isfinite(value) and value > 0):
                    raise LinerrError(f"{label}[{pat!r}]: must be > 0 (SI), got {value!r}")
                for i in match_group(table, pat):
                    arr[i] = value / nominal[i]
        bad = np.flatnonzero(lo_src > hi_src * (1 + 1e-12))
        if bad.size:
            i = int(bad[0])
            u = table.all_units[i]
            raise LinerrError(
                f"floors/ceilings: source {names[i]!r} has its floor "
                f"{_to_display(lo_src[i] * nominal[i], u):.6g} {u or 'SI'} above its ceiling "
                f"{_to_display(hi_src[i] * nominal[i], u):.6g} {u or 'SI'}"
            )
        lo = np.array([lo_src[member == g].max() for g in range(n_g)])
        hi = np.array([hi_src[member == g].min() for g in range(n_g)])
        bad = np.flatnonzero(lo > hi * (1 + 1e-12))
        if bad.size:
            g = int(bad[0])
            raise LinerrError(
                f"floors/ceilings: group {self.groups[g]!r} scales its sources together, but the "
                f"tightest member ceiling (ratio {hi[g]:.6g}) is below the loosest member floor "
                f"(ratio {lo[g]:.6g}); split the group"
            )
        self.lower_ratio = lo
        self.upper_ratio = hi

    # ------------------------------------------------------------------ building
    def _split(self, limits: Sequence[Limit]) -> list[tuple[Limit, ...]]:
        """All limits -> one tuple per mission (by the counts the problem was built with)."""
        out, start = [], 0
        for n in self._counts:
            out.append(tuple(limits[start : start + n]))
            start += n
        return out

    @property
    def mission_of_limit(self) -> tuple[int, ...]:
        """Mission index of each limit of :attr:`limits`."""
        return tuple(k for k, n in enumerate(self._counts) for _ in range(n))

    def table_for(self, limit_index: int) -> ResponseTable:
        """The response table of the mission a limit belongs to."""
        return self.tables[self.mission_of_limit[limit_index]]

    def _rows_for(self, limits: tuple[Limit, ...], *, triangle: bool = False) -> Rows:
        parts = [
            self._mission_rows(tb, lims, triangle)
            for tb, lims in zip(self.tables, self._split(limits), strict=True)
        ]
        return concat_rows(parts, len(self.groups))

    def _mission_rows(
        self, table: ResponseTable, limits: tuple[Limit, ...], triangle: bool
    ) -> Rows:
        return build_rows(
            table,
            limits,
            method=self.method,
            member=self._member,
            n_groups=len(self.groups),
            phi=self._phi,
            sigma_multiple=self.sigma_multiple,
            noise_k=self.noise_sigma,
            position_probability=self.position_probability,
            velocity_probability=self.velocity_probability,
            directions=self.directions,
            design_margin=self.design_margin,
            triangle=triangle,
        )

    def _build(self, limits: tuple[Limit, ...]) -> None:
        self.limits = limits
        self._windows = tuple((lim.output, lim.start, lim.end) for lim in limits)
        self.rows = self._rows_for(limits)
        self._memo: dict[bytes, Array] = {}
        self._active = None
        prog = self._program
        if (
            prog is None
            or prog.squared != self.rows.squared
            or not np.array_equal(prog.cone_groups, self.rows.cone_groups)
        ):
            self._program = RowProgram(
                len(self.groups),
                self.rows.cone_groups,
                self.rows.squared,
                self.cost_model,
                self.weight,
                _BUFFER,
                self.exponents,
            )

    def set_limits(self, limits: Sequence[Limit]) -> bool:
        """Change the limit values; only rescale the rows when outputs and windows are unchanged.

        Returns
        -------
        bool
            True if only values changed, False if the rows had to be rebuilt.
        """
        given = tuple(limits)
        if len(given) != sum(self._counts):
            raise LinerrError(
                f"limits: {len(given)} given, the problem has {sum(self._counts)} "
                f"({', '.join(str(n) for n in self._counts)} per mission)"
            )
        parts = self._split(given)
        new = tuple(
            lim for tb, p in zip(self.tables, parts, strict=True) for lim in validate_limits(p, tb)
        )
        if tuple((lim.output, lim.start, lim.end) for lim in new) != self._windows:
            self._build(new)
            return False
        self.rows = rebound(self.rows, new, self.design_margin)
        self._memo = {}
        self.limits = new
        return True

    @property
    def _limit_spans(self) -> list[tuple[int, int]]:
        """Row range of each limit (rows are stored limit by limit)."""
        edges = np.searchsorted(self.rows.limit_index, np.arange(len(self.limits) + 1))
        return [(int(edges[i]), int(edges[i + 1])) for i in range(len(self.limits))]

    @property
    def sign_robust(self) -> bool:
        """Whether the method's answer holds whatever the signs of the terms."""
        return self.method != "signed"

    @property
    def meaning(self) -> str:
        """What "meets the spec" means (:func:`describe_method`)."""
        return describe_method(
            self.method, self.position_probability, self.velocity_probability, self.noise_sigma
        )

    # ------------------------------------------------------------------ evaluation
    def ratios_to_tolerances(self, x: Array) -> Array:
        """SI tolerances of :attr:`ResponseTable.all_sources` for group ratios `x`."""
        return (self._G @ np.asarray(x, dtype=np.float64) + self._phi) * self.table.all_nominal

    def values(self, x: Array) -> Array:
        """Normalised values of every row at ratios `x` (memoised for the current limits)."""
        x = np.asarray(x, dtype=np.float64)
        key = x.tobytes()
        memo = self._memo
        if key not in memo:
            if len(memo) > 8:
                memo.clear()
            memo[key] = self.rows.values(x)
        return memo[key]

    def relative(self, x: Array, rows: Rows | None = None) -> Array:
        """Every row's value over its limit (not tightened): <= 1 meets; certified for every
        sign in ``worst_case`` and by the sufficient condition in ``statistical``."""
        if rows is None:
            return self.rows.radius(self.values(x)) * (1.0 - self.design_margin)
        return rows.radius(rows.values(x)) * (1.0 - self.design_margin)

    def worst(self, x: Array) -> tuple[float, Exceedance, list[Exceedance]]:
        """Evaluate every limit at group ratios `x` (the problem's rows, numpy).

        Returns
        -------
        margin : float
            ``min (limit - value) / limit`` over all limits and rows.
        worst : Exceedance
            The row with the largest relative value.
        per_limit : list of Exceedance
            The worst row of each limit.
        """
        rel = self.relative(x)
        rows = self.rows
        per = []
        for li, lim in enumerate(self.limits):
            lo_i, hi_i = self._limit_spans[li]
            r = lo_i + int(np.argmax(rel[lo_i:hi_i]))
            t = float(rows.time[r])
            L = lim.bound(t)
            per.append(
                Exceedance(
                    li,
                    lim.output,
                    t,
                    float(rel[r] * L),
                    L,
                    float((rel[r] - 1.0) * L),
                    float(rel[r] - 1.0),
                    _display_unit(lim.output),
                )
            )
        worst = max(per, key=lambda e: e.relative)
        return -worst.relative, worst, per

    def cost_of(self, x: Array) -> float:
        """Cost of group ratios `x`."""
        return self.cost_model.value(np.asarray(x, dtype=np.float64), self.weight, self.exponents)

    # ------------------------------------------------------------------ solving
    def solve(
        self,
        limits: Sequence[Limit] | None = None,
        *,
        solver: str | None = None,
        verify: bool = True,
        compare: bool = True,
    ) -> AllocationResult:
        """Solve (optionally with new limit values) and report.

        Parameters
        ----------
        limits : sequence of Limit, optional
            New limits (values only rescale the rows; see :meth:`set_limits`).
        solver : str, optional
            Override the solver for this call.
        verify : bool
            Re-evaluate the raw linear responses at the answer and run the fragility check
            (:meth:`verify`).
        compare : bool
            ``worst_case``: also solve with the triangle-inequality bound (the figure reported
            beside the exact cost).

        Returns
        -------
        AllocationResult
            An infeasible spec is a result (status ``"infeasible"`` with the reason), not an
            exception.
        """
        from linerr.allocate.diagnose import diagnose_infeasible
        from linerr.allocate.summary import build_result

        if limits is not None:
            self.set_limits(limits)
        lo, hi = self.lower_ratio, self.upper_ratio
        # every row is non-decreasing in every ratio (not so for signed), so the floors minimise
        # all rows at once: an exact feasibility test, no solver needed
        if self.sign_robust and np.any(self.values(lo) > 1.0 + 1e-9):
            return diagnose_infeasible(self, "infeasible", "", [], 0.0)
        order = [solver.upper()] if solver else [self.solver]
        order += [s for s in SOLVER_FALLBACKS if s not in order]
        assert self._program is not None
        start = self._active if self._active is not None else initial_rows(self.rows, hi)
        gen, self._program = solve_by_generation(
            self._program, self.rows, start, lo, hi, tuple(order)
        )
        if gen.status not in ("optimal", "optimal_inaccurate") or gen.x is None:
            return diagnose_infeasible(self, gen.status, gen.solver, gen.notes, gen.elapsed)
        self._active = gen.active
        notes = list(gen.notes)
        if gen.solver != order[0]:
            notes.append(f"solved with fall-back solver {gen.solver}")
        triangle = self._triangle_cost(tuple(order)) if compare else None
        result = build_result(self, gen, notes, triangle)
        if verify:
            result = replace(result, verified=self.verify(result))
        return result

    def _triangle_cost(self, order: tuple[str, ...]) -> float | None:
        """Cost of the same spec with the triangle-inequality horizontal bound (worst_case)."""
        if self.method != "worst_case" or not any(
            lim.output == "horizontal_position" for lim in self.limits
        ):
            return None
        rows = self._rows_for(self.limits, triangle=True)
        if np.any(rows.values(self.lower_ratio) > 1.0 + 1e-9):
            return math.inf
        prog = RowProgram(
            len(self.groups),
            rows.cone_groups,
            False,
            self.cost_model,
            self.weight,
            _BUFFER,
            self.exponents,
        )
        gen, _ = solve_by_generation(
            prog,
            rows,
            initial_rows(rows, self.upper_ratio),
            self.lower_ratio,
            self.upper_ratio,
            order,
        )
        return self.cost_of(gen.x) if gen.x is not None else None

    def comparisons(self) -> dict[str, Comparison]:
        """The nominal and "all halved" sets against the same spec (same method)."""
        out = {}
        for name, ratio in (("nominal", 1.0), ("all_halved", 0.5)):
            x = np.full(len(self.groups), ratio)
            margin, worst, _ = self.worst(x)
            out[name] = Comparison(name, self.cost_of(x), margin >= -1e-9, margin, worst)
        return out

    def tolerances_of(self, x: Array) -> dict[str, Tolerance]:
        """Every source's :class:`Tolerance` at group ratios `x`."""
        tb = self.table
        tol = self.ratios_to_tolerances(x)
        out = {}
        for i, name in enumerate(tb.all_sources):
            g = int(self._member[i])
            u = tb.all_units[i]
            out[name] = Tolerance(
                name=name,
                value=float(tol[i]),
                unit=u,
                display_value=_to_display(tol[i], u),
                nominal=float(tb.all_nominal[i]),
                ratio=float(tol[i] / tb.all_nominal[i]),
                group=self.groups[g] if g >= 0 else None,
            )
        return out

    # ------------------------------------------------------------------ verification
    def verify(
        self,
        result: AllocationResult,
        nonlinear: NonlinearRun | Sequence[NonlinearRun | None] | None = None,
    ) -> Verification:
        """Re-check a result from the raw table, with a fragility check and optionally a run.

        Parameters
        ----------
        result : AllocationResult
            A feasible result of this problem.
        nonlinear : callable, optional
            ``nonlinear(tolerances)`` with ``tolerances`` constant source -> SI value returns
            ``{"time": (n,), "v_north": (n,), ..., "pos_north", "pos_east"}`` errors in SI (a
            deterministic run: the same noise allowance as the linear check is added; or, for
            the statistical method, a Monte Carlo's statistics already at the probability).
            With several missions, one callable per mission (None: that mission unchecked).

        Returns
        -------
        Verification
        """
        from linerr.allocate.check import verify_result

        if not result.feasible:
            raise LinerrError(f"verify: result is {result.status!r}, nothing to verify")
        return verify_result(self, result, nonlinear)

    def factors(self) -> dict[str, float]:
        """Probability factors of the statistical rows (z per axis, kappa radial)."""
        return {
            "velocity_z": axis_factor(self.velocity_probability),
            "radial_kappa": radial_factor(self.position_probability),
        }
