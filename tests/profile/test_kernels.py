"""The compiled truth kernels (linerr/profile/_kernels.py) against the numpy truth evaluation.

The kernels compute the same formulas as ``TruthModel.evaluate`` point by point; they may round
differently in a few places (C-library ``atan2``/``tan`` against numpy's vectorised ones; the
latitude/altitude series by Horner's rule for the integrand), so the comparison is to a few
units in the last place of each quantity's scale, for both earth models, a route over the North
Pole (the latitude fold) and times in any order (the piece search from a hint).
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from linerr.earth import THESIS_EARTH, WGS84
from linerr.profile import generate_trajectory, load_profile
from linerr.profile.trajectory import INCREMENT_NODES

# Relative to each field's largest magnitude over the flight: 8 units of 2.2e-16 (measured: up
# to 1.1e-16 for the body rate, specific force and attitude; positions are bit-identical).
ROUNDING = 8 * 2.2e-16


def _pole_route():
    """Due north across the pole (as tests/robustness/test_extreme_pole.py): the integrated
    latitude passes 90 deg and is folded back (heading, longitude and wander gain 180 deg)."""
    prof = load_profile(
        {
            "start": {
                "lat": "89.5 deg",
                "lon": "10 deg",
                "alt": "10000 ft",
                "mach": 0.5,
                "heading": "0 deg",
            },
            "segment": [{"type": "level", "duration": "10 min"}],
        }
    )
    tr = generate_trajectory(prof, THESIS_EARTH)
    assert np.degrees(tr.lat.max()) > 89.999
    assert np.ptp(np.degrees(tr.lon)) > 170.0  # the fold happened
    return tr


@pytest.fixture(scope="module", params=["thesis", "wgs84", "pole"])
def trajectory(request):
    if request.param == "pole":
        return _pole_route()
    earth = THESIS_EARTH if request.param == "thesis" else WGS84
    return generate_trajectory(load_profile("thesis"), earth, duration=900.0)


def _close(got, ref, label):
    scale = np.max(np.abs(ref))
    err = np.max(np.abs(np.asarray(got) - np.asarray(ref)))
    assert err <= ROUNDING * scale, (label, err, scale)


def test_rates_equal_the_numpy_truth_in_any_order(trajectory) -> None:
    rng = np.random.default_rng(3)
    t_end = trajectory.duration
    t = np.concatenate([np.linspace(0.0, t_end, 40_001), rng.uniform(0.0, t_end, 5_000)])
    w, f = trajectory.model.rates(t)
    st = trajectory.evaluate(t)
    _close(w, st.omega_ib_b, "omega_ib_b")
    _close(f, st.f_b, "f_b")
    w_rev, f_rev = trajectory.model.rates(t[::-1].copy())  # hints from the far end
    assert np.array_equal(w_rev[::-1], w)
    assert np.array_equal(f_rev[::-1], f)


def test_trajectory_samples_equal_the_numpy_truth(trajectory) -> None:
    st = trajectory.evaluate(trajectory.time)
    for name in ("lat", "lon", "alt", "wander"):  # the same series, summed the same way
        assert np.array_equal(getattr(trajectory, name), getattr(st, name)), name
    for name in ("vel_n", "euler", "omega_ib_b", "f_b", "quat_nb"):
        _close(getattr(trajectory, name), getattr(st, name), name)


def test_adaptive_increments_equal_fixed_nodes_to_rounding(trajectory) -> None:
    """Fewer nodes where every channel holds its rate: the same increments as the fixed
    5-point rule to rounding (measured on the thesis mission at 50 Hz: 2.8e-17 rad and
    3.3e-16 m/s), and no farther from an 8-point rule than the 5-point rule is. Next to the
    pole (tan(lat) ~ 1e7) the 5- and 8-point rules themselves differ by 4.7e-14 m/s."""
    m, times = trajectory.model, trajectory.time
    adaptive = (trajectory.delta_theta, trajectory.delta_v)
    fixed = m.increments(times, INCREMENT_NODES, adaptive=False)
    dense = m.increments(times, 8, adaptive=False)
    # per increment: a few units in the last place of its size (up to 0.06 rad, 0.7 m/s)
    for got, ref, ref8, ulp in zip(adaptive, fixed, dense, (1e-17, 1.1e-16), strict=True):
        own = np.max(np.abs(ref - ref8))  # the 5-point rule's own distance from 8 points
        assert np.max(np.abs(got - ref8)) <= own + 4 * ulp
        if trajectory.lat.max() < 1.5:  # away from the pole
            assert np.max(np.abs(got - ref)) <= 4 * ulp


def test_fixed_nodes_sum_like_the_numpy_quadrature() -> None:
    """The kernel's node-by-node sums at a fixed node count reproduce an independent numpy
    Gauss-Legendre sum of the numpy truth rates on a stretch with snap rolls."""
    tr = generate_trajectory(load_profile("thesis"), THESIS_EARTH, duration=900.0)
    times = tr.time[10_000:20_001]
    dth, dv = tr.model.increments(times, 3, adaptive=False)
    x, w = np.polynomial.legendre.leggauss(3)
    brk = tr.model.controls.all_breaks()
    inside = brk[(brk > times[0]) & (brk < times[-1])]
    clean = np.ones(len(times) - 1, dtype=bool)  # intervals without a breakpoint inside
    clean[np.searchsorted(times, inside) - 1] = False
    a, b = times[:-1][clean], times[1:][clean]
    half = 0.5 * (b - a)
    tq = (0.5 * (a + b))[:, None] + half[:, None] * x[None, :]
    st = tr.evaluate(tq.reshape(-1))
    ref_w = np.einsum("nq,nqi->ni", half[:, None] * w[None, :], st.omega_ib_b.reshape(-1, 3, 3))
    ref_f = np.einsum("nq,nqi->ni", half[:, None] * w[None, :], st.f_b.reshape(-1, 3, 3))
    _close(dth[clean], ref_w, "delta_theta")
    _close(dv[clean], ref_f, "delta_v")


def _subinterval_sums(model, times, nodes: int, adaptive: bool):
    """The increments as the specification says, step by step in numpy: cut ``[t_k, t_k+1]``
    at the control breakpoints, take each sub-interval's Gauss-Legendre points (the kernel's
    own node-count rule, run as Python), evaluate the rates there, sum each sub-interval's
    points in order and each interval's sub-intervals in order."""
    from linerr.profile._kernels import _calm_nodes
    from linerr.profile.trajectory import _gauss_tables

    ch, nch, _, _, _, earth = model._packed
    brk = model.controls.all_breaks()
    brk = brk[(brk > times[0]) & (brk < times[-1])]
    k = np.clip(np.searchsorted(times, brk), 1, len(times) - 1)
    brk = brk[np.minimum(np.abs(brk - times[k - 1]), np.abs(brk - times[k])) >= 1e-12]
    edges = np.sort(np.concatenate([times, brk]))
    owner = np.searchsorted(times, edges[:-1], side="right") - 1
    xs, ws, bounds = _gauss_tables(nodes)
    tq, wq, counts = [], [], []
    for lo, hi in itertools.pairwise(edges):
        half, mid = 0.5 * (hi - lo), 0.5 * (lo + hi)
        n = nodes
        if adaptive:
            idx = np.zeros(5, dtype=np.intp)
            for c in range(4):
                idx[c] = max(np.searchsorted(ch[c, 0, : nch[c]], mid, side="right") - 1, 0)
            n = _calm_nodes.py_func(ch, idx, mid, hi - lo, nodes, bounds, earth[9])
        tq.append(mid + half * xs[n, :n])
        wq.append(half * ws[n, :n])
        counts.append(n)
    w, f = model.rates(np.concatenate(tq))
    wq_all = np.concatenate(wq)
    out = np.zeros((2, len(times) - 1, 3))
    seen = np.zeros(len(times) - 1, dtype=bool)
    j = 0
    for i, n in enumerate(counts):
        s = np.stack([w[j], f[j]]) * wq_all[j]
        for q in range(1, n):
            s = s + np.stack([w[j + q], f[j + q]]) * wq_all[j + q]
        j += n
        kk = owner[i]
        out[:, kk] = out[:, kk] + s if seen[kk] else s
        seen[kk] = True
    return out[0], out[1]


