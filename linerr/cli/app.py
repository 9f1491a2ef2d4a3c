"""The ``linerr`` command group, its exit codes and the error handling every command shares."""

from __future__ import annotations

import functools
import os
import sys
from collections.abc import Callable
from typing import Any, TypeVar

import click

from linerr import __version__
from linerr.allocator import retain_freed_memory
from linerr.cli.collector import tune_collector
from linerr.errors import LinerrError

F = TypeVar("F", bound=Callable[..., Any])

EXIT_OK, EXIT_FAILURE, EXIT_BAD_INPUT = 0, 1, 2
EXIT_INTERRUPTED = 130  # 128 + SIGINT, as shells report it


def _quiet_shutdown() -> None:
    """After Ctrl-C: no log lines or tracebacks from clusters and pools that are closing, and no
    second interrupt while the interpreter joins their threads on the way out (it would print
    an "Exception ignored in: <module 'threading'>" traceback after the one line)."""
    import contextlib
    import logging
    import signal

    logging.disable(logging.CRITICAL)
    with contextlib.suppress(ValueError):  # not the main thread: nothing to protect
        signal.signal(signal.SIGINT, signal.SIG_IGN)


class State:
    """The global options of one invocation (``--debug``, ``--quiet``)."""

    debug = False
    quiet = False


def handle_errors(fn: F) -> F:
    """Turn library errors into messages and exit codes (2 bad input, 1 failure)."""

    @functools.wraps(fn)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        try:
            return fn(*args, **kwargs)
        except LinerrError as exc:
            if State.debug:
                raise
            click.echo(f"linerr: error: {exc}", err=True)
            sys.exit(EXIT_BAD_INPUT)
        except KeyboardInterrupt:
            # Workers ignore SIGINT and the backends stop them on the way out; one line here.
            if State.debug:
                raise
            _quiet_shutdown()
            click.echo("linerr: interrupted", err=True)
            sys.exit(EXIT_INTERRUPTED)
        except (click.exceptions.Exit, click.ClickException, SystemExit):
            raise
        except Exception as exc:  # the last line of defence of the CLI
            if State.debug:
                raise
            click.echo(f"linerr: failure: {type(exc).__name__}: {exc}", err=True)
            click.echo("linerr: rerun with --debug for the traceback", err=True)
            sys.exit(EXIT_FAILURE)

    return wrapper  # type: ignore[return-value]


def echo(text: str = "") -> None:
    """Print a line unless ``--quiet``."""
    if not State.quiet:
        click.echo(text)


scenario_argument = click.argument("scenario", required=False, metavar="[SCENARIO]")


def _print_version(ctx: click.Context, _param: click.Parameter, value: bool) -> None:
    """``--version``: the version and which form of the compiled kernels the commands run."""
    if not value or ctx.resilient_parsing:
        return
    from linerr._native import status

    kernels = status()
    form = (
        "compiled ahead of time (linerr._aot)"
        if kernels["compiled"]
        else f"numba, just in time: {kernels['reason']}"
    )
    click.echo(f"linerr, version {__version__}\nkernels: {form}")
    ctx.exit()


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.option(
    "--version",
    is_flag=True,
    expose_value=False,
    is_eager=True,
    callback=_print_version,
    help="Show the version and the compiled kernels' form, and exit.",
)
@click.option("--quiet", "-q", is_flag=True, help="Print only errors.")
@click.option("--debug", is_flag=True, help="Show the Python traceback of a failure.")
@click.pass_context
def main(ctx: click.Context, quiet: bool, debug: bool) -> None:
    """linerr: linear covariance and error analysis of strapdown inertial navigation.

    SCENARIO is a scenario TOML file or the name of a bundled scenario; every command uses the
    bundled scenario "thesis" (Reynolds 1979, F-4 tactical mission) when it is omitted.

    \b
    Examples:
      linerr scenario show thesis > my.toml
      linerr profile my.toml --plot profile.png
      linerr report
    """
    State.quiet = quiet
    State.debug = debug
    tune_collector(ctx)
    # Process-wide settings are the command line's, never the library's: freed heap memory
    # stays mapped for the next step (linerr.allocator), BLAS stays off the cores the command
    # parallelizes itself, and figures only go to files.
    retain_freed_memory()
    pin_blas_threads(ctx.invoked_subcommand)
    os.environ.setdefault("MPLBACKEND", "Agg")


BLAS_THREAD_VARIABLES = ("OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "BLIS_NUM_THREADS")
"""The environment variables that set the BLAS libraries' thread counts when numpy loads them."""

BLAS_BOUND_COMMANDS = frozenset({"validate"})
"""Commands whose heavy step is BLAS (the validation's bootstrap products): they keep the
library's own thread count."""


def pin_blas_threads(command: str | None) -> None:
    """One BLAS thread for a command that makes its own threads and processes.

    Set before numpy is first imported (the commands import it lazily), and only where the
    user has not set the variable. A budget or a report runs its own threads and process pools;
    a BLAS call with two threads leaves them spinning for a while after it returns, on the core
    the command's other thread needs (``linerr report`` 15.9 -> 14.7 s with one BLAS thread:
    ``python benchmarks/ab.py <checkout before> report_cli_process``, docs/performance.md). The
    commands of :data:`BLAS_BOUND_COMMANDS` keep the default.

    Parameters
    ----------
    command : str or None
        The subcommand about to run.
    """
    if command in BLAS_BOUND_COMMANDS:
        return
    for name in BLAS_THREAD_VARIABLES:
        os.environ.setdefault(name, "1")


def run() -> None:
    """Entry point that never shows a traceback for bad command-line usage."""
    main()
