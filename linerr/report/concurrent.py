"""Sections computed concurrently: the heavy, independent ones on the process pool while this
process builds the others and draws their figures.

``linerr report`` is CPU-bound on two cores: the Monte Carlo (200 nonlinear runs), the
allocation that reuses it, the second answer that reuses the allocation, the validation suite
and the structural study take most of the computing, and none of them reads what the first
sections write. After the shared trajectory and budget are built, :func:`start_groups` hands
each group of :data:`CONCURRENT_GROUPS` to one worker of :func:`linerr.pool.pool_map` (forked:
each worker starts from this process's state and builds its sections in their usual order,
with one process each, so every number is the same as in one process), and returns at once;
this process meanwhile builds the other sections and, while it waits, draws the figures
recorded so far. :meth:`Groups.merge` then folds each worker's sections, numbers, histories,
figure jobs and progress lines back into the context in the report's order, so the report (and
its JSON, key order included) is what the serial build writes; a worker's cached runs stay
there (they do not pickle), so every section that reads them is in its group.

The pool is forked from a helper thread that only collects results; this process waits until
every worker exists before it goes on, so no fork happens while it is busy. Where processes
cannot be forked the report is built serially (the context does not pickle).
"""

from __future__ import annotations

import multiprocessing as mp
import threading
import time as _time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from linerr.report.context import Context
from linerr.report.document import Section

__all__ = [
    "CONCURRENT_GROUPS",
    "WHATIF_STEP",
    "Background",
    "GroupResult",
    "Groups",
    "merge_data",
    "start_groups",
]

#: Section groups each built in one pool worker, in the report's order within a group; a group
#: reads only the shared trajectory and budget and what its own sections cache (the
#: allocation reuses the Monte Carlo, the second answer the allocation). The first group is
#: the longest (the 200-run Monte Carlo on one core).
CONCURRENT_GROUPS: tuple[tuple[str, ...], ...] = (
    ("monte carlo", "allocation", "second answer", "summary", "what-if page"),
    ("validation suite", "structure"),
)

#: The step of a group that writes ``what-if.html`` (it needs the allocation, which stays in
#: its worker: a solved allocation holds the convex solver and does not pickle).
WHATIF_STEP = "what-if page"

_FORK_WAIT_S = 60.0  # s, the longest wait for the pool's workers to exist
_POLL_S = 0.002  # s


@dataclass
class GroupResult:
    """What one worker built: its sections and its changes to the context.

    Attributes
    ----------
    sections : list of (str, Section)
        Section name and section, in the report's order.
    timings : list of (str, float)
        Section name and wall time (s) in the worker.
    data, histories : dict
        The worker's numbers and plotted histories (the context's were empty when it started).
        Its cached runs stay there (they do not pickle): every section that reads them is in
        its group.
    figure_jobs : list
        Figures its sections recorded (drawn by the caller).
    messages : list of str
        Progress lines, sent on by the caller.
    steps : list of str
        The other steps done (:data:`WHATIF_STEP`).
    origin : dict
        Top-level key of ``data`` -> the section that wrote it first.
    """

    sections: list[tuple[str, Section]] = field(default_factory=list)
    timings: list[tuple[str, float]] = field(default_factory=list)
    data: dict[str, Any] = field(default_factory=dict)
    histories: dict[str, Any] = field(default_factory=dict)
    figure_jobs: list[Any] = field(default_factory=list)
    messages: list[str] = field(default_factory=list)
    steps: list[str] = field(default_factory=list)
    origin: dict[str, str] = field(default_factory=dict)


BuildOne = Callable[[Context, str], Section | None]


def _run_group(shared: tuple[Context, BuildOne], names: tuple[str, ...]) -> GroupResult:
    """Build the sections ``names`` in a pool worker (one process each)."""
    ctx, build_one = shared
    out = GroupResult()
    n_jobs, known = len(ctx.figure_jobs), set(ctx.histories)
    if ctx.data:  # the workers start before any section has written a number
        raise RuntimeError(f"concurrent sections started after {sorted(ctx.data)}")
    ctx.progress = out.messages.append
    ctx.workers = 1  # the Monte Carlo: the same runs, bit for bit, on this one process
    for name in names:
        t0 = _time.perf_counter()
        if name == WHATIF_STEP:
            from linerr.report.whatif import write_whatif

            write_whatif(ctx, ctx.folder / "what-if.html")
            out.steps.append(name)
            out.timings.append((name, _time.perf_counter() - t0))
            continue
        before = set(ctx.data)
        sec = build_one(ctx, name)
        out.origin.update({k: name for k in ctx.data if k not in before})
        if sec is not None:
            out.sections.append((name, sec))
            out.timings.append((name, _time.perf_counter() - t0))
    out.data = ctx.data
    out.histories = {k: v for k, v in ctx.histories.items() if k not in known}
    out.figure_jobs = ctx.figure_jobs[n_jobs:]
    return out


def merge_data(into: dict[str, Any], new: dict[str, Any]) -> None:
    """Fold ``new`` into ``into``: nested dicts merged key by key (new keys appended), other
    values replaced.

    Parameters
    ----------
    into : dict
        Changed in place.
    new : dict
    """
    for key, value in new.items():
        if isinstance(value, dict) and isinstance(into.get(key), dict):
            merge_data(into[key], value)
        else:
            into[key] = value


