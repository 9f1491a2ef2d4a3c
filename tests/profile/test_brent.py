"""The profile's own Brent solvers give scipy.optimize's answers, bit for bit.

linerr.profile.brent replaces scipy.optimize.brentq and minimize_scalar(method="bounded") in
the control builder (so building a profile does not import scipy.optimize). The claim is
equality, not closeness: the same root and the same maximum for the same tolerances, and the
same controls for every bundled profile.
"""

from __future__ import annotations

import math
from collections import OrderedDict

import numpy as np
import pytest
from scipy.optimize import brentq, minimize_scalar

from linerr.errors import LinerrError
from linerr.profile import brent, controls, load_profile
from linerr.profile.controls import build_controls
from linerr.scenario import bundled_scenario_names, load_scenario

ROOT_CASES = [
    (lambda x: x**3 - 2.0 * x - 5.0, 2.0, 3.0),
    (lambda x: math.cos(x) - x, 0.0, 1.0),
    (lambda x: math.exp(x) - 1e3, 0.0, 10.0),
    (lambda x: (x - 0.3) ** 3 + 1e-3 * (x - 0.3), 0.0, 1.0),  # a flattish root
    (lambda x: math.atan(1e4 * (x - 1e-3)), -1.0, 1.0),  # a steep step
    (lambda x: x - 1e-9, 0.0, 1.0),
    (lambda x: math.sin(x), 3.0, 4.0),
    (lambda x: 1.0 / (x - 2.0) + 3.0, 0.0, 1.9),
]
TOLERANCES = [(2e-12, 8.881784197001252e-16), (1e-14, 1e-13), (1e-12, 1e-14), (1e-3, 1e-6)]


@pytest.mark.parametrize(("xtol", "rtol"), TOLERANCES)
@pytest.mark.parametrize(("f", "a", "b"), ROOT_CASES)
def test_find_root_is_brentq(f, a, b, xtol, rtol):
    ours = brent.find_root(f, a, b, xtol=xtol, rtol=rtol)
    theirs = brentq(f, a, b, xtol=xtol, rtol=rtol)
    assert ours == theirs
    ours_rev = brent.find_root(f, b, a, xtol=xtol, rtol=rtol)
    assert ours_rev == brentq(f, b, a, xtol=xtol, rtol=rtol)


def test_find_root_fails_where_brentq_fails():
    """Both give up on the same flat fifth-order root at this tolerance (100 steps)."""
    args = (lambda x: (x - 0.3) ** 5, 0.0, 1.0)
    with pytest.raises(RuntimeError, match="converge"):
        brentq(*args, xtol=2e-12)
    with pytest.raises(LinerrError, match="no convergence in 100 steps"):
        brent.find_root(*args, xtol=2e-12)


def test_find_root_ends_and_errors():
    assert brent.find_root(lambda x: x, 0.0, 1.0) == 0.0
    assert brent.find_root(lambda x: x - 1.0, 0.0, 1.0) == 1.0
    with pytest.raises(LinerrError, match="same sign"):
        brent.find_root(lambda x: x * x + 1.0, -1.0, 1.0)
    with pytest.raises(LinerrError, match="no convergence in 2 steps"):
        brent.find_root(lambda x: math.cos(x) - x, 0.0, 1.0, maxiter=2)


MAX_CASES = [
    (lambda x: -((x - 0.3) ** 2), 0.0, 1.0),
    (lambda x: math.sin(x), 0.0, 3.0),
    (lambda x: x * math.exp(-x), 0.0, 5.0),
    (lambda x: -abs(x - 0.7), 0.0, 1.0),  # a kink
    (lambda x: x, 0.0, 1.0),  # the maximum on a bound
    (lambda x: -x, 0.0, 1.0),
    (lambda x: 5.0 + 1e-3 * math.cos(40.0 * (x - 2.1)), 2.05, 2.15),  # a load-factor-like peak
]


@pytest.mark.parametrize("xatol", [1e-5, 1e-10])
@pytest.mark.parametrize(("f", "a", "b"), MAX_CASES)
def test_maximize_bounded_is_minimize_scalar(f, a, b, xatol):
    x, fx = brent.maximize_bounded(f, a, b, xatol=xatol)
    res = minimize_scalar(
        lambda t: -f(t), bounds=(a, b), method="bounded", options={"xatol": xatol}
    )
    assert x == float(res.x)
    assert fx == -float(res.fun)


def test_maximize_bounded_errors():
    with pytest.raises(LinerrError, match=r"bounds \[1, 1\] are empty"):
        brent.maximize_bounded(lambda x: x, 1.0, 1.0)
    with pytest.raises(LinerrError, match="no convergence in 3 evaluations"):
        brent.maximize_bounded(math.sin, 0.0, 3.0, xatol=1e-12, maxiter=3)


def _scipy_root(f, a, b, *, xtol, rtol, maxiter=100):
    return brentq(f, a, b, xtol=xtol, rtol=rtol, maxiter=maxiter)


def _scipy_max(f, a, b, *, xatol, maxiter=500):
    res = minimize_scalar(
        lambda t: -f(t), bounds=(a, b), method="bounded", options={"xatol": xatol}
    )
    return float(res.x), -float(res.fun)


def _profiles():
    specs = {"profile:thesis": load_profile("thesis")}
    for name in bundled_scenario_names():
        specs[f"scenario:{name}"] = load_scenario(name).profile()
    return specs


@pytest.mark.parametrize("name", sorted(_profiles()))
def test_bundled_controls_equal_scipy_built(name, monkeypatch):
    """Every bundled profile (the thesis has pull-ups and altitude changes) builds the same
    controls, array for array, with the own solvers and with scipy's."""
    spec = _profiles()[name]
    monkeypatch.setattr(controls, "_BUILT", OrderedDict())  # build afresh, not from memory
    ours = build_controls(spec, g_ref=9.80665)
    monkeypatch.setattr(controls, "_BUILT", OrderedDict())
    monkeypatch.setattr(controls, "find_root", _scipy_root)
    monkeypatch.setattr(controls, "maximize_bounded", _scipy_max)
    theirs = build_controls(spec, g_ref=9.80665)
    for channel in ("V", "gamma", "psi", "snap"):
        a, b = getattr(ours, channel), getattr(theirs, channel)
        for field in ("t0", "T", "x0", "r0", "dr"):
            assert np.array_equal(getattr(a, field), getattr(b, field)), (channel, field)
    assert ours.t_end == theirs.t_end
    assert ours.spans == theirs.spans
