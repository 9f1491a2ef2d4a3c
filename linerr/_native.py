"""The compiled kernels of the linear budget path, ahead of time where they were built.

The budget, the trajectory it needs and their health checks run a dozen numba kernels. Compiled
just in time, they cost numba's import and cache load on every command (about 0.6 s warm) and
about 13 s of compilation on a machine whose numba cache is empty. The installation therefore
compiles them ahead of time into the extension module ``linerr._aot`` (``setup.py`` and
:mod:`linerr._native_build`, numba's ``pycc`` for this machine's CPU), and :func:`kernel`
returns those functions. It falls back to the numba kernels (``@njit(cache=True)`` in the
modules named in :data:`KERNELS`), the same source, when:

- ``linerr._aot`` is missing (not built, or numba's ``pycc`` unavailable at installation);
- it was built from other kernel sources than these (a digest of :data:`SOURCES`, checked on
  first use, so an edited kernel is never run from a stale build);
- it was built for another CPU than this one;
- the environment sets ``LINERR_NATIVE=0``.

:func:`status` says which, and why. Both forms run the same operations in the same order;
``tests/test_native.py`` checks that a whole budget is the same bit for bit.

The ahead-of-time functions do not check their arguments' types (numba's documented limit), so
:func:`kernel` wraps each in a check of every argument against :data:`KERNELS`' signature: a
float64 array where an int64 one is declared would otherwise be read as the wrong numbers.
"""

from __future__ import annotations

import hashlib
import importlib
import os
import re
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "KERNELS",
    "SOURCES",
    "Kernel",
    "cpu_digest",
    "kernel",
    "readonly_contiguous",
    "source_digest",
    "status",
]

_PACKAGE = Path(__file__).resolve().parent

_ARRAY = re.compile(r"^(f8|i8|u8|b1)\[([1-4])\]$")
_DTYPES = {
    "f8": np.dtype(np.float64),
    "i8": np.dtype(np.int64),
    "u8": np.dtype(np.uint64),
    "b1": np.dtype(np.bool_),
}
_SCALARS: dict[str, Callable[[Any], Any]] = {"f8": float, "i8": int, "b1": bool}


@dataclass(frozen=True)
class Kernel:
    """One compiled entry point.

    Attributes
    ----------
    module : str
        Module that defines it with numba's ``@njit`` (the just-in-time fallback).
    returns : tuple of str
        Result types: none (returns nothing), one, or several (a tuple).
    args : tuple of str
        Argument types: ``f8``, ``i8``, ``b1`` (float64, int64, bool scalars) or ``f8[n]``,
        ``i8[n]``, ``u8[n]``, ``b1[n]`` (C-contiguous arrays of ``n`` dimensions; u8: uint64).
    """

    module: str
    returns: tuple[str, ...]
    args: tuple[str, ...]


def _k(module: str, signature: str) -> Kernel:
    """``Kernel`` from ``"(result, ...) <- (argument, ...)"``; ``(none)`` returns nothing."""

    def types(text: str) -> tuple[str, ...]:
        inner = text.strip()[1:-1]
        return tuple(t.strip() for t in inner.split(",") if t.strip() not in ("", "none"))

    returns, arrow, args = signature.partition("<-")
    if not arrow:
        raise ValueError(f"kernel signature {signature!r} has no '<-'")
    return Kernel(module, types(returns), types(args))


_PK = "linerr.propagate._kernels"
_QK = "linerr.propagate._quantization_kernel"
_MK = "linerr.propagate._markov_kernels"
_EK = "linerr.errormodel._kernels"
_TK = "linerr.profile._kernels"
_HK = "linerr._health_kernels"
_NM = "linerr.nav.mechanization"
_NC = "linerr.nav._compare"
_SK = "linerr.sensors._kernels"
_ST = "linerr.structure._kernels"

