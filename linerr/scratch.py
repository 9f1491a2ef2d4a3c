"""Per-thread scratch arrays for a run's large temporaries.

A 30-min run at 50 Hz has (90,000, 3) temporaries of 2.2 MB each: the random walks' normals
and the measured increments. Fresh memory costs its first touch (page faults and zeroing:
0.13-0.3 ms per MB on the benchmark machine, ``python benchmarks/run.py fresh_64mb``), and the
allocator hands the same sizes back from fresh mappings, so a run that allocates them anew pays
that every time. Code
that uses a temporary only within one call takes it from here instead: one array per thread and
name, reused call after call (its contents are whatever the last user left).

Nothing that is returned to a caller may live here: only temporaries whose use ends before the
function that took them returns.
"""

from __future__ import annotations

import threading

import numpy as np
from numpy.typing import NDArray

__all__ = ["thread_buffer"]

_local = threading.local()


def thread_buffer(name: str, shape: tuple[int, ...]) -> NDArray[np.float64]:
    """This thread's scratch array called ``name``, of ``shape``, float64, C-contiguous.

    Parameters
    ----------
    name : str
        What the array is for; each name has its own array (two temporaries alive at once need
        two names).
    shape : tuple of int
        Its shape; a new shape replaces the array of that name.

    Returns
    -------
    ndarray
        Writable, with arbitrary contents.
    """
    arrays: dict[str, NDArray[np.float64]] | None = getattr(_local, "arrays", None)
    if arrays is None:
        arrays = _local.arrays = {}
    arr = arrays.get(name)
    if arr is None or arr.shape != shape:
        arr = arrays[name] = np.empty(shape)
    return arr
