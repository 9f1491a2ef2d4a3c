"""Smooth control channels (linerr/profile/controls.py)."""

from __future__ import annotations

import math
from collections import OrderedDict

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from linerr.errors import ScenarioError
from linerr.profile import controls as controls_module
from linerr.profile import load_profile, parse_profile
from linerr.profile.controls import Channel, _ChannelBuilder, build_controls

G = 9.80665  # m/s^2


@settings(max_examples=60, deadline=None)
@given(
    delta=st.floats(-3.0, 3.0).filter(lambda x: abs(x) > 1e-6),
    rate_max=st.floats(0.01, 2.0),
    ramp=st.floats(0.05, 3.0),
)
def test_pulse_changes_value_exactly_with_c2_rate(delta: float, rate_max: float, ramp: float):
    b = _ChannelBuilder(10.0, 1.0)
    b.hold(1.0)
    length = b.pulse(delta, rate_max, ramp)
    b.hold(1.0)
    ch = Channel.from_pieces(b.pieces)
    x, x1, _, _ = ch.evaluate(np.array([10.0, 11.0 + length + 1.0]))
    assert x[1] - x[0] == pytest.approx(delta, abs=1e-12 * max(1.0, abs(delta)))
    assert abs(x1).max() <= max(rate_max, abs(delta) / ramp) * (1 + 1e-12)
    # rate and its derivative are continuous at every breakpoint (C2 rate profile)
    brk = ch.breaks[1:-1]
    eps = 1e-9  # s
    lo = ch.evaluate(brk - eps)
    hi = ch.evaluate(brk + eps)
    for k in (1, 2):
        scale = max(1.0, float(np.abs(lo[k]).max()))
        np.testing.assert_allclose(lo[k], hi[k], atol=1e-6 * scale)


@settings(max_examples=25, deadline=None)
@given(bank_deg=st.floats(5.0, 70.0), angle_deg=st.floats(60.0, 720.0), mach=st.floats(0.3, 0.9))
def test_turn_heading_change_and_bank_are_exact(bank_deg: float, angle_deg: float, mach: float):
    raw = {
        "start": {"alt": "10000 ft", "mach": mach},
        "segment": [
            {"type": "turn", "bank": f"{bank_deg} deg", "angle": f"{angle_deg} deg"},
            {"type": "level", "duration": "1 s"},
        ],
    }
    ctl = build_controls(parse_profile(raw), g_ref=G)
    span = ctl.spans[0]
    c = ctl.evaluate(np.array([span.t_start, 0.5 * (span.t_start + span.t_end), span.t_end]))
    assert c.psi[2] - c.psi[0] == pytest.approx(math.radians(angle_deg), abs=1e-12)  # rad
    assert c.bank[1] == pytest.approx(math.radians(bank_deg), abs=1e-12)  # rad, steady bank
    assert c.psi_d[1] == pytest.approx(G * math.tan(c.bank[1]) / c.V[1], rel=1e-12)


def test_thesis_controls_are_continuous() -> None:
    ctl = build_controls(load_profile("thesis"), g_ref=G)
    brk = ctl.all_breaks()[1:-1]
    eps = 1e-8  # s
    a, b = ctl.evaluate(brk - eps), ctl.evaluate(brk + eps)
    for name, tol in (("roll_d", 1e-5), ("gamma_d", 1e-7), ("psi_d", 1e-7), ("V_d", 1e-7)):
        np.testing.assert_allclose(getattr(a, name), getattr(b, name), atol=tol, err_msg=name)
    np.testing.assert_allclose(a.load_factor, b.load_factor, atol=1e-6)  # g, no spikes


def test_segment_cut_names_the_segment_a_duration_cuts() -> None:
    """A 20-min flight of the thesis mission ends inside the loiter turn, and says so."""
    from linerr.profile import segment_cut

    spec = load_profile("thesis")
    text = segment_cut(spec, 1200.0)
    assert text is not None
    assert "segment 18 (turn 'loiter'" in text
    assert "118.8 s into" in text
    assert segment_cut(spec, None) is None
    ends = [span.t_end for span in build_controls(spec, g_ref=G).spans]
    assert segment_cut(spec, ends[3]) is None  # a boundary cuts nothing
    assert segment_cut(spec, ends[-1] + 600.0) is None  # beyond: the level flight is extended


