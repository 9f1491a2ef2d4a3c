"""The local process pool every parallel job runs on: map a task function, stop at once.

:func:`pool_map` is the one process pool of linerr (the Monte Carlo of :mod:`linerr.nav` and the
``processes`` backend of :mod:`linerr.scaleout` both run on it). The shared job is handed to each
worker once (inherited copy-on-write with ``fork`` where the platform has it), every task is
small, and results come back in completion order with their position.

A worker whose parent is gone (stopped by SIGKILL, which leaves no one to stop the workers) ends
itself within half a second. Interrupts: workers ignore SIGINT (Ctrl-C reaches the whole process
group; only the parent answers it). In the parent, Ctrl-C is deferred to a safe point of the
loop (at most 0.1 s later), because a KeyboardInterrupt inside ``concurrent.futures.wait`` can
leave a future's lock held and hang the interpreter's exit. When the caller stops early (an
exception, Ctrl-C, leaving the iteration) the tasks not started are cancelled and the workers
are terminated at once instead of finishing the chunks they hold. At most two tasks per worker
are submitted at a time, so waiting stays cheap with thousands of chunks.
"""

from __future__ import annotations

import itertools
import multiprocessing as mp
import os
import signal
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from contextlib import contextmanager
from typing import Any

__all__ = ["pool_map", "pool_start_method"]

_SHARED: dict[str, Any] = {}


_PARENT_POLL_S = 0.5  # s, how often a worker looks whether its parent is still there


def _exit_with_parent(parent: int) -> None:  # pragma: no cover - runs in a pool worker
    """A worker's watch thread: end the worker at once when its parent process is gone.

    A parent stopped by SIGKILL (or the out-of-memory killer) cannot stop its workers, and a
    worker waiting for its next task would wait forever: it holds both ends of the task pipe
    itself, so it never reads end-of-file. Its parent process id then changes (the orphan is
    adopted), which this thread sees within :data:`_PARENT_POLL_S`.
    """
    while True:
        time.sleep(_PARENT_POLL_S)
        if os.getppid() != parent:
            os._exit(1)


def _init_worker(shared: Any, parent: int) -> None:  # pragma: no cover - in a pool worker
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    threading.Thread(
        target=_exit_with_parent, args=(parent,), name="linerr-parent-watch", daemon=True
    ).start()
    _SHARED["job"] = shared


def _call(fn: Callable[[Any, Any], Any], task: Any) -> Any:  # pragma: no cover - in a worker
    return fn(_SHARED["job"], task)


def _terminate(pool: ProcessPoolExecutor) -> None:
    """Stop a pool now: cancel what has not started and end the worker processes."""
    # no public API before Python 3.14; shutdown() forgets the processes, so take them first
    processes = dict(getattr(pool, "_processes", None) or {})
    pool.shutdown(wait=False, cancel_futures=True)
    for proc in processes.values():
        if proc.is_alive():
            proc.terminate()
    for proc in processes.values():
        proc.join(timeout=1.0)
        if proc.is_alive():
            proc.kill()


def pool_start_method() -> str:
    """How :func:`pool_map` starts its workers: ``"fork"`` where the platform has it (the
    workers inherit the parent's memory, shared mappings included), else ``"spawn"``."""
    return "fork" if "fork" in mp.get_all_start_methods() else "spawn"


def pool_map(
    fn: Callable[[Any, Any], Any], shared: Any, tasks: Sequence[Any], workers: int
) -> Iterator[tuple[int, Any]]:
    """Run ``fn(shared, task)`` for every task on ``workers`` processes.

    Parameters
    ----------
    fn : callable
        Module-level function ``fn(shared, task) -> result`` (pickled by reference).
    shared : object
        Data every task reads, given to each worker once.
    tasks : sequence
        Small, picklable task descriptions.
    workers : int
        Processes, >= 1 (at most one per task is started).

    Yields
    ------
    position : int
        Index of the task in ``tasks``.
    result : object
        What ``fn`` returned; an exception raised by ``fn`` is re-raised here.
    """
    if not tasks:
        return
    ctx = mp.get_context(pool_start_method())
    n_workers = min(workers, len(tasks))
    pool = ProcessPoolExecutor(
        max_workers=n_workers,
        mp_context=ctx,
        initializer=_init_worker,
        initargs=(shared, os.getpid()),
    )
    with _deferred_interrupt() as interrupted:
        completed = False
        try:
            queue = iter(enumerate(tasks))
            pending: dict[Future[Any], int] = {}

            def submit(n: int) -> None:
                for pos, task in itertools.islice(queue, n):
                    pending[pool.submit(_call, fn, task)] = pos

            submit(_IN_FLIGHT_PER_WORKER * n_workers)  # a few each: wait() stays cheap
            while pending:
                finished, _ = wait(pending, timeout=_POLL_S, return_when=FIRST_COMPLETED)
                if interrupted.is_set():
                    raise KeyboardInterrupt
                submit(len(finished))
                for fut in finished:
                    pos = pending.pop(fut)
                    yield pos, fut.result()
            completed = True
        finally:
            if completed:
                pool.shutdown(wait=True)
            else:  # an interrupt, an error or an early exit: do not wait for running tasks
                _terminate(pool)


_IN_FLIGHT_PER_WORKER = 2
_POLL_S = 0.1  # s, how often the wait looks at a deferred Ctrl-C


@contextmanager
def _deferred_interrupt() -> Iterator[threading.Event]:
    """Turn Ctrl-C into a flag that the loop raises at a safe point.

    A KeyboardInterrupt raised anywhere inside ``concurrent.futures.wait`` can leave a future's
    lock held, after which the pool's manager thread (and so the interpreter's exit) hangs;
    here the signal only sets the flag and the loop raises between two waits. Outside the main
    thread (where no signal handler can be set) this is a plain flag that is never set.
    """
    flag = threading.Event()

    def handler(signum: int, frame: Any) -> None:
        flag.set()

    try:
        previous = signal.signal(signal.SIGINT, handler)
    except ValueError:  # not the main thread
        yield flag
        return
    try:
        yield flag
    finally:
        signal.signal(signal.SIGINT, previous)
