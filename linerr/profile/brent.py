"""Brent's methods for one bracketed root and one bounded maximum (the profile's two solves).

The control builder sizes a pull-up (the pitch-rate plateau whose peak load factor is the one
asked for) and an altitude change (the plateau length that lands on the target altitude) by a
root find, and reads a pull-up's peak load factor by a bounded search. These two small solvers
do that without importing :mod:`scipy.optimize` (about 0.6 s at start-up, for two calls).

* :func:`find_root` is Brent's (1973) method: inverse quadratic interpolation or the secant
  through the latest points when the step stays well inside the bracket, bisection otherwise;
  the bracket always holds a sign change. It follows the same steps and the same stopping rule
  as :func:`scipy.optimize.brentq`, so it returns the same root (``tests/profile/test_brent.py``
  compares the two bit for bit).
* :func:`maximize_bounded` is Brent's (1973) golden-section search with parabolic steps, with
  the stopping rule of :func:`scipy.optimize.minimize_scalar` ``method="bounded"``.

Reference: R. P. Brent, *Algorithms for Minimization without Derivatives*, Prentice-Hall 1973,
chapters 4 (zero) and 5 (minimum).
"""

from __future__ import annotations

import math
from collections.abc import Callable

from linerr.errors import LinerrError

__all__ = ["find_root", "maximize_bounded"]

_GOLDEN = 0.5 * (3.0 - math.sqrt(5.0))  # golden-section fraction of the interval
_SQRT_EPS = math.sqrt(2.2e-16)  # relative resolution of a minimum's location


def find_root(
    f: Callable[[float], float],
    a: float,
    b: float,
    *,
    xtol: float = 2e-12,
    rtol: float = 8.881784197001252e-16,
    maxiter: int = 100,
) -> float:
    """A root of ``f`` in ``[a, b]``, where ``f(a)`` and ``f(b)`` differ in sign.

    Parameters
    ----------
    f : callable
        Continuous function of one float.
    a, b : float
        The bracket.
    xtol, rtol : float
        The returned ``x`` is within ``xtol + rtol * |x|`` of a sign change of ``f``.
    maxiter : int
        Most function evaluations after the two at the ends.

    Returns
    -------
    float

    Raises
    ------
    LinerrError
        ``f(a)`` and ``f(b)`` have the same sign, or no convergence in ``maxiter`` steps.
    """
    x_pre, x_cur = float(a), float(b)
    f_pre, f_cur = f(x_pre), f(x_cur)
    if f_pre * f_cur > 0.0:
        raise LinerrError(f"find_root: f({a:g}) and f({b:g}) have the same sign")
    if f_pre == 0.0:
        return x_pre
    if f_cur == 0.0:
        return x_cur
    x_blk = f_blk = s_pre = s_cur = 0.0
    for _ in range(maxiter):
        if f_pre != 0.0 and f_cur != 0.0 and (f_pre < 0.0) != (f_cur < 0.0):
            # the sign change lies between pre and cur: cur's far end of the bracket is pre
            x_blk, f_blk = x_pre, f_pre
            s_pre = s_cur = x_cur - x_pre
        if abs(f_blk) < abs(f_cur):  # keep the best point as cur
            x_pre, x_cur, x_blk = x_cur, x_blk, x_cur
            f_pre, f_cur, f_blk = f_cur, f_blk, f_cur
        delta = 0.5 * (xtol + rtol * abs(x_cur))
        s_bis = 0.5 * (x_blk - x_cur)
        if f_cur == 0.0 or abs(s_bis) < delta:
            return x_cur
        if abs(s_pre) > delta and abs(f_cur) < abs(f_pre):
            if x_pre == x_blk:  # secant
                s_try = -f_cur * (x_cur - x_pre) / (f_cur - f_pre)
            else:  # inverse quadratic interpolation through pre, cur and blk
                d_pre = (f_pre - f_cur) / (x_pre - x_cur)
                d_blk = (f_blk - f_cur) / (x_blk - x_cur)
                s_try = -f_cur * (f_blk * d_blk - f_pre * d_pre) / (d_blk * d_pre * (f_blk - f_pre))
            if 2.0 * abs(s_try) < min(abs(s_pre), 3.0 * abs(s_bis) - delta):
                s_pre, s_cur = s_cur, s_try  # the interpolation step is accepted
            else:
                s_pre = s_cur = s_bis
        else:
            s_pre = s_cur = s_bis
        x_pre, f_pre = x_cur, f_cur
        if abs(s_cur) > delta:
            x_cur += s_cur
        else:
            x_cur += delta if s_bis > 0.0 else -delta
        f_cur = f(x_cur)
    raise LinerrError(f"find_root: no convergence in {maxiter} steps in [{a:g}, {b:g}]")


def maximize_bounded(
    f: Callable[[float], float],
    a: float,
    b: float,
    *,
    xatol: float = 1e-5,
    maxiter: int = 500,
) -> tuple[float, float]:
    """The location and value of a maximum of ``f`` on ``[a, b]`` (a local one if several).

    Parameters
    ----------
    f : callable
        Function of one float.
    a, b : float
        Bounds, ``a < b``.
    xatol : float
        Absolute tolerance on the location.
    maxiter : int
        Most function evaluations.

    Returns
    -------
    x, fx : float
        Where the search ended and ``f`` there.

    Raises
    ------
    LinerrError
        ``a >= b``, or no convergence in ``maxiter`` evaluations.
    """
    if not a < b:
        raise LinerrError(f"maximize_bounded: the bounds [{a:g}, {b:g}] are empty")

    def g(x: float) -> float:
        return -f(x)

    lo, hi = float(a), float(b)
    x = w = v = lo + _GOLDEN * (hi - lo)
    fx = fw = fv = g(x)
    d = e = 0.0
    for _ in range(maxiter):
        mid = 0.5 * (lo + hi)
        tol1 = _SQRT_EPS * abs(x) + xatol / 3.0
        tol2 = 2.0 * tol1
        if abs(x - mid) <= tol2 - 0.5 * (hi - lo):
            return x, -fx
        golden = True
        if abs(e) > tol1:  # try a parabola through x, w and v
            r = (x - w) * (fx - fv)
            q = (x - v) * (fx - fw)
            p = (x - v) * q - (x - w) * r
            q = 2.0 * (q - r)
            if q > 0.0:
                p = -p
            q = abs(q)
            r, e = e, d
            if abs(p) < abs(0.5 * q * r) and q * (lo - x) < p < q * (hi - x):
                d = p / q
                u = x + d
                golden = False
                if (u - lo) < tol2 or (hi - u) < tol2:  # not too near the bounds
                    d = math.copysign(tol1, mid - x) if mid != x else tol1
        if golden:
            e = (hi - x) if x < mid else (lo - x)
            d = _GOLDEN * e
        u = x + (d if abs(d) >= tol1 else math.copysign(tol1, d) if d != 0.0 else tol1)
        fu = g(u)
        if fu <= fx:
            if u >= x:
                lo = x
            else:
                hi = x
            v, fv, w, fw, x, fx = w, fw, x, fx, u, fu
        else:
            if u < x:
                lo = u
            else:
                hi = u
            if fu <= fw or w == x:
                v, fv, w, fw = w, fw, u, fu
            elif fu <= fv or v in (x, w):
                v, fv = u, fu
    raise LinerrError(f"maximize_bounded: no convergence in {maxiter} evaluations")
