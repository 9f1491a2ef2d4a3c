"""The cyclic garbage collector's settings for a command-line process.

A ``linerr`` command is a short process that imports numpy, scipy and linerr's modules (and
numba, where the compiled kernels are missing: :mod:`linerr._native`): some 10^5 objects that
live until it exits, and next to no cyclic garbage. With CPython's default
settings the collector walks those objects again and again while the command runs and once
more at exit (about 0.25 s of ``linerr budget``'s 1.6 s); the settings here spare that work.
Results never depend on them: reference counting frees objects as before.
"""

from __future__ import annotations

import atexit
import contextlib
import gc
from collections.abc import Iterator

import click

__all__ = ["GC_THRESHOLD0", "collector_paused", "tune_collector"]

GC_THRESHOLD0 = 2000
"""First-generation threshold of the cyclic garbage collector while a command runs: CPython
3.13's default (3.11 and 3.12 use 700). A command's imports and numba's first kernel load make
some 10^5 long-lived objects and almost no cyclic garbage; at 700 the collector walks them
again and again (about 0.05 s of a command that imports numba)."""

_exit_freeze_registered = False


def _freeze_at_exit() -> None:
    """Move every object to the collector's permanent generation (:func:`gc.freeze`).

    Registered with :mod:`atexit` by the command group: the interpreter's shutdown otherwise
    runs full collections over every object left (about 0.15 s once numba is loaded) to free
    memory the operating system takes back anyway. Reference counting still frees what it
    frees, and atexit handlers registered later (pools, clusters) have run already.
    """
    gc.freeze()


@contextlib.contextmanager
def collector_paused() -> Iterator[None]:
    """The cyclic garbage collector paused for a block that makes next to no cyclic garbage.

    ``linerr budget``'s imports and numba's set-up make ~10^5 objects that live as long as the
    process, and ``gc.collect()`` after each step finds 770 unreachable objects after the first
    trajectory (numba's set-up), none after a 10-hour one and 7 after the budget. Running, the
    collector would walk those objects again and again (~0.05 s of the command at CPython
    3.13's thresholds); reference counting frees everything else as usual. At the end the
    block's objects go to the oldest generation at once (:func:`gc.freeze` then
    :func:`gc.unfreeze`, two list splices), where the next full collection finds any garbage
    among them; otherwise the first young collection after the block would walk them all.
    The splice is skipped when the process had frozen objects of its own.
    """
    enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if gc.get_freeze_count() == 0:
            gc.freeze()
            gc.unfreeze()
        if enabled:
            gc.enable()


def tune_collector(ctx: click.Context) -> None:
    """The collector settings of a command, set by the command group.

    Parameters
    ----------
    ctx : click.Context
        The group's context: :data:`GC_THRESHOLD0` holds until it closes (after the command;
        then the previous threshold again, for in-process callers such as tests).
        :func:`_freeze_at_exit` is registered once per process.
    """
    global _exit_freeze_registered
    if not _exit_freeze_registered:
        atexit.register(_freeze_at_exit)
        _exit_freeze_registered = True
    first, second, third = gc.get_threshold()
    if 0 < first < GC_THRESHOLD0:
        gc.set_threshold(GC_THRESHOLD0, second, third)
        ctx.call_on_close(lambda: gc.set_threshold(first, second, third))
