"""Costs of tolerances: rising as a tolerance tightens below its nominal value.

The decision variable of each group is the ratio ``x = tolerance / nominal``. Two cost shapes:

``power`` (default, ``p = 1``)
    ``w * x**(-p)``: 1 per unit weight at nominal, ``2**p`` when halved; convex for ``x > 0``.
``log``
    ``-w * log(x)``: 0 at nominal, ``w log 2`` per halving; convex; negative when loosened.

Weights are per source (default :data:`DEFAULT_WEIGHT` each); a group's weight is the sum of its
members' weights, so tightening the three gyro biases costs three times one bias. Override with a
mapping from names, prefixes or wildcards to a weight per source (the most specific, i.e. longest,
matching key wins): ``{"gyro": 2.0, "gyro.bias": 3.0}``.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from linerr.errors import LinerrError
from linerr.sensors.spec import matches

if TYPE_CHECKING:
    import cvxpy as cp

__all__ = ["COST_KINDS", "DEFAULT_WEIGHT", "CostModel"]

Array = NDArray[np.float64]

COST_KINDS: tuple[str, ...] = ("power", "log")
"""Cost shapes."""

DEFAULT_WEIGHT = 1.0
"""Cost weight of one source (cost units at nominal for the power cost)."""


@dataclass(frozen=True)
class CostModel:
    """How much a tolerance set costs.

    Parameters
    ----------
    kind : str
        ``"power"`` (``w (nominal/tol)**p``) or ``"log"`` (``-w log(tol/nominal)``).
    p : float
        Exponent of the power cost, > 0.
    weights : mapping of str to float
        Per-source weight by name, prefix or wildcard; the longest matching key wins; sources no
        key matches weigh :data:`DEFAULT_WEIGHT`. Weights must be >= 0.
    exponents : mapping of str to float
        Power cost only: a group's own exponent by group name (for example fitted to a catalogue
        of grades, :func:`linerr.allocate.fit_catalogue_cost`); other groups use ``p``.
    source : str
        Where the weights come from (``""``: given by hand).
    """

    kind: str = "power"
    p: float = 1.0
    weights: Mapping[str, float] = field(default_factory=dict)
    exponents: Mapping[str, float] = field(default_factory=dict)
    source: str = ""

    def __post_init__(self) -> None:
        if self.kind not in COST_KINDS:
            raise LinerrError(
                f"cost.kind: unknown cost {self.kind!r}; allowed: {', '.join(COST_KINDS)}"
            )
        if not (np.isfinite(self.p) and self.p > 0):
            raise LinerrError(f"cost.p: exponent must be > 0, got {self.p!r}")
        for key, w in self.weights.items():
            if not (np.isfinite(w) and w >= 0):
                raise LinerrError(f"cost.weights[{key!r}]: weight must be >= 0, got {w!r}")
        for key, e in self.exponents.items():
            if not (np.isfinite(e) and e > 0):
                raise LinerrError(f"cost.exponents[{key!r}]: exponent must be > 0, got {e!r}")

    def group_exponents(self, groups: tuple[str, ...]) -> Array:
        """Exponent of each group (its own, else ``p``)."""
        return np.array([float(self.exponents.get(g, self.p)) for g in groups])

    def source_weight(self, name: str) -> float:
        """Weight of source `name` (longest matching key, else :data:`DEFAULT_WEIGHT`)."""
        best: tuple[int, float] | None = None
        for key, w in self.weights.items():
            if matches(name, key) and (best is None or len(key) > best[0]):
                best = (len(key), float(w))
        return DEFAULT_WEIGHT if best is None else best[1]

    def value(self, ratio: Array, weight: Array, exponents: Array | None = None) -> float:
        """Cost of group ratios `ratio` (n_groups,) with group weights `weight` (n_groups,) and
        group exponents (default ``p`` for every group)."""
        ratio = np.asarray(ratio, dtype=np.float64)
        if self.kind == "power":
            e = self.p if exponents is None else exponents
            return float(np.sum(weight * ratio ** (-e)))
        return float(np.sum(-weight * np.log(ratio)))

    def expression(
        self,
        x: cp.Variable,
        weight: cp.Parameter,
        *,
        squared: bool = False,
        exponents: Array | None = None,
    ) -> cp.Expression:
        """The cvxpy objective (DPP: `weight` is a nonnegative Parameter).

        With ``squared=True`` the variable is the squared ratio ``v = x**2`` (the statistical
        problem in variances): ``w v**(-p/2)`` and ``-w log(v) / 2``, convex in ``v``. Groups
        with their own exponent get one power term per distinct exponent.
        """
        import cvxpy as cp  # only where a program is built (the option checks do not need it)

        if self.kind != "power":
            return weight @ (-0.5 * cp.log(x) if squared else -cp.log(x))
        if exponents is None or np.all(exponents == exponents[0]):
            e = self.p if exponents is None else float(exponents[0])
            return weight @ cp.power(x, -e / 2 if squared else -e)
        terms = []
        for e in np.unique(exponents):
            idx = np.flatnonzero(exponents == e)
            terms.append(weight[idx] @ cp.power(x[idx], -e / 2 if squared else -e))
        return cp.sum(cp.hstack(terms))

    def describe(self) -> str:
        """One-line formula of the cost."""
        if self.kind == "power" and self.exponents:
            return f"sum w_g * (nominal/tol)^p_g ({self.source or 'per-group exponents'})"
        if self.kind == "power":
            return f"sum w * (nominal/tol)^{self.p:g}"
        return "sum -w * log(tol/nominal)"
