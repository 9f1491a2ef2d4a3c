"""Monte Carlo in chunks of runs on any backend, streamed to a study folder, resumable.

A chunk is the run range ``[i0, i1)``; run ``i`` uses the generator
:func:`linerr.nav.run_generator` (SFC64 seeded with ``SeedSequence(seed, spawn_key=(i,))``, which
is exactly ``SeedSequence(seed).spawn(n_runs)[i]``) of :func:`linerr.nav.monte_carlo`, so every
run is the
same bit for bit whatever the backend, the number of workers or the order of completion. A worker
reduces its chunk to the count, the mean and the sum of squared deviations (M2, two-pass within
the chunk) per output and time; the caller merges the chunks pairwise in chunk-index order
(Chan, Golub & LeVeque's update), so the merged statistics depend on the chunk size but never on
the backend, the worker count or the completion order.

With per-run histories kept (``keep_histories``, default when they fit in 1 GiB), the final
mean and standard deviation are computed from the histories exactly as
:func:`linerr.nav.monte_carlo` computes them, and so equal its statistics bit for bit.
"""

from __future__ import annotations

import hashlib
import math
from collections.abc import Callable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType
from typing import Any

import numpy as np
from numpy.typing import NDArray

from linerr.earth import EarthModel
from linerr.errors import LinerrError
from linerr.nav.montecarlo import (
    MonteCarloJob,
    make_job,
    release_lane_block,
    run_chunk,
    run_generator,
    run_seed,
)
from linerr.nav.result import OUTPUT_NAMES, SI_UNITS, MonteCarloResult, _convert, _readonly
from linerr.nav.simulate import BaroErrors, TrajectoryLike
from linerr.vertical import VerticalChannel

__all__ = [
    "HISTORY_MEMORY_LIMIT",
    "ChunkedMonteCarloResult",
    "chunk_ranges",
    "default_chunk_size",
    "merge_moments",
    "monte_carlo",
    "run_generator",
    "run_seed",
]

FloatArray = NDArray[np.float64]
ProgressCallback = Callable[[int, int], None]

HISTORY_MEMORY_LIMIT = 1 << 30
"""Bytes of per-run histories up to which ``keep_histories=None`` keeps them (1 GiB)."""

_MAX_DEFAULT_CHUNK = 500
_TARGET_CHUNKS = 64


# ------------------------------------------------------------------------------------ chunks
def sensor_set_fingerprint(sensor_set: Any) -> str:
    """SHA-256 of a sensor set's name and sources (exact float reprs), for study manifests."""
    return hashlib.sha256(repr((sensor_set.name, sensor_set.sources)).encode("utf-8")).hexdigest()


@dataclass(frozen=True)
class _McJob:
    job: MonteCarloJob
    keep_histories: bool


@contextmanager
def _lane_block_released() -> Iterator[None]:
    """Free this process's lane block when the chunks are done (the in-process backend runs
    them here; other backends' workers keep theirs for their next chunks)."""
    try:
        yield
    finally:
        release_lane_block()


def default_chunk_size(n_runs: int) -> int:
    """Runs per chunk for ``n_runs`` (about 64 chunks, at most 500 runs; never worker-dependent)."""
    return max(1, min(_MAX_DEFAULT_CHUNK, math.ceil(n_runs / _TARGET_CHUNKS)))


def chunk_ranges(n_runs: int, chunk_size: int) -> list[tuple[int, int]]:
    """The run ranges ``[(i0, i1), ...]`` of the chunks, in index order."""
    return [(i, min(i + chunk_size, n_runs)) for i in range(0, n_runs, chunk_size)]


def _mc_chunk(job: _McJob, task: tuple[int, int, int]) -> dict[str, Any]:
    """Run one chunk of runs (on a worker) with :func:`linerr.nav.run_chunk`."""
    index, i0, i1 = task
    chunk = run_chunk(job.job, i0, i1, keep_runs=job.keep_histories)
    return {
        "index": index,
        "i0": i0,
        "i1": i1,
        "count": chunk.count,
        "mean": chunk.mean,
        "m2": chunk.m2,
        "runs": chunk.runs,
    }


