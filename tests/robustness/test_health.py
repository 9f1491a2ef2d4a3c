"""Numerical health checks (linerr.health) and their use inside propagation and simulation."""

from __future__ import annotations

import numpy as np
import pytest

from linerr.attitude import dcm_from_euler
from linerr.errors import NumericalHealthError
from linerr.health import check_covariance, check_dcm, check_finite, check_unit_quaternion
from linerr.scenario import load_scenario


def test_covariance_checks() -> None:
    t = np.array([0.0, 1.0, 2.0])  # s
    good = np.stack([np.diag([1e-10, 1e4, 0.0])] * 3)  # rad^2, m^2 and an unused state
    check_covariance(good, "P", t)
    asym = good.copy()
    asym[2, 0, 1] = 1e-4
    with pytest.raises(NumericalHealthError, match=r"P at t = 2 s: not symmetric"):
        check_covariance(asym, "P", t)
    indef = good.copy()
    indef[1, 0, 1] = indef[1, 1, 0] = 2.0 * np.sqrt(1e-10 * 1e4)  # correlation 2
    with pytest.raises(NumericalHealthError, match=r"P at t = 1 s: not positive semidefinite"):
        check_covariance(indef, "P", t)
    neg = good.copy()
    neg[0, 1, 1] = -1.0
    with pytest.raises(NumericalHealthError, match=r"t = 0 s: negative variance P\[1,1\]"):
        check_covariance(neg, "P", t)
    nan = good.copy()
    nan[1, 2, 2] = np.nan
    with pytest.raises(NumericalHealthError, match=r"P at t = 1 s: non-finite"):
        check_covariance(nan, "P", t)


def test_quaternion_and_dcm_checks() -> None:
    t = np.array([0.0, 0.2])  # s
    q = np.array([[1.0, 0.0, 0.0, 0.0], [1.0, 1e-3, 0.0, 0.0]])  # second: norm 1 + 5e-7
    with pytest.raises(NumericalHealthError, match=r"q_nb at t = 0.2 s: norm"):
        check_unit_quaternion(q, "q_nb", t)
    check_unit_quaternion(q[:1], "q_nb", t[:1])
    C = dcm_from_euler(np.array([[0.1, 0.2, 0.3], [0.3, -0.2, 1.0]]))
    check_dcm(C, "C_n_b", t)
    bad = C.copy()
    bad[1] *= 1.0 + 1e-6
    with pytest.raises(NumericalHealthError, match=r"C_n_b at t = 0.2 s: not orthonormal"):
        check_dcm(bad, "C_n_b", t)
    mirror = C.copy()
    mirror[0, :, 2] *= -1.0
    with pytest.raises(NumericalHealthError, match=r"t = 0 s: improper rotation"):
        check_dcm(mirror, "C_n_b", t)
    with pytest.raises(NumericalHealthError, match=r"v at t = 0.2 s: non-finite"):
        check_finite(np.array([[0.0], [np.inf]]), "v", t)


def test_propagation_covariance_is_psd() -> None:
    """The white-noise covariance of the thesis scenario passes the PSD check at every second
    (the first-order discrete noise input did not: it was indefinite in the first steps)."""
    from linerr.propagate import error_budget

    sc = load_scenario("thesis")
    traj = sc.trajectory(duration=120.0)
    b = error_budget(traj, sc.sensors())
    for i, name in enumerate(b.covariance.white_names):
        check_covariance(b.covariance.white_state[i], name, b.time)


def test_budget_raises_on_an_indefinite_quantization_covariance(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """The budget checks every noise source's history, also the quantizers' computed on the
    second thread: an indefinite state covariance from t = 55 s on is caught within one
    HISTORY_PSD_STRIDE, at the next tested step (the positive-semidefiniteness test runs every
    10 s and at the end)."""
    import importlib

    from linerr.health import HISTORY_PSD_STRIDE
    from linerr.propagate import error_budget

    cov_mod = importlib.import_module("linerr.propagate.covariance")
    real = cov_mod.quantization_contributions

    def broken(*args, **kwargs):  # type: ignore[no-untyped-def]
        P, var, cross = real(*args, **kwargs)
        P = P.copy()
        P[0, 55:, 0, 1] = P[0, 55:, 1, 0] = 2.0 * np.sqrt(P[0, 55:, 0, 0] * P[0, 55:, 1, 1])
        return P, var, cross

    monkeypatch.setattr(cov_mod, "quantization_contributions", broken)
    budget_mod = importlib.import_module("linerr.propagate.budget")
    monkeypatch.setattr(budget_mod, "quantization_contributions", broken)
    sc = load_scenario("thesis")
    traj = sc.trajectory(duration=120.0)
    assert HISTORY_PSD_STRIDE == 10
    with pytest.raises(
        NumericalHealthError, match=r"quantization source .* t = 60 s: not positive"
    ):
        error_budget(traj, sc.sensors())


def test_simulator_raises_on_a_corrupted_run(monkeypatch: pytest.MonkeyPatch) -> None:
    """A navigator that returns a non-unit quaternion is caught, naming the quantity and time."""
    import importlib

    from linerr import _native

    sim_mod = importlib.import_module("linerr.nav.simulate")

    real = _native.kernel("run_navigation")  # compiled ahead of time or numba's

    def broken(*args, **kwargs):  # type: ignore[no-untyped-def]
        q, v, C, h = real(*args, **kwargs)
        q = q.copy()
        q[:, 3] *= 1.001  # epoch 3 of every lane (runs)
        return q, v, C, h

    monkeypatch.setitem(_native._resolved, "run_navigation", broken)
    sc = load_scenario("thesis")
    traj = sc.trajectory(duration=10.0)
    with pytest.raises(NumericalHealthError, match=r"quaternion q_cb at t = 3 s: norm"):
        sim_mod.simulate(traj, None)


def test_cholesky_psd_decision_equals_the_eigenvalue_test() -> None:
    """The compiled Cholesky test passes exactly the matrices whose smallest correlation
    eigenvalue is >= -tol. The random smallest eigenvalues land near -tol but, with probability
    ~1e-9 per matrix, not within the 1e-15 where rounding could make the two tests disagree."""
    from linerr.health import COVARIANCE_PSD_TOL

    rng = np.random.default_rng(3)
    tol = COVARIANCE_PSD_TOL
    outcomes = []
    for _ in range(200):
        m = int(rng.integers(2, 12))
        Q, _ = np.linalg.qr(rng.standard_normal((m, m)))
        lam = rng.uniform(0.1, 2.0, m)
        lam[0] = -tol * rng.choice([0.0, 0.5, 0.999, 1.001, 2.0, 100.0])
        R = (Q * lam) @ Q.T
        d = np.sqrt(np.diag(R))
        C = R / np.outer(d, d)  # a correlation matrix (unit diagonal)
        scale = np.exp(rng.uniform(-10.0, 10.0, m))  # mixed units per state
        P = C * np.outer(scale, scale)
        P = 0.5 * (P + P.T)
        expected_ok = np.linalg.eigvalsh(C)[0] >= -tol
        outcomes.append(expected_ok)
        hist = np.stack([np.eye(m)] * 3 + [P])
        if expected_ok:
            check_covariance(hist, "P")
        else:
            with pytest.raises(NumericalHealthError, match=r"P at t = 3 s: not positive"):
                check_covariance(hist, "P")
        # the stride skips matrices but always checks the last one
        if not expected_ok:
            with pytest.raises(NumericalHealthError, match="not positive"):
                check_covariance(hist, "P", psd_stride=2)
    assert 40 < sum(outcomes) < 160  # both sides of the boundary were exercised