def test_build_controls_remembers_exact_profiles_only(monkeypatch) -> None:
    """A rebuild of the same profile (same text to the last bit, same g_ref and duration) is the
    remembered object, with read-only arrays; any change builds afresh; a failure is not kept."""
    monkeypatch.setattr(controls_module, "_BUILT", OrderedDict())
    spec = load_profile("thesis")
    first = build_controls(spec, g_ref=9.80665)
    assert build_controls(spec, g_ref=9.80665) is first
    assert build_controls(load_profile("thesis"), g_ref=9.80665) is first  # parsed again
    assert build_controls(spec, g_ref=9.80665, duration=1200.0) is not first
    other_g = build_controls(spec, g_ref=9.8)
    assert other_g is not first
    assert not np.array_equal(other_g.psi.x0, first.psi.x0)  # g_ref changes the turns
    moved = spec.with_start(alt=spec.start.alt + 1e-9)
    assert build_controls(moved, g_ref=9.80665) is not first
    for field in ("t0", "T", "x0", "r0", "dr"):
        with pytest.raises(ValueError, match="read-only"):
            getattr(first.V, field)[0] = 1.0
    for _ in range(controls_module._BUILT_SIZE + 1):  # the oldest is forgotten
        build_controls(spec, g_ref=9.0 + 0.01 * len(controls_module._BUILT))
    assert build_controls(spec, g_ref=9.80665) is not first


def test_build_controls_failure_is_not_remembered(monkeypatch) -> None:
    monkeypatch.setattr(controls_module, "_BUILT", OrderedDict())
    spec = load_profile("thesis")
    bad = spec.with_start(alt=-5000.0)
    known = len(controls_module._BUILT)  # the parse above built (and keeps) the good profile
    for _ in range(2):
        with pytest.raises(ScenarioError, match=r"segment\[19\]\.until"):
            build_controls(bad, g_ref=9.80665)
    assert len(controls_module._BUILT) == known


def test_increasing_times_are_counted_per_piece_to_the_same_bits() -> None:
    """Many increasing times take the per-piece count instead of the search (Channel._piece):
    values and derivatives are bit for bit those of the same times out of order (searched),
    with times repeated, before the first piece and past the last, flat and 2-D."""
    ctl = build_controls(load_profile("thesis"), g_ref=G)
    rng = np.random.default_rng(5)
    n = controls_module._SORTED_MIN + 1000
    t = np.sort(np.concatenate([rng.uniform(-5.0, ctl.t_end + 5.0, n), ctl.all_breaks()]))
    t = np.concatenate([t[:10], t[:10], t[10:]])  # repeats
    t.sort()
    order = rng.permutation(len(t))
    back = np.argsort(order)
    for ch in (ctl.V, ctl.gamma, ctl.psi, ctl.snap):
        assert np.array_equal(ch._piece(t), ch._piece(t[order])[back])
        for sorted_out, shuffled_out in zip(ch.evaluate(t), ch.evaluate(t[order]), strict=True):
            assert np.array_equal(sorted_out, shuffled_out[back])
        for sorted_out, shuffled_out in zip(ch.value_rate(t), ch.value_rate(t[order]), strict=True):
            assert np.array_equal(sorted_out, shuffled_out[back])
        grid = t[: (len(t) // 4) * 4].reshape(-1, 4)
        assert np.array_equal(ch.value_rate(grid)[0], ch.value_rate(grid.ravel())[0].reshape(-1, 4))
    short = t[:: len(t) // 100]  # below _SORTED_MIN: searched, the same values
    assert np.array_equal(
        ctl.gamma.value_rate(short)[0], ctl.gamma.value_rate(t)[0][:: len(t) // 100]
    )


def test_altitude_gains_remembered_within_a_build_are_the_computed_ones(monkeypatch) -> None:
    """The builder remembers altitude gains by the exact bits of their inputs: a build that
    recomputes every one gives the same controls."""
    spec = load_profile("thesis")
    monkeypatch.setattr(controls_module, "_BUILT", OrderedDict())
    remembered = build_controls(spec, g_ref=G)
    monkeypatch.setattr(controls_module, "_BUILT", OrderedDict())
    monkeypatch.setattr(controls_module._Builder, "gain", _gain_every_time)
    fresh = build_controls(spec, g_ref=G)
    for name in ("V", "gamma", "psi", "snap"):
        for field in ("t0", "T", "x0", "r0", "dr"):
            a, b = getattr(getattr(remembered, name), field), getattr(getattr(fresh, name), field)
            assert np.array_equal(a, b), (name, field)
    assert remembered.spans == fresh.spans


def _gain_every_time(self, chans, ta: float, tb: float) -> float:
    tail = controls_module._tail
    return controls_module.altitude_gain(
        Channel.from_pieces(tail(chans["V"], ta)),
        Channel.from_pieces(tail(chans["gamma"], ta)),
        ta,
        tb,
    )