KERNELS: dict[str, Kernel] = {
    # error model: sample frames and the series of exp(F T)
    "sample_frames": _k(_EK, "(none) <- (f8[2], f8[1], f8[2], f8[2], f8[3], f8[3], f8[2])"),
    "series_matrices": _k(_EK, "(none) <- (f8[3], f8[1], f8[1], f8[1], f8[3], f8[3], f8[3])"),
    # per-source inputs, responses and covariance
    "input_moments": _k(
        _PK,
        "(none) <- (f8[3], f8[3], f8[2], f8[2], f8[2], i8[1], b1[1], i8[1], i8, f8, f8[3], f8[3])",
    ),
    "propagate_responses": _k(
        _PK, "(none) <- (f8[3], f8[3], f8[3], f8[3], f8[3], f8[3], f8[2], f8[3], f8[3])"
    ),
    "covariance_moments": _k(_PK, "(none) <- (f8[3], f8[1], i8, f8, f8[3], f8[3], f8[3])"),
    "propagate_covariance": _k(
        _PK,
        "(none) <- (f8[3], f8[3], f8[3], f8[3], f8[3], f8[3], i8, i8, i8, f8[3], f8[2], f8[1])",
    ),
    "first_order_hold_lag": _k(_PK, "(f8[1]) <- (f8[1], f8, f8, f8, f8)"),
    "mode_covariances": _k(
        _QK,
        "(none) <- (f8[3], f8[3], f8[2], f8[2], f8[3], f8[3], f8[3], f8[3], f8[2], i8[1], "
        "b1[1], f8[2], f8[2], i8, f8, i8, i8, f8[4], f8[3], f8[2])",
    ),
    "markov_augmented": _k(
        _MK, "(f8[3], f8[1]) <- (f8[3], f8[2], f8[2], f8[1], f8[1], f8[1], f8[1])"
    ),
    "markov_free": _k(_MK, "(f8[2]) <- (f8[3], f8[2], f8[1], f8[1], b1)"),
    # the trajectory's truth
    "truth_points": _k(
        _TK,
        "(none) <- (i8, f8[1], f8[1], f8[2], f8[2], f8[1], i8, b1, f8[3], i8[1], f8[1], f8[2], "
        "i8, f8[1], f8[2], f8[2])",
    ),
    "sample_fields": _k(_TK, "(none) <- (f8[1], f8[2], f8[1], f8[2], i8, f8[2])"),
    # health checks
    "scan_covariance": _k(_HK, "(i8, i8, i8, i8, f8, i8) <- (f8[3], f8, f8, i8)"),
    "scan_dcm": _k(_HK, "(i8, i8, f8, i8, f8) <- (f8[3], f8)"),
    # the nonlinear simulator: sensor models, navigator, comparison with the truth
    "gyro_kernel": _k(
        _SK,
        "(f8[2], f8) <- (f8[2], f8[2], f8, f8[2], f8[1], f8[1], f8[1], f8[1], f8[2], f8[2], "
        "f8[2], f8[2], f8[2], f8[1], f8[2], f8[1], f8[1], f8[1], f8[2], f8[2])",
    ),
    "accel_kernel": _k(
        _SK,
        "(f8[2], f8) <- (f8[2], f8, f8[1], f8[2], f8[1], f8[1], f8[1], f8[1], f8[1], f8[2], "
        "f8[1], f8[2], f8[1], f8[1], f8[1], f8[2], f8[2])",
    ),
    "markov_ar1": _k(_SK, "(f8[2]) <- (f8[1], f8[2], f8[2])"),
    "sfc64_normals": _k("linerr.sensors._normal_kernel", "(b1) <- (u8[1], f8[1])"),
    "pcg64_normals": _k("linerr.sensors._normal_kernel", "(b1) <- (u8[1], f8[1])"),
    "run_navigation": _k(
        _NM,
        "(f8[3], f8[3], f8[4], f8[2]) <- (f8[3], f8[3], f8, i8, i8, i8, f8[2], f8[2], f8[3], "
        "f8[1], f8[1], f8[1], f8[2])",
    ),
    "compare_kernel": _k(
        _NC,
        "(f8[2], f8[2], b1) <- (f8[2], f8[2], f8[3], f8[1], f8[1], f8[1], f8[1], f8[2], f8[2], "
        "f8[2], f8[2], f8[3], f8, f8)",
    ),
    # the structural model
    "modal_sum": _k(
        _ST,
        "(f8[2], f8[2], f8[2], f8[2], f8[2]) <- (f8[2], f8[2], f8[2], i8[1], f8[1], i8[1], f8[1])",
    ),
    "mode_recursion": _k(
        _ST,
        "(none) <- (f8[2], i8[2], f8[2], i8[1], f8[3], f8[2], f8[3], f8[2], f8[2], f8[2], f8[2])",
    ),
    "station_increments": _k(
        _ST,
        "(none) <- (f8[2], f8[2], f8[2], i8[1], f8[1], i8[1], f8[1], f8[2], f8[2], f8[2], f8[1], "
        "f8[1], b1, f8[2], f8[2], f8[2], f8[2], f8[2], f8[2], f8[2])",
    ),
    "grid_derivative": _k(_ST, "(none) <- (f8[2], f8, f8, f8[2], b1[1])"),
    "sensed_motion": _k(
        _ST,
        "(none) <- (f8[2], f8[2], f8[2], i8[1], f8[1], i8[1], f8[1], f8[2], f8[2], f8[2], f8[1], "
        "b1, f8[2], f8[2])",
    ),
    "interval_rectification": _k(_ST, "(none) <- (f8[2], f8[2], f8[1], f8, f8[2], f8[2], f8[2])"),
}
"""Every ahead-of-time kernel: name (the same in its module and in ``linerr._aot``), the module
with its numba form, and its signature."""

