"""One compiled cvxpy program with its constraint rows as Parameters, and constraint generation.

The full set of rows (every time, every direction) is large, and at the optimum only a handful
bind. :class:`RowProgram` holds a fixed-size buffer of rows as cvxpy Parameters (DPP), so cvxpy
compiles once and every later solve only changes values. :func:`solve_by_generation` solves on a
small active set, evaluates every row at the answer in numpy, adds the violated rows (the worst
per limit and time chunk), and repeats until none is violated: the answer satisfies every row, not
only the active ones. Unused buffer rows are ``0 <= 1``.
"""

from __future__ import annotations

import time as _time
import warnings
from dataclasses import dataclass

import cvxpy as cp
import numpy as np
from numpy.typing import NDArray

from linerr.allocate.costs import CostModel
from linerr.allocate.rows import Rows

__all__ = ["GenerationResult", "RowProgram", "solve_by_generation"]

Array = NDArray[np.float64]
IntArray = NDArray[np.int64]

SOLVER_FALLBACKS = ("CLARABEL", "SCS", "ECOS")
# 1e-8: ten times tighter than the row check below, which verifies every answer independently;
# at 1e-9 CLARABEL fails (or reports optimal_inaccurate) on the thesis worst-case program since
# the gyro quantization carries its propagated (Schuler) variance, for the same cost to 2e-7
SOLVER_OPTIONS: dict[str, dict[str, float]] = {
    "CLARABEL": {"tol_gap_abs": 1e-8, "tol_gap_rel": 1e-8, "tol_feas": 1e-8},
}
ROW_TOLERANCE = 1e-7  # a row counts as violated above 1 + this (normalised, relative to its bound)
SOLVER_SLACK = 1e-6  # an active row above 1 + this is reported as the solver's inaccuracy
_MAX_ROUNDS = 40
_CHUNKS = 24  # time chunks per limit: rows added per round are the worst of each chunk


class RowProgram:
    """``min cost(z)`` s.t. buffered rows ``<= 1`` and ``lo <= z <= hi`` (z = x, or v = x^2).

    Parameters
    ----------
    n_groups : int
    cone_groups : int array
        Groups with a cone coefficient (x-form).
    squared : bool
        v-form: the variable is ``v = x**2``.
    cost : CostModel
    weight : array (n_groups,)
    size : int
        Rows in the buffer.
    exponents : array (n_groups,), optional
        Per-group exponents of a power cost.
    """

    def __init__(
        self,
        n_groups: int,
        cone_groups: IntArray,
        squared: bool,
        cost: CostModel,
        weight: Array,
        size: int,
        exponents: Array | None = None,
    ) -> None:
        self.size = int(size)
        self.exponents = exponents
        self.cone_groups = np.asarray(cone_groups, dtype=np.int64)
        self.squared = squared
        self.cost_model = cost
        self.z = cp.Variable(n_groups, pos=True, name="ratio_squared" if squared else "ratio")
        self.A = cp.Parameter((size, n_groups), name="rows")
        self.f = cp.Parameter(size, name="fixed")
        expr = self.A @ self.z + self.f
        self.S: cp.Parameter | None = None
        self.c: cp.Parameter | None = None
        if self.cone_groups.size:
            self.S = cp.Parameter((size, self.cone_groups.size), nonneg=True, name="cone")
            self.c = cp.Parameter(size, nonneg=True, name="cone_fixed")
            cols = [cp.multiply(self.S[:, i], self.z[g]) for i, g in enumerate(self.cone_groups)]
            expr = expr + cp.norm(cp.vstack([*cols, self.c]), 2, axis=0)
        self.w = cp.Parameter(n_groups, nonneg=True, name="weight", value=weight)
        self.lo = cp.Parameter(n_groups, pos=True, name="floor")
        self.hi = cp.Parameter(n_groups, pos=True, name="ceiling")
        self.rows = expr <= 1.0
        self.con_lo = self.z >= self.lo
        self.con_hi = self.z <= self.hi
        self.problem = cp.Problem(
            cp.Minimize(cost.expression(self.z, self.w, squared=squared, exponents=exponents)),
            [self.rows, self.con_lo, self.con_hi],
        )

    def load(self, rows: Rows, active: IntArray, lo: Array, hi: Array) -> None:
        """Put rows ``active`` of ``rows`` in the buffer (the rest ``0 <= 1``) and the bounds."""
        k = active.size
        A = np.zeros((self.size, self.A.shape[1]))
        f = np.zeros(self.size)
        A[:k] = rows.A[active]
        f[:k] = rows.f[active]
        self.A.value = A
        self.f.value = f
        if self.S is not None and self.c is not None:
            S = np.zeros((self.size, self.cone_groups.size))
            c = np.zeros(self.size)
            S[:k] = rows.S[active]
            c[:k] = rows.c[active]
            self.S.value = S
            self.c.value = c
        power = 2.0 if self.squared else 1.0
        self.lo.value = lo**power
        self.hi.value = hi**power


