"""Compiled helpers of the structural model (linerr.structure._kernels)."""

from __future__ import annotations

import control
import numpy as np
import pytest
import scipy.signal

from linerr.attitude import dcm_from_rotvec
from linerr.structure import DEFAULT_STRUCTURE, mode_system
from linerr.structure._kernels import modal_sum, mode_recursion
from linerr.structure.response import run_mode
from tests.structure.array_form import cross, rotate_by_rotvec


def test_cross_is_numpy_cross_bit_for_bit() -> None:
    rng = np.random.default_rng(1)
    a = rng.standard_normal((1000, 3))
    b = rng.standard_normal((1000, 3))
    r0 = np.array([-3.5, 0.0, 0.0])  # m, a lever arm broadcast over the rows
    assert np.array_equal(cross(a, b), np.cross(a, b))
    assert np.array_equal(cross(a, r0), np.cross(a, r0))


def test_rotation_of_vectors_equals_the_rodrigues_matrix() -> None:
    rng = np.random.default_rng(2)
    # small (series branch, < 1e-8 rad), bending-sized and large rotation vectors
    v = np.concatenate([rng.standard_normal((50, 3)) * s for s in (1e-10, 1e-5, 1e-2, 1.0)], axis=0)
    x = rng.standard_normal(v.shape)
    expected = np.einsum("nij,nj->ni", dcm_from_rotvec(v), x)
    # a 3 x 3 product against the rotated-vector form: they differ by rounding only, a few ulp
    # of |x| (<= ~4 here): 16 eps |x|max
    tol = 16 * np.finfo(float).eps * np.max(np.abs(x))
    np.testing.assert_allclose(rotate_by_rotvec(v, x), expected, rtol=0.0, atol=tol)


def test_modal_sum_adds_the_modes_in_order() -> None:
    rng = np.random.default_rng(3)
    eta, eta_d, eta_dd = (rng.standard_normal((20, 4)) for _ in range(3))
    rot_axis = np.array([1, 2, 1, 2], dtype=np.intp)
    disp_axis = np.array([2, 1, 2, 1], dtype=np.intp)
    rot_coef = rng.standard_normal(4)
    disp_coef = rng.standard_normal(4)
    beta, beta_d, u, u_d, u_dd = modal_sum(
        eta, eta_d, eta_dd, rot_axis, rot_coef, disp_axis, disp_coef
    )
    ref = np.zeros((20, 3))
    for j in range(4):
        ref[:, rot_axis[j]] += rot_coef[j] * eta[:, j]
    assert np.array_equal(beta, ref)
    ref = np.zeros((20, 3))
    for j in range(4):
        ref[:, disp_axis[j]] += disp_coef[j] * eta_dd[:, j]
    assert np.array_equal(u_dd, ref)
    for unused in (beta_d, u, u_d):  # axis 0 (x) is never a bending axis
        assert not unused[:, 0].any()


def _piecewise_linear_force(n: int, h: float, seed: int) -> np.ndarray:
    """A modal force linear between random knots every 0.05 s (m/s^2), 0 at t = 0 (rest)."""
    t = np.arange(n) * h
    knots = np.arange(0.0, t[-1] + 0.05, 0.05)
    vals = np.random.default_rng(seed).standard_normal(knots.size)
    vals[0] = 0.0
    return np.interp(t, knots, vals)


@pytest.mark.parametrize("mode", DEFAULT_STRUCTURE.modes, ids=lambda m: m.name)
def test_mode_recursion_is_the_sampled_system_to_rounding(mode) -> None:
    """The state-space recursion of the first-order-hold sampled mode against the same
    discrete system run in extended precision (np.longdouble) and against its transfer-function
    realization (scipy.signal.ss2tf + lfilter, the previous implementation).

    Measured (default modes, 400 Hz, 10 s): recursion vs extended <= 6.3e-15 of the amplitude;
    transfer function vs extended up to 2.7e-11 (the polynomial form loses digits)."""
    h = 1.0 / 400.0  # s
    n = 4001
    force = _piecewise_linear_force(n, h, seed=5)
    sysd = control.sample_system(mode_system(mode), h, method="foh")
    A, B, C, D = (np.asarray(m, dtype=float) for m in (sysd.A, sysd.B, sysd.C, sysd.D))
    Al, Bl, Cl, Dl = (m.astype(np.longdouble) for m in (A, B[:, 0], C, D[:, 0]))
    x = np.zeros(2, dtype=np.longdouble)
    ext = np.empty((n, 3), dtype=np.longdouble)
    fl = force.astype(np.longdouble)
    for k in range(n):
        ext[k] = Cl @ x + Dl * fl[k]
        x = Al @ x + Bl * fl[k]
    exact = ext.astype(float)
    tf = np.empty((n, 3))
    for i in range(3):
        b, a = scipy.signal.ss2tf(A, B, C[i : i + 1], D[i : i + 1])
        tf[:, i] = scipy.signal.lfilter(np.ravel(b), a, force)
    y = run_mode(mode, force, h)
    amp = np.max(np.abs(exact), axis=0)  # m, m/s, m/s^2 per unit force
    assert np.all(np.max(np.abs(y - exact), axis=0) <= 1e-13 * amp)
    assert np.all(np.max(np.abs(tf - exact), axis=0) <= 1e-10 * amp)
    # and every mode in one pass (the modal_response kernel) is the same recursion bit for bit
    eta, eta_d, eta_dd = (np.empty((n, 1)) for _ in range(3))
    mode_recursion(
        np.stack([force, -2.0 * force]),
        np.array([[1, 0]], dtype=np.intp),
        np.array([[0.25, 1.0]]),
        np.array([2], dtype=np.intp),
        A[None],
        B[:, 0][None],
        C[None],
        D[:, 0][None],
        eta,
        eta_d,
        eta_dd,
    )
    q = 0.25 * (-2.0 * force) + 1.0 * force
    yq = run_mode(mode, q, h)
    assert np.array_equal(np.concatenate([eta, eta_d, eta_dd], axis=1), yq)
