"""Build ``linerr._aot``: the budget path's kernels compiled ahead of time (numba's ``pycc``).

``setup.py`` calls :func:`extension` while the package is installed; :mod:`linerr._native`
explains what the module is for and when it is used. This module runs at build time only, in
the build environment (numpy, numba and setuptools, none of linerr's other dependencies): it
imports the kernel modules from the source tree without running their packages' ``__init__``.

Each kernel is compiled with the flags its numba form has (``nogil``, ``error_model="numpy"``),
for this machine's CPU (``target_cpu = "host"``, as numba's just-in-time compiler does), so the
two forms run the same machine operations; ``tests/test_native.py`` checks a whole budget bit
for bit. The module also exports ``source_digest()`` and ``cpu_digest()``, the digests this
build was made from, which :mod:`linerr._native` compares with the installed sources and the
CPU it runs on before using it.
"""

from __future__ import annotations

import atexit
import importlib
import os
import shutil
import sys
import tempfile
import types
import warnings
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from linerr import _native

__all__ = ["KERNEL_FLAGS", "check_flags", "extension", "numba_signature"]

_NUMBA_TYPES = {"f8": "float64", "i8": "int64", "u8": "uint64", "b1": "boolean"}


def _numba_type(token: str) -> str:
    m = _native._ARRAY.match(token)
    if m is None:
        return _NUMBA_TYPES[token]
    ndim = int(m.group(2))
    return f"{_NUMBA_TYPES[m.group(1)]}[{', '.join([':'] * (ndim - 1) + ['::1'])}]"


def numba_signature(spec: _native.Kernel) -> str:
    """numba's signature string of a :class:`linerr._native.Kernel` (C-contiguous arrays).

    Parameters
    ----------
    spec : linerr._native.Kernel
        The kernel's declared types.

    Returns
    -------
    str
        For example ``"Tuple((float64[:, ::1], int64))(float64[::1], boolean)"``.
    """
    args = ", ".join(_numba_type(a) for a in spec.args)
    if not spec.returns:
        result = "void"
    elif len(spec.returns) == 1:
        result = _numba_type(spec.returns[0])
    else:
        result = f"Tuple(({', '.join(_numba_type(r) for r in spec.returns)}))"
    return f"{result}({args})"


@contextmanager
def _bare_packages(root: Path) -> Iterator[None]:
    """Import linerr's subpackages from ``root`` without running their ``__init__``.

    The kernel modules need numpy and numba only, but their packages' ``__init__`` import all
    of linerr's dependencies, which the build environment does not have.
    """
    packages = {spec.module.rsplit(".", 1)[0] for spec in _native.KERNELS.values()}
    names = sorted(packages - {"linerr"})

    def ours(module: str) -> bool:
        return any(module == n or module.startswith(n + ".") for n in names)

    saved = {k: v for k, v in sys.modules.items() if ours(k)}
    try:
        for name in names:
            pkg = types.ModuleType(name)
            pkg.__path__ = [str(root.joinpath(*name.split(".")))]
            sys.modules[name] = pkg
        yield
    finally:
        for name in [m for m in sys.modules if ours(m)]:
            del sys.modules[name]
        sys.modules.update(saved)


KERNEL_FLAGS = {"nogil": True, "error_model": "numpy"}
"""The numba options every kernel of :data:`linerr._native.KERNELS` is declared with: the build
compiles them all with these (pycc takes one set of flags for a module)."""


def check_flags(name: str, options: dict[str, Any]) -> None:
    """Raise ``ValueError`` unless a kernel's ``@njit`` options are :data:`KERNEL_FLAGS`.

    Parameters
    ----------
    name : str
        The kernel.
    options : dict
        Its dispatcher's ``targetoptions``.
    """
    for key, value in KERNEL_FLAGS.items():
        if options.get(key) != value:
            raise ValueError(
                f"kernel {name}: @njit({key}={options.get(key)!r}); the ahead-of-time build "
                f"compiles every kernel with {key}={value!r}, so its numba form must declare it"
            )


def _constant(value: int) -> Any:
    def constant() -> int:
        return value

    return constant


class _KernelFlags:
    """numba's compile flags with the kernels' options (pycc takes no flags of its own)."""

    @staticmethod
    def install() -> None:
        import numba.pycc.compiler as pycc_compiler

        base = pycc_compiler.Flags
        if getattr(base, "_linerr_kernel_flags", False):
            return

        class Flags(base):  # type: ignore[misc, valid-type]
            _linerr_kernel_flags = True

            def __init__(self, *args: Any, **kwargs: Any) -> None:
                super().__init__(*args, **kwargs)
                self.error_model = "numpy"  # as the @njit kernels: IEEE division
                self.release_gil = True  # the budget runs the quantizers on a second thread

        pycc_compiler.Flags = Flags  # type: ignore[misc]


def _fresh_numba_cache() -> None:
    """Point numba's on-disk cache at an empty folder for this build.

    The kernels' helpers are ``cache=True`` dispatchers: with the source tree's own cache the
    build would link what an earlier just-in-time run of other code compiled (and a cache
    written under other module names fails to load), instead of compiling them from the
    sources the digest names.
    """
    folder = tempfile.mkdtemp(prefix="linerr-aot-numba-cache-")
    atexit.register(shutil.rmtree, folder, ignore_errors=True)
    os.environ["NUMBA_CACHE_DIR"] = folder
    if "numba" in sys.modules:
        from numba.core import config

        config.reload_config()


def extension(root: Path | str | None = None) -> Any:
    """The setuptools extension that compiles every kernel of :data:`linerr._native.KERNELS`.

    Parameters
    ----------
    root : path, optional
        Directory that holds the ``linerr`` package (default: the one this module is in).

    Returns
    -------
    setuptools.Extension or None
        ``None``, with a warning, where numba's ``pycc`` cannot be imported; linerr then runs
        the numba kernels.
    """
    root = Path(root) if root is not None else Path(__file__).resolve().parent.parent
    _fresh_numba_cache()
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # pycc's pending-deprecation notice
            from numba.pycc import CC
    except ImportError as exc:
        warnings.warn(
            f"numba.pycc is unavailable ({exc}); linerr will compile its kernels just in time",
            stacklevel=2,
        )
        return None
    _KernelFlags.install()
    cc = CC("_aot", source_module="linerr._native_build")
    cc.target_cpu = "host"
    with _bare_packages(root):
        for name, spec in _native.KERNELS.items():
            dispatcher = getattr(importlib.import_module(spec.module), name)
            check_flags(name, dispatcher.targetoptions)
            cc.export(name, numba_signature(spec))(dispatcher.py_func)
    cc.export("source_digest", "int64()")(_constant(_native.source_digest()))
    cc.export("cpu_digest", "int64()")(_constant(_native.cpu_digest()))
    return cc.distutils_extension()