SOURCES: tuple[str, ...] = (
    "_health_kernels.py",
    "_native.py",
    "_native_build.py",
    "attitude.py",
    "errormodel/_kernels.py",
    "errors.py",
    "health.py",
    "nav/_compare.py",
    "nav/mechanization.py",
    "outputs.py",
    "profile/_kernels.py",
    "profile/_truth_calls.py",
    "propagate/_kernels.py",
    "propagate/_markov_kernels.py",
    "propagate/_quantization_kernel.py",
    "sensors/_kernels.py",
    "sensors/_normal_kernel.py",
    "structure/_kernels.py",
)
"""Files, relative to the package, whose content the compiled module depends on: the kernel
modules, what they import from linerr (constants such as the health tolerances), this
registry and the build (``tests/test_native.py`` checks that
the list is complete)."""


def source_digest() -> int:
    """Digest of :data:`SOURCES` as a signed 64-bit integer (the build bakes it into the module)."""
    h = hashlib.sha256()
    for rel in SOURCES:
        h.update(rel.encode())
        h.update(b"\0")
        h.update((_PACKAGE / rel).read_bytes())
        h.update(b"\0")
    return int.from_bytes(h.digest()[:8], "little", signed=True)


_CPU_FIELDS = ("vendor_id", "cpu family", "model", "model name", "flags", "Features", "CPU part")


def cpu_digest() -> int:
    """Digest of this machine's CPU, signed 64-bit.

    From the first processor's identity and feature flags in ``/proc/cpuinfo`` (about 1 ms);
    where there is none, from LLVM's host CPU name and features (llvmlite, about 50 ms).
    """
    try:
        block = Path("/proc/cpuinfo").read_text().split("\n\n", 1)[0]
    except OSError:
        block = ""
    fields = [
        line.split(":", 1)
        for line in block.splitlines()
        if ":" in line and line.split(":", 1)[0].strip() in _CPU_FIELDS
    ]
    if fields:
        text = "\n".join(f"{k.strip()}:{v.strip()}" for k, v in fields)
    else:  # pragma: no cover - every Linux has /proc/cpuinfo
        import llvmlite.binding as llvm  # numba's own dependency

        text = llvm.get_host_cpu_name() + ";" + llvm.get_host_cpu_features().flatten()
    return int.from_bytes(hashlib.sha256(text.encode()).digest()[:8], "little", signed=True)


def _load_compiled() -> tuple[Any, str]:
    """``(module or None, reason)`` for the ahead-of-time module."""
    if os.environ.get("LINERR_NATIVE", "1").strip() == "0":
        return None, "disabled by LINERR_NATIVE=0"
    try:
        mod = importlib.import_module("linerr._aot")
    except ImportError as exc:
        return None, f"linerr._aot is not built ({exc})"
    if mod.source_digest() != source_digest():
        return None, "linerr._aot was built from other kernel sources; reinstall to rebuild it"
    if mod.cpu_digest() != cpu_digest():
        return None, "linerr._aot was built for another CPU; reinstall to rebuild it"
    return mod, "ahead-of-time module linerr._aot"