def merge_moments(
    a: tuple[int, FloatArray, FloatArray], b: tuple[int, FloatArray, FloatArray]
) -> tuple[int, FloatArray, FloatArray]:
    """Merge two (count, mean, M2) summaries (Chan, Golub & LeVeque 1979).

    Parameters
    ----------
    a, b : tuple (n, mean, m2)
        Counts and arrays of equal shape (M2 = sum of squared deviations from the mean).

    Returns
    -------
    tuple (n, mean, m2)
        The summary of the union; ``a`` comes first (the result is deterministic for a fixed
        order of arguments).
    """
    na, ma, qa = a
    nb, mb, qb = b
    n = na + nb
    delta = mb - ma
    mean = ma + delta * (nb / n)
    m2 = qa + qb + delta * delta * (na * nb / n)
    return n, mean, m2


def _merge_in_order(parts: list[tuple[int, FloatArray, FloatArray]]) -> tuple[int, Any, Any]:
    """Pairwise (tree) merge of summaries listed in chunk-index order."""
    while len(parts) > 1:
        merged = [merge_moments(parts[k], parts[k + 1]) for k in range(0, len(parts) - 1, 2)]
        if len(parts) % 2:
            merged.append(parts[-1])
        parts = merged
    return parts[0]


def _to_table(chunk: Mapping[str, Any], time_s: FloatArray) -> Any:
    import pyarrow as pa

    cols: dict[str, Any] = {"time_s": pa.array(time_s, type=pa.float64())}
    for k, name in enumerate(OUTPUT_NAMES):
        cols[f"{name}.mean"] = pa.array(chunk["mean"][k], type=pa.float64())
        cols[f"{name}.m2"] = pa.array(chunk["m2"][k], type=pa.float64())
    runs = chunk["runs"]
    if runs is not None:
        count = int(chunk["count"])
        for k, name in enumerate(OUTPUT_NAMES):
            flat = pa.array(np.ascontiguousarray(runs[:, k, :].T).ravel(), type=pa.float64())
            cols[f"{name}.runs"] = pa.FixedSizeListArray.from_arrays(flat, count)
    return pa.table(cols)


def _from_table(table: Any, info: Mapping[str, Any], keep_histories: bool) -> dict[str, Any]:
    count = int(info["count"])
    n_time = table.num_rows
    mean = np.stack([table.column(f"{n}.mean").to_numpy() for n in OUTPUT_NAMES])
    m2 = np.stack([table.column(f"{n}.m2").to_numpy() for n in OUTPUT_NAMES])
    runs = None
    if keep_histories:
        runs = np.empty((count, len(OUTPUT_NAMES), n_time))
        for k, name in enumerate(OUTPUT_NAMES):
            flat = table.column(f"{name}.runs").combine_chunks().flatten().to_numpy()
            runs[:, k, :] = flat.reshape(n_time, count).T
    return {
        "index": int(info["index"]),
        "i0": int(info["i0"]),
        "i1": int(info["i1"]),
        "count": count,
        "mean": mean,
        "m2": m2,
        "runs": runs,
    }


