"""The Monte Carlo engine: random sensor-error runs of the nonlinear simulator, chunk by chunk.

Everything that runs many random runs builds on two functions of this module:

* :func:`make_job` checks the inputs once (algorithm, source selection, rates) and packs them
  in a :class:`MonteCarloJob` that pickles cheaply (a :class:`LightTrajectory` of plain arrays);
* :func:`run_chunk` runs the runs ``[i0, i1)`` of a job and returns a :class:`MonteCarloChunk`
  with their count, mean and sum of squared deviations (M2, two-pass within the chunk) per
  output and time, and optionally the per-run histories.

Run ``i`` uses its own generator :func:`run_generator`, numpy's SFC64 bit generator seeded with
``SeedSequence(seed, spawn_key=(i,))`` (which is ``SeedSequence(seed).spawn(n)[i]``), for both the
constant-term draw and the noise, so a run is the same bit for bit whatever process, backend or
chunk computes it. :func:`monte_carlo` spreads
the chunks over a local process pool (both cores by default; ``fork`` where the platform has it,
so the trajectory is shared copy-on-write) and computes the statistics from the histories;
:mod:`linerr.scaleout` sends the same chunks to Dask or a study folder.
"""

from __future__ import annotations

import hashlib
import math
import mmap
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, fields
from typing import Any

import numpy as np
from numpy.typing import NDArray

from linerr.earth import EarthModel
from linerr.errors import LinerrError
from linerr.nav.lanes import NAV_LANES, LaneBlock, navigate
from linerr.nav.result import OUTPUT_NAMES, MonteCarloResult
from linerr.nav.simulate import (
    BaroErrors,
    PreparedRun,
    TrajectoryLike,
    _check_algorithm,
    _is_ideal,
    _load_sensor_set,
    default_vertical,
    finish_run,
    loop_steps,
    prepare_run,
    resolve_selection,
)
from linerr.nav.truth import TruthSamples, truth_samples
from linerr.pool import pool_map, pool_start_method
from linerr.vertical import VerticalChannel

__all__ = [
    "DEFAULT_WORKERS",
    "LightTrajectory",
    "MonteCarloChunk",
    "MonteCarloJob",
    "make_job",
    "monte_carlo",
    "release_lane_block",
    "run_chunk",
    "run_seed",
]

FloatArray = NDArray[np.float64]

ProgressCallback = Callable[[int, int], None]
"""``progress(done, total)``: number of finished runs and the total."""

DEFAULT_WORKERS = 2
"""Processes of the local pool by default (the benchmark machine's two cores)."""


# ------------------------------------------------------------------------------- portable job
@dataclass(frozen=True)
class LightTrajectory:
    """The fields of a trajectory that the simulator reads, as plain arrays (pickles cheaply).

    Attributes are those of :class:`linerr.profile.trajectory.TrajectoryLike` (SI, time first).
    """

    earth: EarthModel
    sensor_rate: float
    time: FloatArray
    lat: FloatArray
    lon: FloatArray
    alt: FloatArray
    wander: FloatArray
    vel_n: FloatArray
    quat_nb: FloatArray
    euler: FloatArray
    delta_theta: FloatArray
    delta_v: FloatArray

    @classmethod
    def of(cls, trajectory: TrajectoryLike) -> LightTrajectory:
        """Copy the simulator's fields out of any trajectory-like object."""
        if isinstance(trajectory, LightTrajectory):
            return trajectory
        values: dict[str, Any] = {}
        for f in fields(cls):
            v = getattr(trajectory, f.name)
            values[f.name] = v if f.name in ("earth", "sensor_rate") else np.asarray(v, float)
        values["sensor_rate"] = float(values["sensor_rate"])
        return cls(**values)

    def fingerprint(self) -> str:
        """SHA-256 of the arrays and rates (identifies the trajectory in a study manifest)."""
        h = hashlib.sha256()
        h.update(repr((self.earth, self.sensor_rate)).encode("utf-8"))
        for f in fields(self):
            if f.name not in ("earth", "sensor_rate"):
                arr = np.ascontiguousarray(getattr(self, f.name), dtype=np.float64)
                h.update(f.name.encode("ascii"))
                h.update(repr(arr.shape).encode("ascii"))
                h.update(arr.tobytes())
        return h.hexdigest()


