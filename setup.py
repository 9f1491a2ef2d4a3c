"""Build hook: compile the budget path's kernels ahead of time into ``linerr._aot``.

The project's metadata lives in ``pyproject.toml``; this file only adds the extension module
(:mod:`linerr._native_build`, numba's ``pycc``). If it cannot be built (no C compiler, numba's
``pycc`` gone), the installation goes on with a warning and linerr compiles its kernels just in
time instead (:mod:`linerr._native`); ``LINERR_AOT_REQUIRED=1`` makes that an error.
"""

from __future__ import annotations

import os
import sys
import time
from pathlib import Path

from setuptools import setup
from setuptools.command.build_ext import build_ext

ROOT = Path(__file__).resolve().parent
sys.path.insert(0, str(ROOT))
from linerr._native_build import extension  # noqa: E402

REQUIRED = os.environ.get("LINERR_AOT_REQUIRED", "0") == "1"


class BuildKernels(build_ext):
    """``build_ext`` that compiles the kernels first (pycc) and may go on without them."""

    def get_source_files(self):  # type: ignore[no-untyped-def]
        # numba's C helpers (absolute paths into the build environment's numba) are inputs of
        # the build, not files of this project: setuptools refuses absolute paths in the
        # manifest of a wheel or an sdist
        return [f for f in super().get_source_files() if not os.path.isabs(f)]

    def build_extension(self, ext):  # type: ignore[no-untyped-def]
        start = time.perf_counter()
        try:
            if hasattr(ext, "_prepare_object_files"):
                ext._prepare_object_files(self)  # numba: the kernels' object files
            super().build_extension(ext)
        except Exception as exc:  # any failure: a compiler error, numba's own, a missing tool
            if REQUIRED:
                raise
            self.warn(
                f"linerr: the ahead-of-time kernels were not built ({type(exc).__name__}: "
                f"{exc}); linerr will compile them just in time (slower first commands)"
            )
            return
        self.announce(f"linerr: kernels compiled in {time.perf_counter() - start:.1f} s", 2)


ext = extension(ROOT)
if ext is None and REQUIRED:
    raise SystemExit("linerr: LINERR_AOT_REQUIRED=1, but numba's pycc is unavailable")
setup(ext_modules=[ext] if ext is not None else [], cmdclass={"build_ext": BuildKernels})
