"""The error sources of one linear analysis: sensor terms and initial-condition errors."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from linerr.errormodel.layout import INIT_SOURCES, INIT_UNITS
from linerr.errors import LinerrError

__all__ = ["SourceTable", "matches", "resolve_weights"]

FloatArray = NDArray[np.float64]

DETERMINISTIC_KINDS = ("constant", "lag", "init")
"""Kinds with a deterministic response (one column of the response matrix)."""


def matches(selector: str, name: str) -> bool:
    """True when ``selector`` is ``"all"``/``"*"``, the name, or a dotted prefix of it."""
    return selector in ("all", "*") or name == selector or name.startswith(selector + ".")


@dataclass(frozen=True)
class SourceTable:
    """Names, kinds and tolerances of every source of an analysis.

    Attributes
    ----------
    names : tuple of str
        Dotted source names: the sensor set's constant and lag terms, then ``init.*``, then the
        white-noise and quantization terms.
    kinds : tuple of str
        ``"constant"``, ``"lag"``, ``"init"``, ``"white_noise"``, ``"gauss_markov"`` or
        ``"quantization"``.
    sensors : tuple of str
        ``"gyro"``, ``"accel"``, ``"init"`` or ``"gravity"``.
    axes : tuple of int
        Body axis a sensor source acts on (-1 for init sources; the NED component for gravity).
    tolerance : ndarray, shape (S,)
        One-sigma value in SI (white noise: the density; quantization: the pulse weight;
        Gauss-Markov: the process's one sigma).
    sign : ndarray, shape (S,)
        Sign of the deterministic value (``sign * tolerance``).
    """

    names: tuple[str, ...]
    kinds: tuple[str, ...]
    sensors: tuple[str, ...]
    axes: tuple[int, ...]
    tolerance: FloatArray
    sign: FloatArray

    def __post_init__(self) -> None:
        for a in ("tolerance", "sign"):
            arr = np.array(getattr(self, a), dtype=float)
            arr.flags.writeable = False
            object.__setattr__(self, a, arr)

    @property
    def size(self) -> int:
        """Number of sources."""
        return len(self.names)

    @property
    def deterministic(self) -> tuple[int, ...]:
        """Indices of the sources with a deterministic response, in response-column order."""
        return tuple(i for i, k in enumerate(self.kinds) if k in DETERMINISTIC_KINDS)

    @property
    def deterministic_names(self) -> tuple[str, ...]:
        """Names of the sources with a response column."""
        return tuple(self.names[i] for i in self.deterministic)

    def index(self, name: str) -> int:
        """Position of a source by name."""
        try:
            return self.names.index(name)
        except ValueError:
            raise LinerrError(
                f"source {name!r} does not exist in this analysis; known: "
                + ", ".join(self.names[:12])
                + (", ..." if self.size > 12 else "")
            ) from None

    def select(self, selector: str | Sequence[str]) -> tuple[str, ...]:
        """Names matched by a name, prefix, ``"all"`` or a sequence of them.

        Raises
        ------
        LinerrError
            When a selector matches no source.
        """
        sels = [selector] if isinstance(selector, str) else list(selector)
        for s in sels:
            if not any(matches(s, n) for n in self.names):
                raise LinerrError(
                    f"source selector {s!r} names no source; use a source name or a dotted "
                    f"prefix ({', '.join(sorted({n.rsplit('.', 1)[0] for n in self.names}))})"
                )
        return tuple(n for n in self.names if any(matches(s, n) for s in sels))

    @property
    def groups(self) -> tuple[str, ...]:
        """Term groups (``gyro.bias``, ``accel.misalignment``, ``init.attitude``, ...) in order."""
        out: list[str] = []
        for n in self.names:
            g = n.rsplit(".", 1)[0]
            if g not in out:
                out.append(g)
        return tuple(out)


def _check_tolerance(name: str, value: Any) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise LinerrError(
            f"init_tolerances[{name!r}] = {value!r} is not allowed; give a number in SI "
            f"({INIT_UNITS.get(name, '?')})"
        ) from None
    if not math.isfinite(v) or v < 0.0:
        raise LinerrError(
            f"init_tolerances[{name!r}] = {value!r} is not allowed; it must be finite and >= 0 "
            f"({INIT_UNITS[name]})"
        )
    return v


def init_tolerances_array(init_tolerances: Mapping[str, float] | None) -> FloatArray:
    """Tolerances of :data:`INIT_SOURCES` from a mapping of names or prefixes (default all 0).

    Parameters
    ----------
    init_tolerances : mapping of str to float, optional
        ``"init.attitude.yaw"`` (or a prefix such as ``"init.attitude"``) -> one-sigma value, SI
        (rad, m/s, m). The longest matching key wins.

    Raises
    ------
    LinerrError
        Unknown name, negative or non-finite value.
    """
    tol = np.zeros(len(INIT_SOURCES))
    if not init_tolerances:
        return tol
    for key in init_tolerances:
        if not any(matches(key, n) for n in INIT_SOURCES) or key in ("all", "*"):
            raise LinerrError(
                f"init_tolerances key {key!r} is not an initial-condition source; allowed: "
                + ", ".join(INIT_SOURCES)
                + " or a prefix (init.attitude, init.velocity, init.position)"
            )
    for i, n in enumerate(INIT_SOURCES):
        best: tuple[int, float] | None = None
        for key, v in init_tolerances.items():
            if matches(key, n):
                val = _check_tolerance(n, v)
                if best is None or len(key) > best[0]:
                    best = (len(key), val)
        if best is not None:
            tol[i] = best[1]
    return tol


def resolve_weights(
    table: SourceTable,
    only: str | Sequence[str] | None = None,
    scale: float | Mapping[str, float] | None = None,
) -> dict[str, float]:
    """Factor of each selected source (same rules as the simulator's ``only`` / ``scale``).

    Parameters
    ----------
    table : SourceTable
    only : str or sequence of str, optional
        Sources or prefixes switched on; default all.
    scale : float or mapping of str to float, optional
        One factor for all selected sources, or prefix -> factor (longest match wins).

    Returns
    -------
    dict of str to float
        Source name -> factor on its deterministic value (sources not selected are absent).

    Raises
    ------
    LinerrError
        Unknown selector, negative or non-finite factor.
    """
    chosen = table.select("all" if only is None else only)
    if scale is None:
        return dict.fromkeys(chosen, 1.0)
    factors = {"all": float(scale)} if isinstance(scale, int | float) else dict(scale)
    for key, f in factors.items():
        if not isinstance(f, int | float) or not math.isfinite(f) or f < 0.0:
            raise LinerrError(
                f"scale[{key!r}] = {f!r} is not allowed; a scale factor must be finite and >= 0"
            )
        table.select(key)
    out: dict[str, float] = {}
    for n in chosen:
        best: tuple[int, float] | None = None
        for key, f in factors.items():
            if matches(key, n):
                rank = -1 if key in ("all", "*") else len(key)
                if best is None or rank > best[0]:
                    best = (rank, float(f))
        out[n] = 1.0 if best is None else best[1]
    return out