@dataclass(frozen=True)
class MonteCarloJob:
    """A checked Monte Carlo set-up, ready for :func:`run_chunk` (in any process).

    Attributes
    ----------
    trajectory : LightTrajectory
    sensors : SensorSet or None
        None for ideal sensors.
    seed : int
        Root seed (>= 0).
    algorithm : str
    output_rate : float
        Hz.
    nav_rate : float or None
        Hz (None: the algorithm's default).
    vertical : VerticalChannel
        Resolved vertical-channel gains.
    baro : BaroErrors or None
        Baro reference errors; every run draws the bias and scale factor N(0, value^2)
        (:meth:`linerr.baro.BaroErrors.random`) and keeps the lag and noise.
    sources : tuple of str
        The selected source names (empty for ideal sensors).
    only, scale
        The selection as given (kept for study manifests).
    draw_only : tuple of str or None
        The selection passed to the sensors' draw (None: every source).
    draw_scale : dict or None
        Full source name -> factor passed to the draw (None: no scaling).
    alignment : linerr.alignment.Alignment or None
        ``stationary``: every run aligns on its own draw first; ``given``: every run draws its
        initial errors N(0, sigma^2) (after the sensor draw). None: start at truth.
    gravity : GravityDisturbance or None
        Gravity anomaly and deflection of the vertical drawn in every run (:mod:`linerr.gravity`).
    """

    trajectory: LightTrajectory
    sensors: Any
    seed: int
    algorithm: str
    output_rate: float
    nav_rate: float | None
    vertical: VerticalChannel
    baro: BaroErrors | None
    sources: tuple[str, ...]
    only: Any
    scale: Any
    draw_only: tuple[str, ...] | None
    draw_scale: dict[str, float] | None
    alignment: Any = None
    gravity: Any = None

    @property
    def output_step(self) -> int:
        """Sensor samples per output instant."""
        spn, npo, _ = loop_steps(
            self.trajectory.sensor_rate, self.algorithm, self.nav_rate, self.output_rate
        )
        return spn * npo

    @property
    def n_instants(self) -> int:
        """Output instants per run (including t = 0)."""
        return self.trajectory.delta_theta.shape[0] // self.output_step + 1


@dataclass(frozen=True)
class MonteCarloChunk:
    """The runs ``[i0, i1)`` of a job, reduced (and optionally kept).

    Attributes
    ----------
    i0, i1 : int
        Run range.
    mean, m2 : ndarray, shape (n_outputs, n_time)
        Sample mean and sum of squared deviations from it, per output (``OUTPUT_NAMES`` order)
        and time, SI.
    runs : ndarray, shape (i1 - i0, n_outputs, n_time) or None
        Per-run histories when kept.
    """

    i0: int
    i1: int
    mean: FloatArray
    m2: FloatArray
    runs: FloatArray | None

    @property
    def count(self) -> int:
        """Number of runs."""
        return self.i1 - self.i0


def run_seed(seed: int, run: int) -> np.random.SeedSequence:
    """Seed sequence of run ``run``: equals ``SeedSequence(seed).spawn(n_runs)[run]``."""
    return np.random.SeedSequence(seed, spawn_key=(int(run),))


