"""Deferred figure rendering: sections describe their figures, the report draws them at the end
on the process pool (:func:`linerr.pool.pool_map`), two at a time on two cores.

Drawing a nine-panel figure at 150 dpi costs most of a second of matplotlib's Python-level
work, and a report has about twenty; the numbers do not depend on the drawing, so sections
record ``(plot function, arguments, file name)`` and go on, and :func:`render_figures` draws
them all in parallel once the sections are done. A plot function and its arguments must be
picklable (module-level function, numpy arrays, dataclasses).
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

__all__ = ["FigureJob", "draw_one", "render_figures", "start_figures"]


@dataclass(frozen=True)
class FigureJob:
    """One figure to draw: ``module.function(*args, **kwargs)`` saved as ``NAME.png``."""

    module: str
    function: str
    name: str
    args: tuple[Any, ...] = ()
    kwargs: dict[str, Any] = field(default_factory=dict)
    colors: int | None = None

    @classmethod
    def of(
        cls, fn: Callable[..., Any], name: str, *args: Any, colors: int | None = None, **kwargs: Any
    ) -> FigureJob:
        """A job for the module-level plot function ``fn``."""
        return cls(fn.__module__, fn.__name__, name, tuple(args), dict(kwargs), colors)


Recycled = dict[int, Any]
"""Per process: panel count -> the last error-grid figure drawn there, which the next one with
as many panels reuses (:func:`linerr.report.figures.plot_error_grid`: a quarter less
drawing, the same pixels)."""


def _draw(shared: tuple[Path, bool, Recycled], job: FigureJob) -> str:
    """Draw and save one job (in a pool worker, or in the calling process)."""
    from linerr.report.figures import GRID_OUTPUTS, PNG_COLORS, plot_error_grid, save_figure

    folder, svg, recycled = shared
    fn = getattr(importlib.import_module(job.module), job.function)
    kwargs = dict(job.kwargs)
    key = None
    if fn is plot_error_grid and kwargs.get("fig") is None:
        key = len(kwargs.get("outputs", GRID_OUTPUTS))
        kwargs["fig"] = recycled.get(key)
    fig = fn(*job.args, **kwargs)
    save_figure(fig, folder, job.name, svg=svg, colors=job.colors or PNG_COLORS)
    if key is not None:
        recycled[key] = fig
    return job.name


def draw_one(job: FigureJob, folder: Path, *, svg: bool, recycled: Recycled | None = None) -> str:
    """Draw and save one job in the calling process.

    Parameters
    ----------
    job : FigureJob
    folder : Path
    svg : bool
        Also write the SVG.
    recycled : dict, optional
        Figures to reuse, kept across calls by the caller (:data:`Recycled`).

    Returns
    -------
    str
        Its name.
    """
    return _draw((folder, svg, {} if recycled is None else recycled), job)


def render_figures(jobs: list[FigureJob], folder: Path, *, svg: bool, workers: int) -> list[str]:
    """Draw every job into ``folder`` (PNG, and SVG with ``svg``) on ``workers`` processes.

    Parameters
    ----------
    jobs : list of FigureJob
    folder : Path
    svg : bool
    workers : int
        Processes (1: in the calling process).

    Returns
    -------
    list of str
        The names drawn, in completion order.
    """
    recycled: Recycled = {}  # each pool worker has its own copy
    if workers <= 1 or len(jobs) <= 1:
        return [_draw((folder, svg, recycled), job) for job in jobs]
    from linerr.pool import pool_map

    return [name for _, name in pool_map(_draw, (folder, svg, recycled), jobs, workers)]


def start_figures(jobs: list[FigureJob], folder: Path, *, svg: bool, workers: int) -> Any:
    """Start drawing every job on ``workers`` processes and return at once (the caller writes
    the pages meanwhile); None when there is nothing to draw concurrently (one worker, at most
    one job: draw them with :func:`render_figures`).

    Parameters
    ----------
    jobs : list of FigureJob
    folder : Path
    svg : bool
    workers : int

    Returns
    -------
    linerr.report.concurrent.Background or None
        ``join()`` waits for the figures (and re-raises a failure).
    """
    if workers <= 1 or len(jobs) <= 1:
        return None
    from linerr.report.concurrent import Background

    recycled: Recycled = {}
    return Background(_draw, (folder, svg, recycled), jobs, workers, "linerr-report-figures")
