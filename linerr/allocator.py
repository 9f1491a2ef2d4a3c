"""Keep freed heap memory in the process, so the next analysis does not fault it in again.

A budget makes tens of megabytes of temporaries and frees them when it returns. glibc's
allocator gives memory at the top of a heap back to the operating system once more than a small
margin of it is free, and the next budget then takes those pages again as fresh page faults
(4 KiB each; numpy asks for huge pages only on arrays of 4 MiB and more). Whether that happens
depends on what the process did before, so the same budget takes two different times in two
processes. Keeping a larger margin (glibc's ``M_TOP_PAD``) keeps those pages mapped.
``python benchmarks/page_faults.py`` measures both: on the benchmark machine about 10,000
faults and 90-100 ms per 30-min budget in the slow case, a handful of faults and 62-70 ms with
the margin.

This is a setting of the whole process, so the library never makes it on its own: the command
line sets it for every ``linerr`` command, the benchmark harness for its runs, and a program that
calls linerr in a loop can call :func:`retain_freed_memory` itself. Results never depend on it;
the cost is that memory freed inside the process stays counted in its resident size (at most
``nbytes`` more) until it exits. Elsewhere than glibc (musl, macOS, Windows) it does nothing.
"""

from __future__ import annotations

import ctypes
import platform

__all__ = ["DEFAULT_RETAINED_BYTES", "retain_freed_memory"]

DEFAULT_RETAINED_BYTES = 256 * 1024 * 1024
"""Free memory a heap keeps at its top, bytes: an 84-min budget's temporaries fit in it."""

_M_TOP_PAD = -2  # glibc's mallopt parameter number (malloc.h)


def retain_freed_memory(nbytes: int = DEFAULT_RETAINED_BYTES) -> bool:
    """Make glibc keep up to ``nbytes`` of freed memory at the top of each heap.

    Parameters
    ----------
    nbytes : int
        Bytes each heap keeps (glibc's ``M_TOP_PAD``), >= 0.

    Returns
    -------
    bool
        True when set; False where the C library is not glibc or refused the value.

    Raises
    ------
    ValueError
        For a negative or non-integer ``nbytes``.
    """
    if isinstance(nbytes, bool) or not isinstance(nbytes, int) or nbytes < 0:
        raise ValueError(f"nbytes = {nbytes!r} is not allowed; it must be an integer >= 0")
    if platform.system() != "Linux" or platform.libc_ver()[0] != "glibc":
        return False
    mallopt = getattr(ctypes.CDLL(None), "mallopt", None)
    if mallopt is None:  # pragma: no cover - every glibc has it
        return False
    mallopt.argtypes = (ctypes.c_int, ctypes.c_int)
    mallopt.restype = ctypes.c_int
    return bool(mallopt(_M_TOP_PAD, min(nbytes, 2**31 - 1)))