# ------------------------------------------------------------------------------------ result
@dataclass(frozen=True)
class ChunkedMonteCarloResult:
    """Statistics (and optionally per-run histories) of a chunked Monte Carlo.

    Attributes
    ----------
    time_s : ndarray, shape (n_time,)
        Output instants, s.
    mean, std : Mapping[str, ndarray]
        Output -> sample mean and sample standard deviation (``ddof=1``), ``(n_time,)``, SI.
    histories : Mapping[str, ndarray] or None
        Output -> ``(n_runs, n_time)`` when kept, else None.
    statistics : str
        ``"exact"`` (from the histories, as :func:`linerr.nav.monte_carlo`) or ``"merged"``
        (pairwise merge of per-chunk moments in chunk order).
    n_runs, seed, chunk_size, n_chunks : int
    algorithm : str
    sources : tuple of str
    truth_lat, truth_alt : ndarray, shape (n_time,)
    earth : EarthModel
    backend : str
        Backend that ran the chunks computed in this call.
    computed_chunks, reused_chunks : tuple of int
        Chunks computed in this call and chunks read back from the study folder.
    store : Path or None
        Study folder.
    """

    time_s: FloatArray
    mean: Mapping[str, FloatArray]
    std: Mapping[str, FloatArray]
    histories: Mapping[str, FloatArray] | None
    statistics: str
    n_runs: int
    seed: int
    chunk_size: int
    n_chunks: int
    algorithm: str
    sources: tuple[str, ...]
    truth_lat: FloatArray
    truth_alt: FloatArray
    earth: EarthModel
    backend: str
    computed_chunks: tuple[int, ...]
    reused_chunks: tuple[int, ...]
    store: Path | None = None

    def __post_init__(self) -> None:
        for name in ("time_s", "truth_lat", "truth_alt"):
            object.__setattr__(self, name, _readonly(getattr(self, name)))
        for name in ("mean", "std"):
            d = getattr(self, name)
            object.__setattr__(
                self, name, MappingProxyType({k: _readonly(v) for k, v in d.items()})
            )
        if self.histories is not None:
            h = MappingProxyType({k: _readonly(v) for k, v in self.histories.items()})
            object.__setattr__(self, "histories", h)

    @property
    def units(self) -> Mapping[str, str]:
        """SI unit of every output."""
        return MappingProxyType({k: SI_UNITS[k] for k in self.mean})

    def as_nav_result(self) -> MonteCarloResult:
        """The same as a :class:`linerr.nav.MonteCarloResult` (needs the histories).

        Raises
        ------
        LinerrError
            Histories were not kept.
        """
        if self.histories is None:
            raise LinerrError(
                "as_nav_result: this Monte Carlo kept no per-run histories; rerun with "
                "keep_histories=True"
            )
        return MonteCarloResult(
            time_s=self.time_s,
            histories=self.histories,
            mean=self.mean,
            std=self.std,
            n_runs=self.n_runs,
            seed=self.seed,
            algorithm=self.algorithm,
            sources=self.sources,
            truth_lat=self.truth_lat,
            truth_alt=self.truth_alt,
            earth=self.earth,
        )

    def to_dict(self, units: str = "si", *, include_runs: bool = False) -> dict[str, Any]:
        """JSON-ready export with the keys of :meth:`linerr.nav.MonteCarloResult.to_dict`, plus
        ``statistics``, ``chunk_size``, ``n_chunks``, ``backend`` and ``store``."""
        if include_runs:
            out = self.as_nav_result().to_dict(units, include_runs=True)
        else:
            mean, unit_map = _convert(self.mean, units, self.truth_lat, self.truth_alt, self.earth)
            std, _ = _convert(self.std, units, self.truth_lat, self.truth_alt, self.earth)
            out = {
                "time_s": self.time_s.tolist(),
                "n_runs": self.n_runs,
                "seed": self.seed,
                "algorithm": self.algorithm,
                "sources": list(self.sources),
                "units": unit_map,
                "mean": {k: v.tolist() for k, v in mean.items()},
                "std": {k: v.tolist() for k, v in std.items()},
            }
        out.update(
            statistics=self.statistics,
            chunk_size=self.chunk_size,
            n_chunks=self.n_chunks,
            backend=self.backend,
            store=None if self.store is None else str(self.store),
        )
        return out