@dataclass
class GenerationResult:
    """Outcome of :func:`solve_by_generation`.

    Attributes
    ----------
    status, solver : str
    x : array (n_groups,) or None
        Ratios (``sqrt(v)`` in v-form), clipped to the bounds.
    active : int array
        Rows in the final buffer.
    row_dual : array (R,)
        Dual of every row (0 off the active set), cost per unit of the normalised row.
    lo_dual, hi_dual : arrays (n_groups,)
        Duals of the floors and ceilings, cost per unit of the variable's bound.
    max_row : float
        Largest normalised row value at ``x`` over every row.
    rounds : int
    elapsed : float
        Wall time in the solver calls, s.
    notes : list of str
    """

    status: str
    solver: str
    x: Array | None
    active: IntArray
    row_dual: Array
    lo_dual: Array
    hi_dual: Array
    max_row: float
    rounds: int
    elapsed: float
    notes: list[str]


_INSTALLED: dict[int, frozenset[str]] = {}


def _installed() -> frozenset[str]:
    """``cp.installed_solvers()`` once per process (it probes imports: ~10 ms a call)."""
    fn = cp.installed_solvers
    key = id(fn)  # a replaced function (a test's monkeypatch) is asked again
    if key not in _INSTALLED:
        _INSTALLED[key] = frozenset(fn())
    return _INSTALLED[key]


def initial_rows(rows: Rows, x: Array) -> IntArray:
    """The worst row of every limit and time chunk at ratios ``x``: a starting active set."""
    return _worst_per_chunk(rows, rows.values(x), np.ones(rows.n_rows, dtype=bool))


def _worst_per_chunk(rows: Rows, values: Array, mask: NDArray[np.bool_]) -> IntArray:
    idx = np.flatnonzero(mask)
    if idx.size == 0:
        return idx.astype(np.int64)
    t = rows.time_index[idx]
    span = max(int(rows.time_index.max()) + 1, 1)
    chunk = rows.limit_index[idx] * _CHUNKS + (t * _CHUNKS) // span
    order = np.lexsort((-values[idx], chunk))
    first = np.ones(order.size, dtype=bool)
    first[1:] = chunk[order][1:] != chunk[order][:-1]
    return np.sort(idx[order[first]]).astype(np.int64)