def run_generator(seed: int, run: int) -> np.random.Generator:
    """The random generator of run ``run`` of a Monte Carlo with root seed ``seed``.

    numpy's SFC64 bit generator (Doty-Humphrey's Small Fast Chaotic generator, 256-bit state)
    seeded with :func:`run_seed`. A thesis run draws 540,000 standard normals (the random walks
    at 50 Hz for 30 min), which numpy's ziggurat takes from SFC64 in 4.8 ms here and from the
    default PCG64 in 6.1 ms (``benchmarks/bench_nav.py``: ``normals_of_a_run_*``). Both pass
    the standard statistical batteries; every run's stream is independent of the others
    through the seed sequence.

    Parameters
    ----------
    seed : int
        Root seed of the Monte Carlo.
    run : int
        Run index, >= 0.

    Returns
    -------
    numpy.random.Generator
    """
    return np.random.Generator(np.random.SFC64(run_seed(seed, run)))


def _check_int(name: str, value: Any, low: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < low:
        raise LinerrError(
            f"monte_carlo {name} = {value!r} is not allowed; it must be an integer >= {low}"
        )
    return int(value)


def make_job(
    trajectory: TrajectoryLike,
    sensor_set: Any,
    *,
    seed: int,
    algorithm: str = "thesis",
    output_rate: float = 1.0,
    nav_rate: float | None = None,
    vertical: VerticalChannel | None = None,
    only: str | Sequence[str] | None = None,
    scale: float | Mapping[str, float] | None = None,
    baro: BaroErrors | None = None,
    alignment: Any = None,
    gravity: Any = None,
) -> MonteCarloJob:
    """Check a Monte Carlo set-up once and pack it for :func:`run_chunk`.

    Parameters
    ----------
    trajectory : Trajectory
    sensor_set : SensorSet, str, dict or None
        Constant terms are drawn N(0, tolerance^2); noise terms are on. None / ``"ideal"``:
        ideal sensors.
    seed : int
        Root seed, >= 0.
    algorithm, output_rate, nav_rate, vertical, only, scale, baro, alignment, gravity
        As in :func:`linerr.nav.simulate` (rates in Hz); a ``given`` alignment's initial errors
        are drawn per run.

    Returns
    -------
    MonteCarloJob

    Raises
    ------
    LinerrError
        Unknown algorithm, a selection that names no source, only / scale without a sensor set,
        a negative seed.
    """
    seed = _check_int("seed", seed, 0)
    _check_algorithm(algorithm)
    sset = None if _is_ideal(sensor_set) else _load_sensor_set(sensor_set)
    names: tuple[str, ...] = ()
    draw_only: tuple[str, ...] | None = None
    factors: dict[str, float] | None = None
    if sset is not None:
        names, factors = resolve_selection(sset, only, scale)
        # every source selected: the draw needs no pattern matching (the same values)
        draw_only = None if names == tuple(s.name for s in sset.sources) else names
    elif only is not None or scale is not None:
        raise LinerrError("only= / scale= need a sensor set; ideal sensors have no error sources")
    light = LightTrajectory.of(trajectory)
    loop_steps(light.sensor_rate, algorithm, nav_rate, output_rate)  # rates checked up front
    return MonteCarloJob(
        trajectory=light,
        sensors=sset,
        seed=seed,
        algorithm=algorithm,
        output_rate=float(output_rate),
        nav_rate=nav_rate,
        vertical=default_vertical(light.earth) if vertical is None else vertical,
        baro=baro,
        sources=names,
        only=only,
        scale=scale,
        draw_only=draw_only,
        draw_scale=factors,
        alignment=None if alignment is None or alignment.mode == "truth" else alignment,
        gravity=gravity,
    )


def _prepare(
    job: MonteCarloJob, run: int, truth: TruthSamples, block: LaneBlock, row: int
) -> PreparedRun:
    """Run ``run`` of ``job`` up to the navigator, its measured increments in ``block``'s row
    ``row``."""
    from linerr.sensors import make_draw

    rng = run_generator(job.seed, run)
    draw = None
    if job.sensors is not None:
        only = None if job.draw_only is None else list(job.draw_only)
        draw = make_draw(job.sensors, mode="random", rng=rng, only=only, scale=job.draw_scale)
    initial = None
    if job.alignment is not None and job.alignment.mode == "given":
        sig = job.alignment.init_tolerances()
        normals = rng.standard_normal(len(sig))
        initial = {k: v * float(z) for (k, v), z in zip(sig.items(), normals, strict=True)}
    # the baro bias and scale factor are random constants too (drawn after the sensor terms and
    # the alignment's initial errors)
    baro = None if job.baro is None else job.baro.random(rng)
    return prepare_run(
        job.trajectory,
        job.sensors,
        draw,
        algorithm=job.algorithm,
        rng=rng,
        output_rate=job.output_rate,
        nav_rate=job.nav_rate,
        vertical=job.vertical,
        baro=baro,
        alignment=job.alignment,
        initial=initial,
        gravity=job.gravity,
        truth=truth,
        out=block.row(row),
    )


_BLOCKS: dict[int, LaneBlock] = {}  # this process's lane block, reused chunk after chunk


def _lane_block(n_samples: int) -> LaneBlock:
    """The process's :class:`LaneBlock` for runs of ``n_samples`` (one kept: 69 MB for the
    30-min thesis mission, at most ``LANE_BLOCK_MAX_BYTES``; fresh memory would cost its page
    faults every chunk)."""
    block = _BLOCKS.get(n_samples)
    if block is None:
        _BLOCKS.clear()
        block = _BLOCKS[n_samples] = LaneBlock(n_samples)
    return block


def release_lane_block() -> None:
    """Free this process's lane block (:func:`monte_carlo` does when it returns)."""
    _BLOCKS.clear()


def _run_into(job: MonteCarloJob, i0: int, i1: int, out: FloatArray) -> None:
    """Run the runs ``[i0, i1)`` of a job into ``out[:, j, :]`` (``out`` (n_outputs, i1 - i0,
    n_time), any strides), with the truth sampled once for them and :data:`NAV_LANES` runs
    navigating together."""
    spn, npo, _ = loop_steps(
        job.trajectory.sensor_rate, job.algorithm, job.nav_rate, job.output_rate
    )
    truth = truth_samples(job.trajectory, spn, npo)  # the same for every run of the job
    block = _lane_block(int(np.shape(job.trajectory.delta_theta)[0]))
    for b0 in range(i0, i1, block.lanes):
        b1 = min(b0 + block.lanes, i1)
        runs = [_prepare(job, i, truth, block, i - b0) for i in range(b0, b1)]
        states = navigate([r.nav for r in runs], block)
        for j, (run, st) in enumerate(zip(runs, states, strict=True)):
            res = finish_run(run, st)
            for k, name in enumerate(OUTPUT_NAMES):
                out[k, b0 - i0 + j] = res.errors[name]


def run_chunk(job: MonteCarloJob, i0: int, i1: int, *, keep_runs: bool = True) -> MonteCarloChunk:
    """Run the runs ``[i0, i1)`` of a job and reduce them.

    Parameters
    ----------
    job : MonteCarloJob
        From :func:`make_job`.
    i0, i1 : int
        Run range, ``0 <= i0 < i1``.
    keep_runs : bool
        Return the per-run histories too.

    Returns
    -------
    MonteCarloChunk
        Count, mean and M2 (two-pass) per output and time; the histories when kept.

    Raises
    ------
    LinerrError
        An empty or negative range, and every error :func:`linerr.nav.simulate` raises.
    """
    if not (isinstance(i0, int | np.integer) and isinstance(i1, int | np.integer)) or not (
        0 <= i0 < i1
    ):
        raise LinerrError(
            f"run_chunk range [{i0!r}, {i1!r}) is not allowed; it needs integers 0 <= i0 < i1"
        )
    data = np.empty((int(i1) - int(i0), len(OUTPUT_NAMES), job.n_instants))
    _run_into(job, int(i0), int(i1), data.transpose(1, 0, 2))
    mean = data.mean(axis=0)
    m2 = ((data - mean) ** 2).sum(axis=0)
    return MonteCarloChunk(
        i0=int(i0), i1=int(i1), mean=mean, m2=m2, runs=data if keep_runs else None
    )


# ------------------------------------------------------------------------------- local pool
_HISTORIES: dict[str, FloatArray] = {}  # a pool's shared history block, inherited by its workers


def _pool_chunk(job: MonteCarloJob, task: tuple[int, int]) -> tuple[int, int]:  # in a worker
    i0, i1 = task
    _run_into(job, i0, i1, _HISTORIES["block"][:, i0:i1, :])
    return i0, i1


def _chunk_with_runs(job: MonteCarloJob, task: tuple[int, int]) -> MonteCarloChunk:  # worker
    return run_chunk(job, task[0], task[1])


def _chunks(n_runs: int, chunk_size: int) -> list[tuple[int, int]]:
    return [(i, min(i + chunk_size, n_runs)) for i in range(0, n_runs, chunk_size)]


_GUIDED_SHARE = 8  # a guided task takes 1/(8 workers) of the runs still to do,
_GUIDED_MIN = 2  # and at least 2 runs (a task costs about 1 ms beside its runs)


def _guided_chunks(n_runs: int, workers: int) -> list[tuple[int, int]]:
    """Chunks that shrink as the runs run out (guided scheduling): the first about an eighth of
    a worker's share (progress shows within about a second), rounded to whole batches of
    :data:`NAV_LANES` runs (which navigate together) while there are batches to give, then a
    few runs, so the workers finish within a couple of runs of each other instead of within a
    fixed chunk."""
    out = []
    i = 0
    while i < n_runs:
        size = max(_GUIDED_MIN, math.ceil((n_runs - i) / (_GUIDED_SHARE * workers)))
        if n_runs - i >= workers * NAV_LANES:
            size = NAV_LANES * math.ceil(size / NAV_LANES)
        out.append((i, min(i + size, n_runs)))
        i += size
    return out


def _history_block(n_runs: int, n_time: int, shared: bool) -> FloatArray:
    """The (n_outputs, n_runs, n_time) array the runs are written into: with ``shared``, in an
    anonymous shared mapping that forked workers write into directly (the histories never go
    through a pipe: 190 MB for 1,000 thesis runs)."""
    shape = (len(OUTPUT_NAMES), n_runs, n_time)
    if not shared:
        return np.empty(shape)
    nbytes = max(8 * math.prod(shape), 1)
    return np.frombuffer(mmap.mmap(-1, nbytes), dtype=np.float64, count=math.prod(shape)).reshape(
        shape
    )


def _run_local(
    job: MonteCarloJob,
    ranges: list[tuple[int, int]],
    workers: int,
    block: FloatArray,
    collect: Callable[[int, int], None],
) -> None:
    """Run the chunks into ``block`` in this process (``workers == 1``) or on a process pool
    (``block`` then shared with the workers: :func:`_history_block`)."""
    if workers == 1:
        for i0, i1 in ranges:
            _run_into(job, i0, i1, block[:, i0:i1, :])
            collect(i0, i1)
        return
    _HISTORIES["block"] = block  # before the pool forks its workers
    try:
        for _, (i0, i1) in pool_map(_pool_chunk, job, ranges, workers):
            collect(i0, i1)
    finally:
        _HISTORIES.clear()


def monte_carlo(
    trajectory: TrajectoryLike,
    sensor_set: Any,
    n_runs: int,
    *,
    seed: int | None,
    algorithm: str = "thesis",
    workers: int = DEFAULT_WORKERS,
    progress: ProgressCallback | None = None,
    output_rate: float = 1.0,
    nav_rate: float | None = None,
    vertical: VerticalChannel | None = None,
    only: str | Sequence[str] | None = None,
    scale: float | Mapping[str, float] | None = None,
    baro: BaroErrors | None = None,
    chunk_size: int | None = None,
    alignment: Any = None,
    gravity: Any = None,
) -> MonteCarloResult:
    """Many nonlinear runs with random sensor-error draws, on a local process pool.

    Parameters
    ----------
    trajectory : Trajectory
    sensor_set : SensorSet, str or dict
        Constant terms are drawn N(0, tolerance^2); noise terms are on.
    n_runs : int
        Number of runs (>= 1).
    seed : int or None
        Root seed (``None``: fresh entropy, not reproducible).
    algorithm : {"thesis", "exact", "thesis-literal"}
    workers : int
        Processes (>= 1; 1 runs in the calling process). Default :data:`DEFAULT_WORKERS`.
    progress : callable, optional
        ``progress(done, total)`` after every chunk of runs.
    output_rate, nav_rate, vertical, only, scale, baro, gravity
        As in :func:`linerr.nav.simulate`.
    alignment : linerr.alignment.Alignment, optional
        As in :func:`make_job`.
    chunk_size : int, optional
        Runs per task (default: guided, tasks that shrink from an eighth of a worker's share
        of the runs to 2 runs, so the workers finish within a couple of runs of each other; a
        task costs about 1 ms beside its runs).

    Returns
    -------
    MonteCarloResult
        ``histories[name]`` of shape ``(n_runs, n_time)`` (SI), sample ``mean`` and ``std``;
        the same bit for bit for any ``workers`` and ``chunk_size``.

    Raises
    ------
    LinerrError
        ``n_runs < 1``, ``workers < 1``, and every error :func:`simulate` raises.
    """
    n_runs = _check_int("n_runs", n_runs, 1)
    workers = _check_int("workers", workers, 1)
    if seed is None:
        entropy = np.random.SeedSequence().entropy
        assert isinstance(entropy, int)
        seed = entropy
    job = make_job(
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
    w = min(workers, n_runs)
    if chunk_size is None:
        ranges = _guided_chunks(n_runs, w)
    else:
        ranges = _chunks(n_runs, _check_int("chunk_size", chunk_size, 1))

    # pool workers write their runs straight into one shared block (fork); elsewhere the chunks
    # come back by pipe
    shared = w > 1 and pool_start_method() == "fork"
    block = _history_block(n_runs, job.n_instants, shared)
    done = 0

    def collect(i0: int, i1: int) -> None:
        nonlocal done
        done += i1 - i0
        if progress is not None:
            progress(done, n_runs)

    try:
        if shared or w == 1:
            _run_local(job, ranges, w, block, collect)
        else:
            for _, chunk in pool_map(_chunk_with_runs, job, ranges, w):
                assert chunk.runs is not None
                block[:, chunk.i0 : chunk.i1, :] = chunk.runs.transpose(1, 0, 2)
                collect(chunk.i0, chunk.i1)
    finally:
        release_lane_block()  # the runs of this process, if any (workers' go with them)
    # the block frozen, and one contiguous (n_runs, n_time) view of it per output handed to the
    # result: no copy (190 MB for 1,000 thesis runs), and no array can write into them
    frozen: Any = block
    while isinstance(frozen, np.ndarray):  # the block and the flat array it reshapes
        frozen.flags.writeable = False
        frozen = frozen.base
    histories = {name: block[k] for k, name in enumerate(OUTPUT_NAMES)}
    time_s = np.arange(job.n_instants) / float(output_rate)
    mean = {k: v.mean(axis=0) for k, v in histories.items()}
    if n_runs > 1:
        std = {k: v.std(axis=0, ddof=1) for k, v in histories.items()}
    else:
        std = {k: np.zeros_like(v[0]) for k, v in histories.items()}
    idx = np.arange(job.n_instants) * job.output_step
    return MonteCarloResult(
        time_s=time_s,
        histories=histories,
        mean=mean,
        std=std,
        n_runs=n_runs,
        seed=seed,
        algorithm=algorithm,
        sources=job.sources,
        truth_lat=job.trajectory.lat[idx],
        truth_alt=job.trajectory.alt[idx],
        earth=job.trajectory.earth,
    )
