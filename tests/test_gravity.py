"""The gravity disturbance: configuration, ground distance, the simulator's increments."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from linerr.earth import THESIS_EARTH
from linerr.errors import LinerrError
from linerr.gravity import (
    GRAVITY_SOURCES,
    TYPICAL,
    GravityDisturbance,
    disturbed_increments,
    gravity_toml,
    ground_distance,
    parse_gravity,
    sample_disturbance,
)
from tests.errormodel.synth import stationary

ARCSEC = np.pi / 180.0 / 3600.0


def test_parse_typical_values():
    g = parse_gravity(dict(TYPICAL))
    assert g is not None
    assert g.anomaly == pytest.approx(30e-5, rel=1e-12)  # 1 mGal = 1e-5 m/s^2
    assert g.deflection == pytest.approx(5 * ARCSEC, rel=1e-12)
    assert g.anomaly_distance == pytest.approx(20 * 1852.0, rel=1e-12)
    assert g.active_sources == GRAVITY_SOURCES
    back = parse_gravity({k: v for k, v in _toml_items(gravity_toml(g)).items() if k != "table"})
    assert back == g


def _toml_items(text: str) -> dict[str, str]:
    from linerr.tomlfile import parse_toml_text

    return dict(parse_toml_text(text, "gravity")["gravity"])


def test_only_one_term_and_absent_table():
    g = parse_gravity({"anomaly": "25 mGal", "anomaly_correlation_distance": "40 km"})
    assert g is not None
    assert g.active_sources == ("gravity.anomaly.down",)
    assert parse_gravity(None) is None
    assert parse_gravity({}) is None


@pytest.mark.parametrize(
    ("table", "match"),
    [
        ({"anomaly": "30 mGal"}, "needs anomaly_correlation_distance"),
        ({"deflection_correlation_distance": "20 nmi"}, "given without deflection"),
        ({"anomaly": "30", "anomaly_correlation_distance": "20 nmi"}, r"gravity\.anomaly"),
        ({"anomaly": "30 mGal", "anomaly_correlation_distance": "20 s"}, "correlation_distance"),
        ({"anomaly": "30 mGal", "anomaly_correlation_distance": "0 km"}, "must be > 0"),
        ({"deflection": "-5 arcsec", "deflection_correlation_distance": "20 nmi"}, "negative"),
        ({"anomaly_sigma": "30 mGal"}, 'unknown key "anomaly_sigma"'),
        ({"ref": 3}, "must be a string"),
    ],
)
def test_bad_tables(table, match):
    with pytest.raises(LinerrError, match=match):
        parse_gravity(table)


def test_bad_values():
    with pytest.raises(LinerrError, match="finite number"):
        GravityDisturbance(anomaly=float("nan"), anomaly_distance=1.0)
    with pytest.raises(LinerrError, match="must be > 0"):
        GravityDisturbance(deflection=1e-5, deflection_distance=-2.0)


def test_ground_distance_handles_standing_still():
    traj = stationary(THESIS_EARTH, duration=10.0)
    assert np.all(ground_distance(traj) == 0.0)
    vel = np.zeros_like(traj.vel_n)
    vel[:, 0] = 100.0
    vel[:, 2] = 50.0  # climbing does not count: the field varies along the ground
    moving = dataclasses.replace(traj, vel_n=vel)
    s = ground_distance(moving)
    np.testing.assert_allclose(s, 100.0 * traj.time, rtol=1e-12)


def test_disturbed_increments_sign_and_size():
    """Level vehicle: the accelerometers sense f = a - g_normal - dg (truth has the field)."""
    traj = stationary(THESIS_EARTH, duration=2.0)
    n = len(traj.delta_v)
    dg = np.zeros((n, 3))
    dg[:, 2] = 30e-5  # stronger gravity (down)
    dg[:, 0] = -9.80665 * 5 * ARCSEC  # plumb line deflected north: gravity leans south
    dv = disturbed_increments(traj, np.asarray(traj.delta_v), dg)
    diff = (dv - traj.delta_v) / traj.dt
    atol = 1e-14  # m/s^2: rounding of the 0.2 m/s increments (2e-17 m/s) over dt = 0.02 s
    np.testing.assert_allclose(diff[:, 2], -30e-5, rtol=0, atol=atol)  # body z = down
    np.testing.assert_allclose(diff[:, 0], 9.80665 * 5 * ARCSEC, rtol=0, atol=atol)


def test_sample_disturbance_at_rest_is_constant():
    traj = stationary(THESIS_EARTH, duration=20.0)
    g = parse_gravity(dict(TYPICAL))
    assert g is not None
    dg = sample_disturbance(traj, g, np.random.default_rng(2))
    assert np.all(dg == dg[0])
    with pytest.raises(LinerrError, match="scale"):
        sample_disturbance(traj, g, np.random.default_rng(2), scale=-1.0)


def test_simulate_needs_rng_for_gravity():
    from linerr.nav import simulate

    traj = stationary(THESIS_EARTH, duration=2.0)
    g = parse_gravity(dict(TYPICAL))
    with pytest.raises(LinerrError, match="gravity= needs rng="):
        simulate(traj, None, gravity=g)
