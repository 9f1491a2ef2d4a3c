"""Standard normals for the sensor noise: numpy's numbers, drawn by a compiled kernel.

A run of the thesis mission draws 540,000 normals for its random walks (3 gyro and 3
accelerometer axes at 50 Hz): 4.6-4.8 ms of numpy's ``standard_normal`` on SFC64, a third of a
run. :func:`standard_normals` returns exactly ``rng.standard_normal(shape)`` and leaves ``rng``
in the same state; for an SFC64 generator (every Monte Carlo run's,
:func:`linerr.nav.run_generator`) it draws them with :func:`linerr.sensors._normal_kernel.
sfc64_normals` (3.0 ms). On first use it checks that kernel against numpy on 4,096 normals and
uses numpy if they differ (another numpy's ziggurat, or a numba without the tables).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from linerr._native import kernel

__all__ = ["standard_normals"]

_CHECK_SEED = 20261222
_CHECK_SIZE = 4096
_state: dict[str, bool] = {}


def _draw(bit_generator: Any, out: NDArray[np.float64]) -> bool:
    """Fill ``out`` (1-d) from an SFC64 bit generator with the kernel, advancing its state."""
    with bit_generator.lock:
        full = bit_generator.state
        words = np.array(full["state"]["state"], dtype=np.uint64)
        if not kernel("sfc64_normals")(words, out):
            return False
        full["state"]["state"] = words
        bit_generator.state = full
    return True


def _words(rng: np.random.Generator) -> list[int]:
    return [int(x) for x in rng.bit_generator.state["state"]["state"]]


def _kernel_is_numpy() -> bool:
    """Whether the kernel gives numpy's numbers (checked once per process)."""
    if "ok" not in _state:
        ref = np.random.Generator(np.random.SFC64(_CHECK_SEED))
        ours = np.random.Generator(np.random.SFC64(_CHECK_SEED))
        expected = ref.standard_normal(_CHECK_SIZE)
        got = np.empty(_CHECK_SIZE)
        _state["ok"] = (
            _draw(ours.bit_generator, got)
            and np.array_equal(got, expected)
            and _words(ours) == _words(ref)
        )
    return _state["ok"]


def standard_normals(
    rng: np.random.Generator,
    shape: tuple[int, ...],
    out: NDArray[np.float64] | None = None,
) -> NDArray[np.float64]:
    """``rng.standard_normal(shape)``: the same numbers, and ``rng`` left in the same state.

    Parameters
    ----------
    rng : numpy.random.Generator
        Any generator; an SFC64 one is drawn from by the compiled kernel.
    shape : tuple of int
        Shape of the result.
    out : ndarray, optional
        A C-contiguous float64 array of ``shape`` to fill (default a new one).

    Returns
    -------
    ndarray
        Standard normals (dimensionless), filled in C order (``out`` when given).
    """
    if out is None:
        out = np.empty(shape)
    elif out.shape != shape or out.dtype != np.float64 or not out.flags.c_contiguous:
        raise ValueError(f"standard_normals: out must be C-contiguous float64 of shape {shape}")
    bit_generator = rng.bit_generator
    sfc64 = type(bit_generator) is np.random.SFC64 and _kernel_is_numpy()
    if sfc64 and _draw(bit_generator, out.reshape(-1)):
        return out
    rng.standard_normal(out=out)
    return out
