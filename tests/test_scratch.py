"""Per-thread scratch arrays (linerr.scratch)."""

from __future__ import annotations

import threading

import numpy as np

from linerr.scratch import thread_buffer


def test_one_array_per_thread_and_name_reused_until_the_shape_changes() -> None:
    a = thread_buffer("test a", (4, 3))
    assert a.shape == (4, 3)
    assert a.dtype == np.float64
    assert a.flags.c_contiguous
    assert a.flags.writeable
    assert thread_buffer("test a", (4, 3)) is a
    assert thread_buffer("test b", (4, 3)) is not a
    bigger = thread_buffer("test a", (5, 3))
    assert bigger.shape == (5, 3)
    assert thread_buffer("test a", (5, 3)) is bigger
    other: list[np.ndarray] = []
    worker = threading.Thread(target=lambda: other.append(thread_buffer("test a", (5, 3))))
    worker.start()
    worker.join()
    assert other[0] is not bigger  # another thread has its own