def solve_by_generation(
    program: RowProgram,
    rows: Rows,
    active: IntArray,
    lo: Array,
    hi: Array,
    solvers: tuple[str, ...],
) -> tuple[GenerationResult, RowProgram]:
    """Solve on growing active sets until every row of ``rows`` holds.

    Parameters
    ----------
    program : RowProgram
        Re-used while the active set fits its buffer; a larger one is compiled otherwise (and
        returned).
    rows : Rows
    active : int array
        Starting rows (for example the previous answer's, or :func:`initial_rows`).
    lo, hi : arrays (n_groups,)
        Ratio bounds.
    solvers : tuple of str
        Preference order; a solver that raises or fails is recorded and the next one tried.

    Returns
    -------
    GenerationResult, RowProgram
    """
    notes: list[str] = []
    elapsed = 0.0
    installed = _installed()
    active = np.unique(active).astype(np.int64)
    status, used = "solver_error", ""
    x: Array | None = None
    rounds = 0
    max_row = np.inf
    for round_no in range(1, _MAX_ROUNDS + 1):
        rounds = round_no
        if active.size > program.size:
            program = RowProgram(
                program.A.shape[1],
                program.cone_groups,
                program.squared,
                program.cost_model,
                np.asarray(program.w.value),
                2 * active.size,
                program.exponents,
            )
        program.load(rows, active, lo, hi)
        status, used, dt = _solve_once(program, solvers, installed, notes)
        elapsed += dt
        if status not in ("optimal", "optimal_inaccurate"):
            break
        z = np.asarray(program.z.value, dtype=np.float64)
        x = np.clip(np.sqrt(np.maximum(z, 0.0)) if program.squared else z, lo, hi)
        values = rows.values(x)
        max_row = float(values.max())
        viol = values > 1.0 + ROW_TOLERANCE
        if not viol.any():
            break
        new = _worst_per_chunk(rows, values, viol)
        grown = np.union1d(active, new).astype(np.int64)
        if grown.size == active.size:
            # every violated row is already active: what is left is the solver's own tolerance
            if max_row > 1.0 + SOLVER_SLACK:
                notes.append(
                    f"rows exceed their bounds by {max_row - 1.0:.2g} (relative) at the solver's "
                    "tolerance"
                )
                status = "optimal_inaccurate"
            break
        active = grown
    else:
        notes.append(f"constraint generation stopped after {_MAX_ROUNDS} rounds")
        status = "optimal_inaccurate" if status == "optimal" else status
    n_r = rows.n_rows
    row_dual = np.zeros(n_r)
    n_g = program.A.shape[1]
    lo_dual, hi_dual = np.zeros(n_g), np.zeros(n_g)
    if status in ("optimal", "optimal_inaccurate"):
        dual = np.asarray(program.rows.dual_value, dtype=np.float64).reshape(-1)
        row_dual[active] = np.maximum(dual[: active.size], 0.0)
        lo_dual = np.maximum(np.asarray(program.con_lo.dual_value, dtype=np.float64), 0.0)
        hi_dual = np.maximum(np.asarray(program.con_hi.dual_value, dtype=np.float64), 0.0)
    if not used:
        status = "solver_not_installed"
    return (
        GenerationResult(
            status, used, x, active, row_dual, lo_dual, hi_dual, max_row, rounds, elapsed, notes
        ),
        program,
    )


def _solve_once(
    program: RowProgram, solvers: tuple[str, ...], installed: frozenset[str], notes: list[str]
) -> tuple[str, str, float]:
    status, used, elapsed = "solver_error", "", 0.0
    for name in solvers:
        if name not in installed:
            note = f"{name} is not installed; skipped"
            if note not in notes:
                notes.append(note)
            continue
        t0 = _time.perf_counter()
        try:
            with warnings.catch_warnings():  # the status carries "inaccurate"
                warnings.simplefilter("ignore", UserWarning)
                program.problem.solve(solver=name, **SOLVER_OPTIONS.get(name, {}))
            status = str(program.problem.status)
        except (cp.error.SolverError, ArithmeticError, np.linalg.LinAlgError) as exc:
            status = "solver_error"
            notes.append(f"{name}: {type(exc).__name__}: {exc}".splitlines()[0])
        elapsed += _time.perf_counter() - t0
        used = name
        if status in ("optimal", "optimal_inaccurate", "infeasible"):
            break
        notes.append(f"{name} returned {status}; trying the next solver")
    if not used:
        notes.append(f"none of the solvers {', '.join(solvers)} is installed")
    return status, used, elapsed
