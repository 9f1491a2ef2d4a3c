"""Scale-out: chunked Monte Carlo and trade studies on a local pool or a Dask cluster.

Public API
----------
::

    monte_carlo(trajectory, sensor_set, n_runs, *, seed, scheduler=None, workers=None,
                chunk_size=None, store=None, resume=False, keep_histories=None, ...)
        -> ChunkedMonteCarloResult (.mean, .std, .histories, .as_nav_result(), .to_dict(units))
    sweep(sensor_sets, profiles, limit_sets, *, scheduler=None, store=None, resume=False,
          linear_model=None, ...) -> SweepResult (.table (pyarrow), .rows, .to_dict())
    open_backend(scheduler=None, *, workers=None) -> Backend (.run(fn, shared, tasks), .close())
    ChunkStore(path, *, kind, params, n_chunks, resume=False): one Parquet file per finished chunk.

``scheduler``: None / "processes" (local process pool, the default), "inprocess", "local" (a new
Dask LocalCluster on loopback), "tcp://HOST:PORT" (an existing Dask cluster) or a
``distributed.Client``. Dask and pyarrow are the optional extra ``linerr[distributed]`` and are
imported only when used. See docs/scaleout.md.
"""

from __future__ import annotations

from linerr.scaleout.executor import (
    SCHEDULER_NAMES,
    Backend,
    DaskBackend,
    InProcessBackend,
    ProcessBackend,
    check_scheduler,
    is_address,
    open_backend,
)
from linerr.scaleout.linear import budget_case
from linerr.scaleout.montecarlo import (
    HISTORY_MEMORY_LIMIT,
    ChunkedMonteCarloResult,
    chunk_ranges,
    default_chunk_size,
    merge_moments,
    monte_carlo,
    run_generator,
    run_seed,
)
from linerr.scaleout.store import STORE_FORMAT, ChunkStore, params_hash
from linerr.scaleout.sweep import (
    SWEEP_COLUMNS,
    LinearCase,
    LinearModel,
    SweepOptions,
    SweepResult,
    spec_margin,
    sweep,
)

__all__ = [
    "HISTORY_MEMORY_LIMIT",
    "SCHEDULER_NAMES",
    "STORE_FORMAT",
    "SWEEP_COLUMNS",
    "Backend",
    "ChunkStore",
    "ChunkedMonteCarloResult",
    "DaskBackend",
    "InProcessBackend",
    "LinearCase",
    "LinearModel",
    "ProcessBackend",
    "SweepOptions",
    "SweepResult",
    "budget_case",
    "check_scheduler",
    "chunk_ranges",
    "default_chunk_size",
    "is_address",
    "merge_moments",
    "monte_carlo",
    "open_backend",
    "params_hash",
    "run_generator",
    "run_seed",
    "spec_margin",
    "sweep",
]