# -------------------------------------------------------------------------------- entry point
def _check_int(name: str, value: Any, low: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < low:
        raise LinerrError(
            f"monte_carlo {name} = {value!r} is not allowed; it must be an integer >= {low}"
        )
    return int(value)


def monte_carlo(
    trajectory: TrajectoryLike,
    sensor_set: Any,
    n_runs: int,
    *,
    seed: int | None,
    algorithm: str = "thesis",
    scheduler: Any = None,
    workers: int | None = None,
    chunk_size: int | None = None,
    store: str | Path | None = None,
    resume: bool = False,
    keep_histories: bool | None = None,
    progress: ProgressCallback | None = None,
    output_rate: float = 1.0,
    nav_rate: float | None = None,
    vertical: VerticalChannel | None = None,
    only: str | Sequence[str] | None = None,
    scale: float | Mapping[str, float] | None = None,
    baro: BaroErrors | None = None,
    alignment: Any = None,
    gravity: Any = None,
) -> ChunkedMonteCarloResult:
    """Monte Carlo of the nonlinear simulator in chunks, on a local pool or a Dask cluster.

    Parameters
    ----------
    trajectory : Trajectory
    sensor_set : SensorSet, str, dict or None
        As :func:`linerr.nav.monte_carlo` (constant terms drawn N(0, tolerance^2), noise on).
    n_runs : int
        Number of runs, >= 1.
    seed : int or None
        Root seed; run ``i`` uses :func:`run_generator` (``SeedSequence(seed).spawn(n_runs)[i]``).
        ``None`` draws fresh entropy (recorded in the result's ``seed``); a study folder needs an
        explicit seed.
    algorithm : {"thesis", "exact", "thesis-literal"}
    scheduler : str, distributed.Client or None
        See :func:`linerr.scaleout.open_backend`: None / ``"processes"`` (local pool),
        ``"inprocess"``, ``"local"`` (Dask LocalCluster), ``"tcp://HOST:PORT"``.
    workers : int, optional
        Local processes (pool or LocalCluster); ignored for an existing cluster.
    chunk_size : int, optional
        Runs per task (default :func:`default_chunk_size`, independent of the workers).
    store : str or Path, optional
        Study folder: one Parquet file per finished chunk, written as chunks finish.
    resume : bool
        Complete an interrupted study in ``store``: finished chunks are read, not recomputed.
    keep_histories : bool, optional
        Keep per-run histories (in memory and in the chunk files). Default: when they take at
        most :data:`HISTORY_MEMORY_LIMIT` bytes. With histories the statistics equal
        :func:`linerr.nav.monte_carlo`'s bit for bit.
    progress : callable, optional
        ``progress(done_runs, n_runs)`` in the calling process after every finished chunk (and
        once at the start when chunks were reused). An exception raised here stops the study;
        chunks already written stay.
    output_rate, nav_rate, vertical, only, scale, baro, alignment, gravity
        As in :func:`linerr.nav.simulate` (a ``given`` alignment's errors drawn per run).

    Returns
    -------
    ChunkedMonteCarloResult

    Raises
    ------
    LinerrError
        Bad counts, unknown scheduler, a study folder of another study, Dask or pyarrow missing
        when needed, and every error :func:`linerr.nav.simulate` raises.
    """
    from linerr import __version__
    from linerr.scaleout.executor import open_backend
    from linerr.scaleout.store import ChunkStore

    n_runs = _check_int("n_runs", n_runs, 1)
    if seed is None:
        if store is not None:
            raise LinerrError(
                "monte_carlo: a study folder (store=/--store) needs an explicit seed so that "
                "--resume can reproduce the missing chunks"
            )
        entropy = np.random.SeedSequence().entropy
        assert isinstance(entropy, int)
        seed = entropy
    seed = _check_int("seed", seed, 0)
    chunk_size = default_chunk_size(n_runs) if chunk_size is None else chunk_size
    chunk_size = _check_int("chunk_size", chunk_size, 1)
    nav_job = make_job(
        trajectory,
        sensor_set,
        seed=seed,
        algorithm=algorithm,
        output_rate=output_rate,
        nav_rate=nav_rate,
        vertical=vertical,
        only=only,
        scale=scale,
        baro=baro,
        alignment=alignment,
        gravity=gravity,
    )
    light = nav_job.trajectory
    sset = nav_job.sensors
    names = nav_job.sources
    step = nav_job.output_step
    n_time = nav_job.n_instants
    if keep_histories is None:
        keep_histories = n_runs * len(OUTPUT_NAMES) * max(n_time, 1) * 8 <= HISTORY_MEMORY_LIMIT
    job = _McJob(job=nav_job, keep_histories=bool(keep_histories))
    ranges = chunk_ranges(n_runs, chunk_size)
    tasks_all = [(index, i0, i1) for index, (i0, i1) in enumerate(ranges)]

    chunk_store: ChunkStore | None = None
    if store is not None:
        params = {
            "linerr_version": __version__,
            "trajectory": light.fingerprint(),
            "sensor_set": None if sset is None else sensor_set_fingerprint(sset),
            "n_runs": n_runs,
            "seed": seed,
            "chunk_size": chunk_size,
            "keep_histories": bool(keep_histories),
            "algorithm": algorithm,
            "output_rate": float(output_rate),
            "nav_rate": None if nav_rate is None else float(nav_rate),
            "vertical": None if vertical is None else [vertical.k1, vertical.k2, vertical.k3],
            "only": only if only is None or isinstance(only, str) else list(only),
            "scale": dict(scale) if isinstance(scale, Mapping) else scale,
            "baro": None
            if baro is None
            else [baro.bias, baro.noise, baro.scale_factor, baro.reference_altitude, baro.lag],
            **({} if gravity is None else {"gravity": repr(gravity)}),
        }
        if alignment is not None and alignment.mode != "truth":
            params["alignment"] = alignment.to_dict()
        chunk_store = ChunkStore(
            store, kind="monte_carlo", params=params, n_chunks=len(ranges), resume=resume
        )

    chunks: dict[int, dict[str, Any]] = {}
    reused: list[int] = []
    if chunk_store is not None:
        for index in sorted(chunk_store.completed()):
            table, info = chunk_store.read(index)
            chunks[index] = _from_table(table, info, bool(keep_histories))
            reused.append(index)
    done = sum(c["count"] for c in chunks.values())
    if progress is not None and done:
        progress(done, n_runs)
    todo = [t for t in tasks_all if t[0] not in chunks]
    time_s: FloatArray | None = None
    computed: list[int] = []
    backend_name = "none"
    if todo:
        with open_backend(scheduler, workers=workers) as backend, _lane_block_released():
            backend_name = backend.name
            for _pos, chunk in backend.run(_mc_chunk, job, todo):
                index = int(chunk["index"])
                if chunk_store is not None:
                    if time_s is None:
                        time_s = np.arange(chunk["mean"].shape[1]) / float(output_rate)
                    chunk_store.write(
                        index,
                        _to_table(chunk, time_s),
                        {k: chunk[k] for k in ("index", "i0", "i1", "count")},
                    )
                chunks[index] = chunk
                computed.append(index)
                done += int(chunk["count"])
                if progress is not None:
                    progress(done, n_runs)

    ordered = [chunks[i] for i in range(len(ranges))]
    n_out, n_t = ordered[0]["mean"].shape
    time_s = np.arange(n_t) / float(output_rate)
    histories: dict[str, FloatArray] | None = None
    if keep_histories:
        data = np.empty((n_runs, n_out, n_t))
        for c in ordered:
            data[c["i0"] : c["i1"]] = c["runs"]
        histories = {name: data[:, k, :] for k, name in enumerate(OUTPUT_NAMES)}
        mean = {k: v.mean(axis=0) for k, v in histories.items()}
        if n_runs > 1:
            std = {k: v.std(axis=0, ddof=1) for k, v in histories.items()}
        else:
            std = {k: np.zeros_like(v[0]) for k, v in histories.items()}
        statistics = "exact"
    else:
        n, m, q = _merge_in_order([(c["count"], c["mean"], c["m2"]) for c in ordered])
        mean = {name: m[k] for k, name in enumerate(OUTPUT_NAMES)}
        if n > 1:
            std = {name: np.sqrt(q[k] / (n - 1)) for k, name in enumerate(OUTPUT_NAMES)}
        else:
            std = {name: np.zeros(n_t) for name in OUTPUT_NAMES}
        statistics = "merged"
    idx = np.arange(n_t) * step
    return ChunkedMonteCarloResult(
        time_s=time_s,
        mean=mean,
        std=std,
        histories=histories,
        statistics=statistics,
        n_runs=n_runs,
        seed=seed,
        chunk_size=chunk_size,
        n_chunks=len(ranges),
        algorithm=algorithm,
        sources=names,
        truth_lat=light.lat[idx],
        truth_alt=light.alt[idx],
        earth=light.earth,
        backend=backend_name,
        computed_chunks=tuple(computed),
        reused_chunks=tuple(reused),
        store=None if chunk_store is None else chunk_store.path,
    )