_state: dict[str, Any] = {}


def _compiled() -> Any:
    if "module" not in _state:
        _state["module"], _state["reason"] = _load_compiled()
    return _state["module"]


def status() -> dict[str, Any]:
    """Which form :func:`kernel` returns.

    Returns
    -------
    dict
        ``compiled`` (bool: the ahead-of-time module is used) and ``reason`` (str).
    """
    mod = _compiled()
    return {"compiled": mod is not None, "reason": _state["reason"]}


def _checker(name: str, spec: Kernel) -> Callable[..., tuple[Any, ...]]:
    """A function that checks (arrays) or converts (scalars) a call's arguments."""
    arrays = []
    scalars = []
    for i, a in enumerate(spec.args):
        m = _ARRAY.match(a)
        if m:
            arrays.append((i, _DTYPES[m.group(1)], int(m.group(2)), a))
        else:
            scalars.append((i, _SCALARS[a]))
    n_args = len(spec.args)

    def check(args: tuple[Any, ...]) -> tuple[Any, ...]:
        if len(args) != n_args:
            raise TypeError(f"{name} takes {n_args} arguments, got {len(args)}")
        out = list(args)
        for i, dtype, ndim, text in arrays:
            x = args[i]
            if not (
                isinstance(x, np.ndarray)
                and x.dtype == dtype
                and x.ndim == ndim
                and x.flags.c_contiguous
                and x.flags.aligned
            ):
                got = (
                    f"{x.dtype}, {x.ndim}-d, C-contiguous {x.flags.c_contiguous}"
                    if isinstance(x, np.ndarray)
                    else type(x).__name__
                )
                raise TypeError(
                    f"{name}: argument {i} must be a C-contiguous {dtype} array of {ndim} "
                    f"dimensions ({text}), got {got}"
                )
        for i, cast in scalars:
            out[i] = cast(args[i])
        return tuple(out)

    return check


def _wrap(name: str, fn: Callable[..., Any]) -> Callable[..., Any]:
    check = _checker(name, KERNELS[name])

    def call(*args: Any) -> Any:
        return fn(*check(args))

    call.__name__ = name
    call.__doc__ = f"``linerr._aot.{name}`` with its arguments checked (:data:`KERNELS`)."
    return call


def readonly_contiguous(a: Any, dtype: Any = np.float64) -> NDArray[Any]:
    """A C-contiguous read-only view of ``a`` for the kernels' input arrays.

    Every caller passes its inputs (per-sample rows, axis indices) in this one type, so numba
    keeps one compiled specialization per kernel (a read-only and a writable array are two types
    to it: a second compilation of about 3 s on a fresh cache, and a second cache load on every
    run).
    """
    view = np.ascontiguousarray(a, dtype=dtype).view()
    view.flags.writeable = False
    return view


_resolved: dict[str, Callable[..., Any]] = {}


def kernel(name: str) -> Callable[..., Any]:
    """The kernel ``name`` of :data:`KERNELS`, ahead-of-time compiled where possible.

    Parameters
    ----------
    name : str
        A key of :data:`KERNELS`.

    Returns
    -------
    callable
        ``linerr._aot.<name>`` behind an argument check, or the numba dispatcher of the same
        name in its module (:func:`status` says which and why).
    """
    fn = _resolved.get(name)
    if fn is None:
        spec = KERNELS[name]
        mod = _compiled()
        if mod is not None:
            fn = _wrap(name, getattr(mod, name))
        else:
            fn = getattr(importlib.import_module(spec.module), name)
        _resolved[name] = fn
    return fn


@contextmanager
def numba_form() -> Iterator[None]:
    """Run numba's just-in-time form of every kernel inside the block (``LINERR_NATIVE=0`` for
    its duration), for comparisons such as the harness's ``*_numba`` rows."""
    before = os.environ.get("LINERR_NATIVE")
    os.environ["LINERR_NATIVE"] = "0"
    _reset()
    try:
        yield
    finally:
        if before is None:
            del os.environ["LINERR_NATIVE"]
        else:
            os.environ["LINERR_NATIVE"] = before
        _reset()


def _reset() -> None:
    """Forget the resolved kernels and the module's status (tests switch ``LINERR_NATIVE``)."""
    _state.clear()
    _resolved.clear()