class Background:
    """``pool_map(fn, shared, tasks, workers)`` collected by a helper thread, so the caller goes
    on with other work; it returns once every worker exists (the pool forks in the helper
    thread, and this process forks nothing while it is busy).

    Parameters
    ----------
    fn, shared, tasks, workers
        As in :func:`linerr.pool.pool_map`.
    name : str
        The helper thread's name.
    """

    def __init__(
        self,
        fn: Callable[[Any, Any], Any],
        shared: Any,
        tasks: list[Any],
        workers: int,
        name: str,
    ) -> None:
        self.results: dict[int, Any] = {}
        self._error: BaseException | None = None
        self._stopping = threading.Event()
        before = {p.pid for p in mp.active_children()}
        self._thread = threading.Thread(
            target=self._collect, args=(fn, shared, tasks, workers), name=name, daemon=True
        )
        self._thread.start()
        want = min(len(tasks), max(int(workers), 1))
        t_end = _time.perf_counter() + _FORK_WAIT_S
        self._pids: set[int] = set()
        while self._thread.is_alive() and _time.perf_counter() < t_end:
            self._pids = {int(p.pid) for p in mp.active_children() if p.pid is not None} - before
            if len(self._pids) >= want:
                break
            _time.sleep(_POLL_S)

    def _collect(
        self, fn: Callable[[Any, Any], Any], shared: Any, tasks: list[Any], workers: int
    ) -> None:
        from linerr.pool import pool_map

        try:
            for pos, res in pool_map(fn, shared, tasks, workers):
                self.results[pos] = res
                if self._stopping.is_set():
                    break
        except BaseException as exc:  # re-raised by join() in the calling thread
            if not self._stopping.is_set():
                self._error = exc

    def running(self) -> bool:
        """Whether a worker is still busy."""
        return self._thread.is_alive()

    def join(self) -> dict[int, Any]:
        """Wait for every task.

        Returns
        -------
        dict
            Task position -> result.

        Raises
        ------
        Exception
            What a task raised.
        """
        self._thread.join()
        if self._error is not None:
            raise self._error
        return self.results

    def stop(self) -> None:
        """End the workers now (the build failed or was interrupted) and wait for the thread."""
        self._stopping.set()
        for proc in mp.active_children():
            if proc.pid in self._pids:
                proc.terminate()
        self._thread.join(timeout=5.0)


class Groups:
    """The running groups (:class:`Background` tasks): :meth:`running`, :meth:`merge`,
    :meth:`stop`."""

    def __init__(self, ctx: Context, build_one: BuildOne, groups: list[tuple[str, ...]]) -> None:
        self.names = [n for g in groups for n in g]
        #: The non-section steps the workers did (name -> s), e.g. :data:`WHATIF_STEP`.
        self.steps_done: dict[str, float] = {}
        #: Top-level key of ``ctx.data`` -> the section that wrote it first.
        self.origin: dict[str, str] = {}
        self._groups = groups
        self._bg = Background(
            _run_group, (ctx, build_one), groups, ctx.workers, "linerr-report-groups"
        )

    def running(self) -> bool:
        """Whether a worker is still building."""
        return self._bg.running()

    def merge(self, ctx: Context) -> dict[str, tuple[Section, float]]:
        """Wait for every group and fold its changes into ``ctx``, group by group.

        Returns
        -------
        dict
            Section name -> (section, wall time in its worker, s), for the sections that apply.

        Raises
        ------
        Exception
            What a worker raised (a required section's failure).
        """
        results = self._bg.join()
        out: dict[str, tuple[Section, float]] = {}
        for pos in range(len(self._groups)):
            res = results[pos]
            for line in res.messages:
                if ctx.progress is not None:
                    ctx.progress(line)
            merge_data(ctx.data, res.data)
            ctx.histories.update(res.histories)
            ctx.figure_jobs.extend(res.figure_jobs)
            seconds = dict(res.timings)
            out.update({n: (sec, seconds[n]) for n, sec in res.sections})
            self.steps_done.update({n: seconds[n] for n in res.steps})
            self.origin.update(res.origin)
        return out

    def stop(self) -> None:
        """End the workers now (the build failed or was interrupted)."""
        self._bg.stop()


def start_groups(ctx: Context, build_one: BuildOne, names: set[str]) -> Groups | None:
    """Start the :data:`CONCURRENT_GROUPS` sections that are in ``names``, or None when there
    is nothing to run concurrently (``ctx.workers`` below 2, no such section).

    Parameters
    ----------
    ctx : Context
        After the shared trajectory and budget, before any section.
    build_one : callable
        ``build_one(ctx, name) -> Section or None`` (None: the section does not apply).
    names : set of str
        The report's sections.

    Returns
    -------
    Groups or None
        None also where processes cannot be forked (the context is not picklable).
    """
    if ctx.workers < 2 or "fork" not in mp.get_all_start_methods():
        return None
    names = set(names) | {WHATIF_STEP}
    groups = [g for g in (tuple(n for n in grp if n in names) for grp in CONCURRENT_GROUPS) if g]
    if not groups:
        return None
    return Groups(ctx, build_one, groups)
