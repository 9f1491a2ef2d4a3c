"""Compiled standard normals from an SFC64 state: numpy's numbers, drawn 1.5x faster.

numpy's ``Generator.standard_normal`` on an SFC64 bit generator runs its ziggurat method through
a function pointer per 64-bit draw. :func:`sfc64_normals` runs the same two algorithms inline on
the state's four words: SFC64's step (O'Neill's small fast chaotic generator: ``out = a + b +
w``, ``w += 1``, ``a = b ^ (b >> 11)``, ``b = c + (c << 3)``, ``c = rotl(c, 24) + out``) and
numpy's ziggurat (256 layers: the layer index from the low 8 bits, the sign from the next, a
52-bit magnitude; the wedge and tail tests in their order, the tail by Marsaglia's method with
``log1p(-u)``, ``u = (out >> 11) 2^-53``). The tables are numpy's, as numba carries them for its
own generator support (``numba.np.random._constants``); they become constants of the compiled
code, so the ahead-of-time module needs no numba at run time.

:func:`linerr.sensors.normals.standard_normals` checks on first use that these are numpy's
numbers (and falls back to numpy otherwise); ``tests/sensors/test_normals.py`` checks them for
many seeds and shapes, the tail path included.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray

try:  # numba's copy of numpy's ziggurat tables (float64 method)
    from numba.np.random import _constants as _ziggurat

    _WI = np.ascontiguousarray(_ziggurat.wi_double, dtype=np.float64)
    _KI = np.ascontiguousarray(_ziggurat.ki_double, dtype=np.uint64)
    _FI = np.ascontiguousarray(_ziggurat.fi_double, dtype=np.float64)
    _R = float(_ziggurat.ziggurat_nor_r)
    _INV_R = float(_ziggurat.ziggurat_nor_inv_r)
except (ImportError, AttributeError):  # pragma: no cover - a numba without them
    _WI = np.zeros(0)
    _KI = np.zeros(0, dtype=np.uint64)
    _FI = np.zeros(0)
    _R = _INV_R = 0.0
_TABLES = _WI.shape[0] == 256 and _KI.shape[0] == 256 and _FI.shape[0] == 256

__all__ = ["sfc64_normals"]

_U53 = 1.0 / 9007199254740992.0  # 2^-53
_MASK52 = np.uint64(0x000FFFFFFFFFFFFF)
_LOW8 = np.uint64(0xFF)
_ONE = np.uint64(1)
_S3 = np.uint64(3)
_S8 = np.uint64(8)
_S11 = np.uint64(11)
_S24 = np.uint64(24)
_S40 = np.uint64(40)


@njit(cache=True, nogil=True, inline="always", error_model="numpy")
def _step(
    a: np.uint64, b: np.uint64, c: np.uint64, w: np.uint64
) -> tuple[np.uint64, np.uint64, np.uint64, np.uint64, np.uint64]:  # pragma: no cover
    """One SFC64 step: the 64-bit output and the new ``a, b, c, w``."""
    out = a + b + w
    return out, b ^ (b >> _S11), c + (c << _S3), ((c << _S24) | (c >> _S40)) + out, w + _ONE


@njit(cache=True, nogil=True, error_model="numpy")
def sfc64_normals(state: NDArray[np.uint64], out: NDArray[np.float64]) -> bool:  # pragma: no cover
    """Fill ``out`` with standard normals from the SFC64 ``state`` (advanced in place).

    Parameters
    ----------
    state : ndarray of uint64, shape (4,)
        ``a, b, c, w`` (numpy's ``SFC64.state["state"]["state"]``).
    out : ndarray, shape (n,)
        Filled in order, as numpy fills an array.

    Returns
    -------
    bool
        False (and nothing drawn) where numba had no ziggurat tables.
    """
    if not _TABLES:
        return False
    a, b, c, w = state[0], state[1], state[2], state[3]
    for n in range(out.shape[0]):
        while True:
            r, a, b, c, w = _step(a, b, c, w)
            idx = np.intp(r & _LOW8)
            r = r >> _S8
            rabs = (r >> _ONE) & _MASK52
            x = float(np.int64(rabs)) * _WI[idx]
            if r & _ONE:
                x = -x
            if rabs < _KI[idx]:
                out[n] = x
                break
            if idx == 0:  # the tail beyond r
                while True:
                    u1, a, b, c, w = _step(a, b, c, w)
                    u2, a, b, c, w = _step(a, b, c, w)
                    xx = -_INV_R * math.log1p(-(float(np.int64(u1 >> _S11)) * _U53))
                    yy = -math.log1p(-(float(np.int64(u2 >> _S11)) * _U53))
                    if yy + yy > xx * xx:
                        out[n] = -(_R + xx) if (rabs >> _S8) & _ONE else _R + xx
                        break
                break
            u, a, b, c, w = _step(a, b, c, w)  # the wedge of layer idx
            y = (_FI[idx - 1] - _FI[idx]) * (float(np.int64(u >> _S11)) * _U53) + _FI[idx]
            if y < math.exp(-0.5 * x * x):
                out[n] = x
                break
    state[0], state[1], state[2], state[3] = a, b, c, w
    return True