@pytest.mark.parametrize(("rate", "start", "stop"), [(50.0, 200.0, 420.0), (1.0, 0.0, 900.0)])
@pytest.mark.parametrize(("nodes", "adaptive"), [(INCREMENT_NODES, True), (3, False)])
def test_increments_are_the_subinterval_sums_of_the_rates(rate, start, stop, nodes, adaptive):
    """The compiled increments walk the sample instants and breakpoints in one pass; they are
    bit for bit the step-by-step sums: at 50 Hz over the snap rolls, the pop-up, the dive and
    the pull-up (one breakpoint in some intervals), and at 1 Hz over 15 minutes (several)."""
    tr = generate_trajectory(load_profile("thesis"), THESIS_EARTH, duration=900.0)
    times = np.arange(start * rate, stop * rate + 1) / rate
    dth, dv = tr.model.increments(times, nodes, adaptive=adaptive)
    ref_th, ref_v = _subinterval_sums(tr.model, times, nodes, adaptive)
    assert np.array_equal(dth, ref_th)
    assert np.array_equal(dv, ref_v)


def test_increments_of_one_instant_are_empty() -> None:
    tr = generate_trajectory(load_profile("thesis"), THESIS_EARTH, duration=60.0)
    dth, dv = tr.model.increments(np.array([10.0]))
    assert dth.shape == dv.shape == (0, 3)


def test_reused_trigonometry_and_blocks_change_nothing(trajectory) -> None:
    """The kernels reuse the sines and cosines of a repeated heading, roll or half angle, and
    sum the position series in blocks of points: evaluating the points one call at a time
    (nothing to reuse, one point per block) gives the same bits, for every field."""
    t = np.concatenate([[0.0, 0.0], np.arange(0.0, trajectory.duration, 0.37)[1:], [1.0, 1.0]])
    w, f = trajectory.model.rates(t)
    st = trajectory.model.samples(t)
    for i in range(len(t)):
        wi, fi = trajectory.model.rates(t[i : i + 1])
        assert np.array_equal(wi[0], w[i]), t[i]
        assert np.array_equal(fi[0], f[i]), t[i]
    rows = [trajectory.model.samples(t[i : i + 1]) for i in range(len(t))]
    for name, arr in st.items():
        one = np.concatenate([r[name] for r in rows])
        assert np.array_equal(one, arr), name
        assert np.array_equal(np.signbit(one), np.signbit(arr)), name
    for n in (0, 1, 63, 64, 65, 130):  # block edges
        part = trajectory.model.samples(t[:n])
        for name, arr in part.items():
            assert np.array_equal(arr, st[name][:n]), (n, name)
