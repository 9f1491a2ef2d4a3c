"""Trade study: sensor sets x profiles x limit sets -> a table of budget, spec margin and cost.

Every (profile, sensor set) pair is evaluated once on a worker: the linear model's one-sigma
histories when a ``linear_model`` is given and returns a case, otherwise one deterministic
nonlinear run (every constant term at its tolerance with its sign, noise off). Each limit set is
then checked against those histories (spec margin) and, when the linear case carries a
:class:`linerr.allocate.ResponseTable`, allocated (:func:`linerr.allocate.allocate`, the cheapest
tolerances meeting the limits; its cost goes in the table).

The linear part plugs in through one function, ``linear_model(trajectory, sensor_set, options)
-> LinearCase | None`` (module-level, so it pickles to Dask workers by reference).

Tasks are chunks of pairs; finished chunks are written to the study folder as they complete
(:class:`linerr.scaleout.store.ChunkStore`), so ``resume`` completes only the missing ones. The
table is assembled in chunk order and does not depend on the backend or the completion order.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from linerr.errors import LinerrError
from linerr.limits import Limit
from linerr.nav.montecarlo import LightTrajectory
from linerr.nav.result import OUTPUT_NAMES
from linerr.scaleout.montecarlo import sensor_set_fingerprint

__all__ = [
    "SWEEP_COLUMNS",
    "LinearCase",
    "LinearModel",
    "SweepOptions",
    "SweepResult",
    "spec_margin",
    "sweep",
]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class SweepOptions:
    """Options shared by every case of a sweep (SI).

    Attributes
    ----------
    earth : str
        Earth model name (:func:`linerr.earth.get_earth`).
    duration : float or None
        Flight length, s (None: each profile's own).
    sensor_rate, output_rate : float
        Hz.
    nav_rate : float or None
        Low-speed loop rate, Hz (None: the algorithm's default).
    algorithm : str
        Nonlinear mechanization of the deterministic run.
    vertical_time_constant : float
        Vertical-channel time constant, s.
    """

    earth: str = "thesis"
    duration: float | None = None
    sensor_rate: float = 50.0
    output_rate: float = 1.0
    nav_rate: float | None = None
    algorithm: str = "thesis"
    vertical_time_constant: float = 100.0


@dataclass(frozen=True)
class LinearCase:
    """What a linear model returns for one (trajectory, sensor set) pair.

    Attributes
    ----------
    time : ndarray, shape (n,)
        Output instants, s.
    sigma : Mapping[str, ndarray]
        Output name -> one-sigma history ``(n,)``, SI; may include ``"cep"`` (m).
    table : linerr.allocate.ResponseTable or None
        Per-source responses for the allocation (None: no allocated cost).
    """

    time: FloatArray
    sigma: Mapping[str, FloatArray]
    table: Any = None


LinearModel = Callable[[Any, Any, SweepOptions], "LinearCase | None"]
"""``linear_model(trajectory, sensor_set, options) -> LinearCase | None`` (None: fall back to the
deterministic nonlinear run)."""

SWEEP_COLUMNS: tuple[str, ...] = (
    "profile",
    "sensor_set",
    "limit_set",
    "method",
    *(f"final.{name}" for name in OUTPUT_NAMES),
    "margin",
    "worst_limit",
    "passes",
    "cost",
    "allocation",
)
"""Columns of the sweep table. ``final.*``: final one-sigma (linear) or abs(error) (nonlinear), SI;
``margin``: smallest relative margin ``(bound - value) / bound`` over the limits' windows (< 0
fails); ``cost``: allocated cost (NaN when not allocated); ``allocation``: solver status or why
none."""


def spec_margin(
    limits: Sequence[Limit], time: FloatArray, values: Mapping[str, FloatArray]
) -> tuple[float, str]:
    """Smallest relative margin of ``values`` against ``limits``.

    Parameters
    ----------
    limits : sequence of Limit
    time : ndarray, shape (n,)
        s.
    values : Mapping[str, ndarray]
        Output -> non-negative error measure ``(n,)``, SI (one-sigma or ``abs(error)``).

    Returns
    -------
    margin : float
        ``min over limits and window times of (bound - value) / bound``; NaN when no limit could
        be checked (no limits, an output not in ``values``, a window without times).
    worst : str
        ``"limits[i] output"`` of the smallest margin ("" when none).
    """
    best = (math.inf, "")
    t = np.asarray(time, dtype=float)
    for i, lim in enumerate(limits):
        if lim.output not in values:
            continue
        win = (t >= lim.start) & (t <= lim.end)
        if not np.any(win):
            continue
        tw = t[win]
        if lim.rate is not None:
            bound = np.maximum(lim.rate * tw, lim.floor)
        else:
            assert lim.max is not None
            bound = np.full(tw.shape, float(lim.max))
        e = np.asarray(values[lim.output], dtype=float)[win]
        with np.errstate(divide="ignore", invalid="ignore"):
            rel = np.where(bound > 0, (bound - e) / bound, np.where(e > 0, -np.inf, 0.0))
        m = float(np.min(rel))
        if m < best[0]:
            best = (m, f"limits[{i}] {lim.output}")
    if best[1] == "":
        return math.nan, ""
    return best


@dataclass(frozen=True)
class SweepResult:
    """The trade-study table.

    Attributes
    ----------
    rows : tuple of dict
        One row per (profile, sensor set, limit set), keys :data:`SWEEP_COLUMNS`.
    backend : str
    computed_chunks, reused_chunks : tuple of int
    store : Path or None
    """

    rows: tuple[dict[str, Any], ...]
    backend: str
    computed_chunks: tuple[int, ...]
    reused_chunks: tuple[int, ...]
    store: Path | None = None
    columns: tuple[str, ...] = field(default=SWEEP_COLUMNS)

    @property
    def table(self) -> Any:
        """The rows as a ``pyarrow.Table`` (needs pyarrow)."""
        import pyarrow as pa

        return pa.Table.from_pylist(list(self.rows))

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: ``columns`` and ``rows`` (lists; NaN as None)."""

        def clean(v: Any) -> Any:
            return None if isinstance(v, float) and not math.isfinite(v) else v

        return {
            "columns": list(self.columns),
            "rows": [[clean(r[c]) for c in self.columns] for r in self.rows],
        }


@dataclass(frozen=True)
class _SweepJob:
    profiles: Mapping[str, Any]
    sensors: Mapping[str, Any]  # label -> SensorSet or None (ideal)
    limit_sets: Mapping[str, tuple[Limit, ...]]
    options: SweepOptions
    linear_model: LinearModel | None
    allocate_options: Mapping[str, Any]


_TRAJECTORIES: dict[tuple[str, str], Any] = {}


def _trajectory(job: _SweepJob, label: str) -> Any:
    """Generate (once per worker process) the trajectory of one profile."""
    key = (label, repr((job.profiles[label], job.options)))
    if key not in _TRAJECTORIES:
        from linerr.earth import get_earth
        from linerr.profile import generate_trajectory, load_profile, parse_profile

        spec = job.profiles[label]
        profile = (
            load_profile(spec)
            if isinstance(spec, str)
            else parse_profile(dict(spec), where=f"profiles[{label!r}]")
        )
        _TRAJECTORIES.clear()  # keep one: chunks are grouped by profile
        _TRAJECTORIES[key] = generate_trajectory(
            profile,
            get_earth(job.options.earth),
            sensor_rate=job.options.sensor_rate,
            duration=job.options.duration,
        )
    return _TRAJECTORIES[key]


def _evaluate_pair(job: _SweepJob, profile: str, sensor: str) -> list[dict[str, Any]]:
    from linerr.nav.simulate import simulate
    from linerr.vertical import VerticalChannel

    traj = _trajectory(job, profile)
    sset = job.sensors[sensor]
    opts = job.options
    lin = None if job.linear_model is None else job.linear_model(traj, sset, opts)
    if lin is not None:
        time = np.asarray(lin.time, dtype=float)
        values = {k: np.abs(np.asarray(v, dtype=float)) for k, v in lin.sigma.items()}
        method = "linear"
    else:
        vertical = VerticalChannel.from_time_constant(
            opts.vertical_time_constant, float(traj.earth.schuler_frequency())
        )
        # every term but white noise and Gauss-Markov processes, at its tolerance and sign (no
        # random generator needed)
        random_kinds = ("white_noise", "gauss_markov")
        quiet = (
            None if sset is None else [s.name for s in sset.sources if s.kind not in random_kinds]
        )
        res = simulate(
            LightTrajectory.of(traj),
            None if not quiet else sset,
            only=quiet or None,
            algorithm=opts.algorithm,
            output_rate=opts.output_rate,
            nav_rate=opts.nav_rate,
            vertical=vertical,
            mode="deterministic",
        )
        time = res.time_s
        values = {k: np.abs(np.asarray(v)) for k, v in res.errors.items()}
        method = "nonlinear"
    rows = []
    for limit_label, limits in job.limit_sets.items():
        margin, worst = spec_margin(limits, time, values)
        cost, status = math.nan, "no linear responses"
        if lin is not None and lin.table is not None and limits:
            from linerr.allocate import allocate

            try:
                result = allocate(lin.table, limits, **dict(job.allocate_options))
                status = str(result.status)
                cost = float(result.cost) if result.feasible else math.nan
            except LinerrError as exc:
                status = f"refused: {exc}"
        elif not limits:
            status = "no limits"
        row: dict[str, Any] = {
            "profile": profile,
            "sensor_set": sensor,
            "limit_set": limit_label,
            "method": method,
        }
        for name in OUTPUT_NAMES:
            row[f"final.{name}"] = float(values[name][-1]) if name in values else math.nan
        row.update(
            margin=margin,
            worst_limit=worst,
            passes=bool(margin >= 0.0) if math.isfinite(margin) else False,
            cost=cost,
            allocation=status,
        )
        rows.append(row)
    return rows


def _sweep_chunk(job: _SweepJob, task: tuple[int, list[tuple[str, str]]]) -> dict[str, Any]:
    index, pairs = task
    rows: list[dict[str, Any]] = []
    for profile, sensor in pairs:
        rows.extend(_evaluate_pair(job, profile, sensor))
    return {"index": index, "rows": rows}


def _labelled(items: Any, what: str) -> dict[str, Any]:
    if isinstance(items, Mapping):
        out = {str(k): v for k, v in items.items()}
    elif isinstance(items, str):
        out = {items: items}
    else:
        out = {}
        for item in items:
            if not isinstance(item, str):
                raise LinerrError(
                    f"sweep {what}: give names or a mapping label -> value, got {item!r}"
                )
            out[item] = item
    if not out:
        raise LinerrError(f"sweep {what}: nothing to sweep over (empty)")
    return out


def _limit_set(value: Any, label: str) -> tuple[Limit, ...]:
    if isinstance(value, str | Path):
        raise LinerrError(
            f"sweep limit_sets[{label!r}]: give the limits themselves (e.g. "
            f"load_scenario({str(value)!r}).limits), not a scenario name"
        )
    limits = tuple(value)
    for i, lim in enumerate(limits):
        if not isinstance(lim, Limit):
            raise LinerrError(
                f"sweep limit_sets[{label!r}][{i}]: expected linerr.limits.Limit, got {lim!r}"
            )
    return limits


def _sensor_set_or_none(value: Any) -> Any:
    """The loaded sensor set, or None for ideal sensors."""
    from linerr.nav.simulate import _is_ideal, _load_sensor_set

    if _is_ideal(value):
        return None
    return _load_sensor_set(value)


def sweep(
    sensor_sets: Mapping[str, Any] | Sequence[str],
    profiles: Mapping[str, Any] | Sequence[str],
    limit_sets: Mapping[str, Any],
    *,
    options: SweepOptions | None = None,
    linear_model: LinearModel | None = None,
    allocate_options: Mapping[str, Any] | None = None,
    scheduler: Any = None,
    workers: int | None = None,
    store: str | Path | None = None,
    resume: bool = False,
    pairs_per_chunk: int = 1,
    progress: Callable[[int, int], None] | None = None,
) -> SweepResult:
    """Run a trade study over sensor sets x profiles x limit sets.

    Parameters
    ----------
    sensor_sets : mapping label -> sensor set, or sequence of names
        Names (``"thesis-laser"``, ``"ideal"``), ``[sensors]`` tables or ``SensorSet`` objects.
    profiles : mapping label -> profile, or sequence of names
        Bundled profile names (``"thesis"``) or ``[profile]`` tables.
    limit_sets : mapping label -> limits
        Sequences of :class:`linerr.limits.Limit` (a scenario's ``limits``).
    options : SweepOptions, optional
        Earth, duration, rates, algorithm (default :class:`SweepOptions`).
    linear_model : callable, optional
        ``linear_model(trajectory, sensor_set, options) -> LinearCase | None``; module-level for
        Dask. Without it (or when it returns None) a deterministic nonlinear run is used.
    allocate_options : mapping, optional
        Keyword arguments of :func:`linerr.allocate.allocate` (``method=``, ``costs=`` ...).
    scheduler, workers
        See :func:`linerr.scaleout.open_backend`.
    store : str or Path, optional
        Study folder (one Parquet file per finished chunk).
    resume : bool
        Complete an interrupted study in ``store``.
    pairs_per_chunk : int
        (profile, sensor set) pairs per task, >= 1; chunks never mix profiles.
    progress : callable, optional
        ``progress(done_pairs, total_pairs)`` after each finished chunk.

    Returns
    -------
    SweepResult

    Raises
    ------
    LinerrError
        Empty or malformed inputs, unknown names, a study folder of another study.
    """
    from linerr import __version__
    from linerr.scaleout.executor import open_backend
    from linerr.scaleout.store import ChunkStore

    if isinstance(pairs_per_chunk, bool) or not isinstance(pairs_per_chunk, int):
        raise LinerrError(f"sweep pairs_per_chunk = {pairs_per_chunk!r}: use an integer >= 1")
    if pairs_per_chunk < 1:
        raise LinerrError(f"sweep pairs_per_chunk = {pairs_per_chunk!r}: use an integer >= 1")
    opts = SweepOptions() if options is None else options
    sensors_in = _labelled(sensor_sets, "sensor_sets")
    profiles_in = _labelled(profiles, "profiles")
    if not isinstance(limit_sets, Mapping) or not limit_sets:
        raise LinerrError("sweep limit_sets: give a non-empty mapping label -> limits")
    limits_in = {str(k): _limit_set(v, str(k)) for k, v in limit_sets.items()}
    job = _SweepJob(
        profiles=profiles_in,
        sensors={k: _sensor_set_or_none(v) for k, v in sensors_in.items()},
        limit_sets=limits_in,
        options=opts,
        linear_model=linear_model,
        allocate_options=dict(allocate_options or {}),
    )
    tasks: list[tuple[int, list[tuple[str, str]]]] = []
    for p in profiles_in:
        names = list(sensors_in)
        for k in range(0, len(names), pairs_per_chunk):
            tasks.append((len(tasks), [(p, s) for s in names[k : k + pairs_per_chunk]]))
    n_pairs = len(profiles_in) * len(sensors_in)

    chunk_store: ChunkStore | None = None
    if store is not None:
        params = {
            "linerr_version": __version__,
            "profiles": {k: v if isinstance(v, str) else repr(v) for k, v in profiles_in.items()},
            "sensor_sets": {
                k: None if v is None else sensor_set_fingerprint(v) for k, v in job.sensors.items()
            },
            "limit_sets": {k: [asdict(lim) for lim in v] for k, v in limits_in.items()},
            "options": asdict(opts),
            "linear_model": None
            if linear_model is None
            else f"{linear_model.__module__}.{linear_model.__qualname__}",
            "allocate_options": {k: repr(v) for k, v in job.allocate_options.items()},
            "pairs_per_chunk": pairs_per_chunk,
        }
        chunk_store = ChunkStore(
            store, kind="sweep", params=params, n_chunks=len(tasks), resume=resume
        )

    rows_by_chunk: dict[int, list[dict[str, Any]]] = {}
    reused: list[int] = []
    if chunk_store is not None:
        for index in sorted(chunk_store.completed()):
            table, _ = chunk_store.read(index)
            rows_by_chunk[index] = table.to_pylist()
            reused.append(index)
    done = sum(len(tasks[i][1]) for i in rows_by_chunk)
    if progress is not None and done:
        progress(done, n_pairs)
    todo = [t for t in tasks if t[0] not in rows_by_chunk]
    computed: list[int] = []
    backend_name = "none"
    if todo:
        with open_backend(scheduler, workers=workers) as backend:
            backend_name = backend.name
            for _pos, chunk in backend.run(_sweep_chunk, job, todo):
                index = int(chunk["index"])
                if chunk_store is not None:
                    import pyarrow as pa

                    chunk_store.write(index, pa.Table.from_pylist(chunk["rows"]), {"index": index})
                rows_by_chunk[index] = chunk["rows"]
                computed.append(index)
                done += len(tasks[index][1])
                if progress is not None:
                    progress(done, n_pairs)
    rows = tuple(row for i in range(len(tasks)) for row in rows_by_chunk[i])
    return SweepResult(
        rows=rows,
        backend=backend_name,
        computed_chunks=tuple(computed),
        reused_chunks=tuple(reused),
        store=None if chunk_store is None else chunk_store.path,
    )
