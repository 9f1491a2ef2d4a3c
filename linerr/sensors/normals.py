"""Standard normals for the sensor noise: numpy's numbers, drawn by a compiled kernel.

A run of the thesis mission draws 540,000 normals for its random walks (3 gyro and 3
accelerometer axes at 50 Hz): 4.6-4.8 ms of numpy's ``standard_normal`` on SFC64, a third of a
run. :func:`standard_normals` returns exactly ``rng.standard_normal(shape)`` and leaves ``rng``
in the same state; for an SFC64 generator (every Monte Carlo run's,
:func:`linerr.nav.run_generator`) it draws them with :func:`linerr.sensors._normal_kernel.
sfc64_normals` (3.0 ms), and for numpy's default PCG64 with ``pcg64_normals`` (15 % faster than
numpy's: its 128-bit multiply is composed from 32-bit halves). On first use it checks each
kernel against numpy on 4,096 normals and the state after, and uses numpy if they differ
(another numpy's ziggurat, or a numba without the tables).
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
_MASK64 = (1 << 64) - 1
_KERNELS: dict[type, str] = {np.random.SFC64: "sfc64_normals", np.random.PCG64: "pcg64_normals"}


def _words(bit_generator: Any) -> NDArray[np.uint64]:
    """The kernel's four state words of an SFC64 (``a, b, c, w``) or PCG64 (state and
    increment, high and low words) bit generator."""
    inner = bit_generator.state["state"]
    if type(bit_generator) is np.random.SFC64:
        return np.array(inner["state"], dtype=np.uint64)
    s, inc = int(inner["state"]), int(inner["inc"])
    return np.array([s >> 64, s & _MASK64, inc >> 64, inc & _MASK64], dtype=np.uint64)


def _draw(bit_generator: Any, out: NDArray[np.float64]) -> bool:
    """Fill ``out`` (1-d) from an SFC64 or PCG64 bit generator with the kernel, advancing its
    state as numpy's draw would."""
    with bit_generator.lock:
        full = bit_generator.state
        words = _words(bit_generator)
        if not kernel(_KERNELS[type(bit_generator)])(words, out):
            return False
        if type(bit_generator) is np.random.SFC64:
            full["state"]["state"] = words
        else:  # the increment does not change
            full["state"]["state"] = (int(words[0]) << 64) | int(words[1])
        bit_generator.state = full
    return True


def _kernel_is_numpy(kind: type) -> bool:
    """Whether the kernel gives numpy's numbers and state for this bit generator type (checked
    once per process and type)."""
    name = kind.__name__
    if name not in _state:
        ref = np.random.Generator(kind(_CHECK_SEED))
        ours = np.random.Generator(kind(_CHECK_SEED))
        expected = ref.standard_normal(_CHECK_SIZE)
        got = np.empty(_CHECK_SIZE)
        _state[name] = (
            _draw(ours.bit_generator, got)
            and np.array_equal(got, expected)
            and _words(ours.bit_generator).tolist() == _words(ref.bit_generator).tolist()
        )
    return _state[name]


def standard_normals(
    rng: np.random.Generator,
    shape: tuple[int, ...],
    out: NDArray[np.float64] | None = None,
) -> NDArray[np.float64]:
    """``rng.standard_normal(shape)``: the same numbers, and ``rng`` left in the same state.

    Parameters
    ----------
    rng : numpy.random.Generator
        Any generator; an SFC64 or PCG64 one (numpy's default) is drawn from by the compiled
        kernels.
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
    kind = type(bit_generator)
    ours = kind in _KERNELS and _kernel_is_numpy(kind)
    if ours and _draw(bit_generator, out.reshape(-1)):
        return out
    rng.standard_normal(out=out)
    return out
