"""Options and helpers shared by several commands (parsing, early checks, tables, progress)."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import click

from linerr.cli.app import (
    State,
)
from linerr.errors import LinerrError


# ----------------------------------------------------------------------------------- helpers
def note_cut(sc: Any, duration: float | None) -> None:
    """Say so on stderr when the flight length cuts a segment of the profile short."""
    from linerr.profile import segment_cut

    text = segment_cut(sc.profile(), duration)
    if text is not None and not State.quiet:
        click.echo(f"linerr: note: {text}", err=True)


duration_option = click.option(
    "--duration",
    metavar="TIME",
    help='Flight length with its unit ("84 min", "5040 s"); default: the scenario\'s.',
)


def parse_duration(text: str | None) -> float | None:
    if text is None:
        return None
    from linerr.units import parse_quantity

    value = parse_quantity(text, "time", field="--duration")
    if not value > 0.0:
        raise LinerrError(f'--duration: must be positive, got "{text}"')
    return value


def check_outputs(
    *,
    json_path: Path | None = None,
    figures: tuple[tuple[str, Path | None], ...] = (),
    scheduler: str | None = None,
) -> None:
    """Check output paths and the scheduler before anything is computed (exit 2 if refused)."""
    if json_path is not None:
        from linerr.fileio import check_output_file

        check_output_file(json_path, field="--json")
    for option, path in figures:
        if path is not None:
            from linerr.fileio import check_figure_path

            check_figure_path(path, field=option)
    if scheduler is not None:
        from linerr.scaleout.executor import check_scheduler

        check_scheduler(scheduler)


force_option = click.option(
    "--force",
    is_flag=True,
    help="Write into a folder that holds files linerr did not write (they are kept; without "
    "--force such a folder is refused).",
)


def progress_bar(label: str) -> Any:
    """A rich progress bar (a context manager with a ``callback(done, total)``), or a no-op."""
    from contextlib import nullcontext

    if State.quiet:
        return nullcontext(None)
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TimeRemainingColumn

    class _Bar:
        def __enter__(self) -> Callable[[int, int], None]:
            self.progress = Progress(
                f"[bold]{label}",
                BarColumn(),
                MofNCompleteColumn(),
                TimeRemainingColumn(),
                transient=False,
            )
            self.progress.__enter__()
            self.task = self.progress.add_task(label, total=None)

            def callback(done: int, total: int) -> None:
                self.progress.update(self.task, completed=done, total=total)

            return callback

        def __exit__(self, *exc: object) -> None:
            self.progress.__exit__(None, None, None)

    return _Bar()


def _unstyled_stdout() -> bool:
    """Whether rich would print to ``sys.stdout`` without any style or box substitution.

    That is: not Windows (legacy consoles get narrower, safer boxes), no ``FORCE_COLOR`` or
    ``TTY_COMPATIBLE`` (rich's overrides of the terminal test), not under IPython or Jupyter,
    a UTF-8 stream that is not rich's own redirection of a live display, and not a terminal.
    Any doubt answers False, and rich prints the table.
    """
    import builtins
    import os
    import sys

    if sys.platform == "win32" or hasattr(builtins, "get_ipython"):
        return False
    if "FORCE_COLOR" in os.environ or "TTY_COMPATIBLE" in os.environ:
        return False
    stream = sys.stdout
    if stream is None or hasattr(stream, "rich_proxied_file"):
        return False
    encoding = (getattr(stream, "encoding", "utf-8") or "utf-8").lower()
    if not encoding.startswith("utf"):
        return False
    try:
        return not stream.isatty()
    except (AttributeError, ValueError):
        return False


def print_table(title: str, columns: list[str], rows: list[list[str]]) -> None:
    """Print a table: a left-justified title, the first column left-justified, the others
    right-justified, every cell read whole (never wrapped or cut).

    Parameters
    ----------
    title : str
        Title above the table, wrapped to the table's width.
    columns : list of str
        Column headers (plain text: ``"[deg]"`` is a unit, not a rich style tag).
    rows : list of list of str
        Cells, one per column.

    Notes
    -----
    Into a pipe or a file the table is plain text, drawn by :mod:`linerr.cli.table` (the same
    bytes rich draws, without importing rich); in a terminal, or for text that module does not
    draw, rich prints it with its styles.
    """
    if State.quiet:
        return
    if _unstyled_stdout():
        from linerr.cli.table import render_plain

        text = render_plain(title, columns, rows)
        if text is not None:
            import sys

            sys.stdout.write(text)
            sys.stdout.flush()
            return
    print_rich_table(title, columns, rows)


def print_rich_table(title: str, columns: list[str], rows: list[list[str]]) -> None:
    """Print the table of :func:`print_table` with rich, whatever the output is."""
    import shutil

    from rich.console import Console
    from rich.markup import escape
    from rich.table import Table

    # Plain text, not rich markup: "[deg]" in a header is a unit, not a style tag. Cells never
    # wrap or cut: a name like "horizontal_position" is read whole.
    table = Table(title=escape(title), title_justify="left")
    for i, col in enumerate(columns):
        table.add_column(
            escape(col), justify="left" if i == 0 else "right", no_wrap=True, overflow="fold"
        )
    for row in rows:
        table.add_row(*(escape(cell) for cell in row))
    # Tables are read whole: as wide as their longest cells need, whatever the terminal says.
    needed = (
        sum(max(len(c) for c in [col, *(r[i] for r in rows)]) + 3 for i, col in enumerate(columns))
        + 1
    )
    width = max(shutil.get_terminal_size((160, 24)).columns, needed, len(title))
    Console(width=width, soft_wrap=False).print(table)


scheduler_option = click.option(
    "--scheduler",
    default=None,
    metavar="SCHED",
    help="processes (local pool, default), inprocess, local (a Dask LocalCluster) or "
    "tcp://HOST:PORT (an existing Dask cluster; pip install linerr[distributed]).",
)
workers_option = click.option(
    "--workers", type=int, default=None, help="Local worker processes (pool or LocalCluster)."
)
store_option = click.option(
    "--store",
    type=click.Path(file_okay=False, path_type=Path),
    default=None,
    help="Study folder: one Parquet file per finished chunk, kept if interrupted.",
)
resume_option = click.option(
    "--resume", is_flag=True, help="Complete the study in --store; finished chunks are kept."
)
