"""The [alignment] table: parsing, validation of every key, the stationary truth."""

from __future__ import annotations

import math

import numpy as np
import pytest

from linerr.alignment import Alignment, parse_alignment, stationary_increments, stationary_reference
from linerr.earth import get_earth
from linerr.errors import LinerrError, ScenarioError


def test_default_and_truth() -> None:
    assert parse_alignment(None).mode == "truth"
    assert parse_alignment({}).is_truth
    assert parse_alignment({"mode": "truth"}) == Alignment()


def test_stationary_units_and_default_window() -> None:
    a = parse_alignment({"mode": "stationary", "duration": "10 min"})
    assert a.duration == 600.0
    assert a.levelling_time == 600.0
    b = parse_alignment({"mode": "stationary", "duration": "0.25 hr", "levelling_time": "2 min"})
    assert (b.duration, b.levelling_time) == (900.0, 120.0)
    assert "900 s" in b.describe()
    assert b.to_dict() == {"mode": "stationary", "duration_s": 900.0, "levelling_time_s": 120.0}


def test_given_sets_init_sources() -> None:
    a = parse_alignment(
        {"mode": "given", "tilt": "20 arcsec", "heading": "0.1 deg", "position": "30 m"}
    )
    tol = a.init_tolerances()
    assert (
        tol["init.attitude.roll"]
        == tol["init.attitude.pitch"]
        == pytest.approx(math.radians(20 / 3600))
    )
    assert tol["init.attitude.yaw"] == pytest.approx(math.radians(0.1))
    assert tol["init.position.north"] == tol["init.position.east"] == 30.0
    assert "init.velocity.north" not in tol


@pytest.mark.parametrize(
    ("table", "match"),
    [
        ({"mode": "aligned"}, r"alignment\.mode: unknown mode 'aligned'; allowed: truth, sta"),
        ({"mode": "stationary"}, r"alignment\.duration: missing"),
        ({"mode": "stationary", "duration": 600}, r"alignment\.duration: .*unit"),
        ({"mode": "stationary", "duration": "10 s"}, r"'10 s' is outside the .* 30 s to 4 hr"),
        ({"mode": "stationary", "duration": "5 hr"}, r"outside the range"),
        ({"mode": "stationary", "duration": "10 ft"}, r"alignment\.duration"),
        (
            {"mode": "stationary", "duration": "5 min", "levelling_time": "6 min"},
            r"levelling_time: '6 min' must be .* at most the duration '5 min'",
        ),
        ({"mode": "stationary", "duration": "5 min", "tilt": "1 deg"}, r"tilt: unknown key"),
        ({"mode": "truth", "duration": "5 min"}, r"duration: unknown key for mode 'truth'"),
        ({"mode": "given"}, r"'given' needs at least one of tilt, heading"),
        ({"mode": "given", "tilt": "2 deg"}, r"alignment\.tilt: '2 deg' is outside .* 0 to 1 deg"),
        ({"mode": "given", "heading": "-0.1 deg"}, r"alignment\.heading: .*outside"),
        ({"mode": "given", "velocity": "1 deg"}, r"alignment\.velocity"),
        ({"mode": "given", "heading": True}, r"alignment\.heading: must be a quantity string"),
        ({"mode": "given", "roll": "1 arcsec"}, r"alignment\.roll: unknown key for mode 'given'"),
    ],
)
def test_bad_tables(table: dict, match: str) -> None:
    with pytest.raises(ScenarioError, match=match):
        parse_alignment(table, "x.toml")


def test_bad_objects() -> None:
    with pytest.raises(LinerrError, match=r"alignment\.mode = 'x' is not known"):
        Alignment(mode="x")
    with pytest.raises(LinerrError, match="needs a positive duration"):
        Alignment(mode="stationary", duration=0.0)
    with pytest.raises(LinerrError, match="takes no initial one-sigma errors"):
        Alignment(mode="truth", sigma={"init.attitude.yaw": 1e-3})


def test_stationary_increments_are_the_earth_rate_and_gravity() -> None:
    earth = get_earth("wgs84")
    lat = math.radians(40.0)
    C = np.eye(3)
    dth, dv = stationary_increments(earth, lat, 0.0, C, 2.0, 50.0)
    assert dth.shape == dv.shape == (100, 3)
    f_n, w_n = stationary_reference(earth, lat, 0.0)
    np.testing.assert_allclose(dth.sum(axis=0) / 2.0, w_n, rtol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(w_n), earth.rate, rtol=1e-15)
    np.testing.assert_allclose(dv[0] * 50.0, f_n, rtol=1e-15)
    assert f_n[2] < -9.7  # specific force at rest points up
    with pytest.raises(LinerrError, match="shorter than one sensor interval"):
        stationary_increments(earth, lat, 0.0, C, 0.001, 50.0)
