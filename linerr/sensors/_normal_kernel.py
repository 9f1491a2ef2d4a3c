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

__all__ = ["pcg64_normals", "sfc64_normals"]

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


# PCG64 (numpy's default): a 128-bit LCG, state = state * M + inc (mod 2^128), with the XSL-RR
# output of the new state: rotr64(hi ^ lo, hi >> 58). The 128-bit product is composed from
# 32-bit halves (numba has no 64 x 64 -> 128 multiply).
_M_HI = np.uint64(0x2360ED051FC65DA4)
_M_LO = np.uint64(0x4385DF649FCCF645)
_M32 = np.uint64(0xFFFFFFFF)
_S32 = np.uint64(32)
_S58 = np.uint64(58)
_S63 = np.uint64(63)


@njit(cache=True, nogil=True, inline="always", error_model="numpy")
def _mul_hi(a: np.uint64, b: np.uint64) -> np.uint64:  # pragma: no cover - compiled
    """The high 64 bits of the 128-bit product ``a b``."""
    a0 = a & _M32
    a1 = a >> _S32
    b0 = b & _M32
    b1 = b >> _S32
    p00 = a0 * b0
    p01 = a0 * b1
    p10 = a1 * b0
    mid = (p00 >> _S32) + (p01 & _M32) + (p10 & _M32)
    return a1 * b1 + (p01 >> _S32) + (p10 >> _S32) + (mid >> _S32)


@njit(cache=True, nogil=True, inline="always", error_model="numpy")
def _pcg64_step(
    hi: np.uint64, lo: np.uint64, inc_hi: np.uint64, inc_lo: np.uint64
) -> tuple[np.uint64, np.uint64, np.uint64, np.uint64, np.uint64]:  # pragma: no cover
    """One PCG64 step: the 64-bit output and the new state (the increment is unchanged)."""
    new_hi = _mul_hi(lo, _M_LO) + lo * _M_HI + hi * _M_LO
    new_lo = lo * _M_LO
    lo2 = new_lo + inc_lo
    hi2 = new_hi + inc_hi + (_ONE if lo2 < new_lo else np.uint64(0))
    x = hi2 ^ lo2
    rot = hi2 >> _S58
    out = (x >> rot) | (x << ((np.uint64(64) - rot) & _S63))
    return out, hi2, lo2, inc_hi, inc_lo


@njit(cache=True, nogil=True, inline="always", error_model="numpy")
def _next64(
    pcg: bool, s0: np.uint64, s1: np.uint64, s2: np.uint64, s3: np.uint64
) -> tuple[np.uint64, np.uint64, np.uint64, np.uint64, np.uint64]:  # pragma: no cover
    """The next 64-bit output of SFC64 (``s`` = a, b, c, w) or PCG64 (state hi, lo, inc hi,
    lo) and the new state words."""
    if pcg:
        return _pcg64_step(s0, s1, s2, s3)
    return _step(s0, s1, s2, s3)


@njit(cache=True, nogil=True, inline="always", error_model="numpy")
def _ziggurat_fill(pcg: bool, state: NDArray[np.uint64], out: NDArray[np.float64]) -> None:
    """numpy's ziggurat on the 64-bit outputs of the bit generator ``state`` (in place)."""
    a, b, c, w = state[0], state[1], state[2], state[3]
    for n in range(out.shape[0]):
        while True:
            r, a, b, c, w = _next64(pcg, a, b, c, w)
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
                    u1, a, b, c, w = _next64(pcg, a, b, c, w)
                    u2, a, b, c, w = _next64(pcg, a, b, c, w)
                    xx = -_INV_R * math.log1p(-(float(np.int64(u1 >> _S11)) * _U53))
                    yy = -math.log1p(-(float(np.int64(u2 >> _S11)) * _U53))
                    if yy + yy > xx * xx:
                        out[n] = -(_R + xx) if (rabs >> _S8) & _ONE else _R + xx
                        break
                break
            u, a, b, c, w = _next64(pcg, a, b, c, w)  # the wedge of layer idx
            y = (_FI[idx - 1] - _FI[idx]) * (float(np.int64(u >> _S11)) * _U53) + _FI[idx]
            if y < math.exp(-0.5 * x * x):
                out[n] = x
                break
    state[0], state[1], state[2], state[3] = a, b, c, w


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
    _ziggurat_fill(False, state, out)
    return True


@njit(cache=True, nogil=True, error_model="numpy")
def pcg64_normals(state: NDArray[np.uint64], out: NDArray[np.float64]) -> bool:  # pragma: no cover
    """Fill ``out`` with standard normals from the PCG64 ``state`` (advanced in place).

    Parameters
    ----------
    state : ndarray of uint64, shape (4,)
        The 128-bit state and increment as high and low words: ``state >> 64``, ``state``,
        ``inc >> 64``, ``inc`` (numpy's ``PCG64.state["state"]``).
    out : ndarray, shape (n,)
        Filled in order, as numpy fills an array.

    Returns
    -------
    bool
        False (and nothing drawn) where numba had no ziggurat tables.
    """
    if not _TABLES:
        return False
    _ziggurat_fill(True, state, out)
    return True
