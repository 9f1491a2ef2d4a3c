"""Bundled sets, the TOML format, overrides, signs and their validation."""

from __future__ import annotations

import math

import pytest

from linerr.errors import LinerrError, ScenarioError, UnitError
from linerr.sensors import (
    DEFAULT_SENSOR_SET,
    SENSOR_SET_NAMES,
    load_sensor_set,
    parse_sensor_set,
    thesis_axis_sign,
)

G0 = 9.80665  # m/s^2
DEG_HR = math.pi / 180.0 / 3600.0  # rad/s per deg/hr
ARCSEC = math.pi / 180.0 / 3600.0  # rad per arcsec
RTOL = 1e-12  # relative, unit conversion


THESIS_LASER_NAMES = (
    *(f"gyro.bias.{a}" for a in "xyz"),
    *(f"gyro.misalignment.{p}" for p in ("xy", "xz", "yx", "yz", "zx", "zy")),
    *(f"gyro.scale_factor.{a}" for a in "xyz"),
    *(f"gyro.random_walk.{a}" for a in "xyz"),
    *(f"gyro.quantization.{a}" for a in "xyz"),
    *(f"accel.bias.{a}" for a in "xyz"),
    *(f"accel.misalignment.{p}" for p in ("xy", "xz", "yx", "yz", "zx", "zy")),
    *(f"accel.scale_factor.{a}" for a in "xyz"),
    *(f"accel.quantization.{a}" for a in "xyz"),
    *(f"accel.lag.{a}" for a in "xyz"),
    *(f"accel.nonlinearity.{a}" for a in "xyz"),
    *(f"accel.cross_coupling.{p}" for p in ("xy", "xz", "yx", "yz", "zx", "zy")),
    *(f"accel.limit.{a}" for a in "xyz"),
)


@pytest.mark.parametrize("name", SENSOR_SET_NAMES)
def test_bundled_sets_load(name):
    s = load_sensor_set(name)
    assert s.name == name
    for src in s.sources:
        assert src.ref, f"{src.name} in {name} has no ref (source of the number)"


def test_default_is_thesis_laser():
    assert DEFAULT_SENSOR_SET == "thesis-laser"


def test_thesis_laser_names_and_values():
    s = load_sensor_set("thesis-laser")
    assert s.names == THESIS_LASER_NAMES
    expect = {
        "gyro.bias.x": 0.01 * DEG_HR,
        "gyro.misalignment.xy": 5e-5,
        "gyro.scale_factor.x": 5e-6,
        "gyro.random_walk.x": 0.005 * math.pi / 180.0 / 60.0,  # rad/sqrt(s)
        "gyro.quantization.x": 1.57 * ARCSEC,
        "accel.bias.x": 50e-6 * G0,
        "accel.misalignment.zy": 5e-5,
        "accel.scale_factor.y": 100e-6,
        "accel.quantization.z": G0 / 32000.0,
        "accel.lag.x": 1e-6,
        "accel.nonlinearity.x": 40e-6 / G0,
        "accel.cross_coupling.yx": 19.6e-6 / G0,
        "accel.limit.x": 10.0 * G0,
    }
    for name, value in expect.items():
        assert s.source(name).tolerance == pytest.approx(value, rel=RTOL), name


def test_thesis_2dof_values():
    s = load_sensor_set("thesis-2dof")
    assert s.source("gyro.misalignment.xz").tolerance == pytest.approx(1e-4, rel=RTOL)
    assert s.source("gyro.scale_factor.y").tolerance == pytest.approx(50e-6, rel=RTOL)
    assert s.source("gyro.g_dependent.xy").tolerance == pytest.approx(0.04 * DEG_HR / G0, rel=RTOL)
    assert s.source("gyro.g2_dependent.yz").tolerance == pytest.approx(
        0.05 * DEG_HR / G0**2, rel=RTOL
    )
    assert "gyro.lag.x" in s
    assert "gyro.random_walk.x" not in s
    assert s.gyro_model == "two-dof"


@pytest.mark.parametrize("name", ["thesis-laser", "thesis-2dof"])
def test_thesis_signs_follow_axis_mapping(name):
    for src in load_sensor_set(name).sources:
        assert src.sign == thesis_axis_sign(src.name), src.name


def test_grades_are_ordered():
    tac, nav = load_sensor_set("tactical"), load_sensor_set("navigation")
    for name in ("gyro.bias.x", "gyro.random_walk.x", "accel.bias.x", "gyro.scale_factor.x"):
        assert nav.source(name).tolerance < tac.source(name).tolerance
    assert len(load_sensor_set("ideal")) == 0


def test_inline_override_of_one_axis():
    base = load_sensor_set("thesis-laser")
    s = load_sensor_set({"set": "thesis-laser", "gyro": {"bias": {"x": "0.02 deg/hr"}}})
    assert s.source("gyro.bias.x").tolerance == pytest.approx(0.02 * DEG_HR, rel=RTOL)
    assert s.source("gyro.bias.y").tolerance == base.source("gyro.bias.y").tolerance
    assert s.source("gyro.bias.z").sign == -1  # inherited sign
    assert s.names == base.names


def test_inline_bare_value_all_and_new_term():
    s = load_sensor_set(
        {
            "set": "ideal",
            "name": "mine",
            "gyro": {"bias": "1 deg/hr", "misalignment": {"all": "1 mrad", "zy": "2 mrad"}},
            "accel": {"quantization": {"all": "0.001 ft/s"}},
        }
    )
    assert s.name == "mine"
    assert [src.tolerance for src in s.select("gyro.bias")] == [pytest.approx(DEG_HR)] * 3
    assert s.source("gyro.misalignment.xy").tolerance == pytest.approx(1e-3)
    assert s.source("gyro.misalignment.zy").tolerance == pytest.approx(2e-3)
    assert s.source("accel.quantization.x").tolerance == pytest.approx(0.0003048)
    assert s.source("gyro.bias.x").display_unit == "deg/hr"


def test_signs_table_longest_pattern_wins():
    s = load_sensor_set(
        {"set": "thesis-laser", "signs": {"gyro.bias": -1, "gyro.bias.y": 1, "accel": 1}}
    )
    assert [src.sign for src in s.select("gyro.bias")] == [-1, 1, -1]
    assert all(src.sign == 1 for src in s.select("accel"))


def test_toml_file_path(tmp_path):
    path = tmp_path / "imu.toml"
    path.write_text('name = "file-imu"\n[gyro.bias]\nall = "0.1 deg/hr"\n')
    s = load_sensor_set(str(path))
    assert s.name == "file-imu"
    assert s.names == ("gyro.bias.x", "gyro.bias.y", "gyro.bias.z")


# --- validation paths --------------------------------------------------------------------------


def test_toml_negative_tolerance():
    """Refused naming the key once and the value as typed (not its SI value)."""
    with pytest.raises(
        LinerrError, match=r"^sensors\.gyro\.bias\.x: '-0\.01 deg/hr' is negative; a tolerance"
    ):
        load_sensor_set({"gyro": {"bias": {"x": "-0.01 deg/hr"}}})
    with pytest.raises(LinerrError, match=r"^sensors\.gyro\.bias: '-1 deg/hr' is negative"):
        load_sensor_set({"gyro": {"bias": "-1 deg/hr"}})


def test_toml_wrong_unit_dimension():
    with pytest.raises(UnitError, match=r"sensors\.gyro\.bias\.x.*expected angular_rate"):
        load_sensor_set({"gyro": {"bias": {"x": "50 ug"}}})
    with pytest.raises(UnitError, match=r"sensors\.accel\.quantization: "):
        load_sensor_set({"accel": {"quantization": "1.57 arcsec"}})


def test_toml_unknown_term():
    with pytest.raises(LinerrError, match=r'sensors\.gyro\.bais: unknown term "bais", allowed'):
        load_sensor_set({"gyro": {"bais": "0.01 deg/hr"}})


def test_toml_wrong_axis_name():
    with pytest.raises(
        LinerrError, match=r'sensors\.gyro\.bias\.q: unknown axis "q", allowed x, y, z'
    ):
        load_sensor_set({"set": "thesis-laser", "gyro": {"bias": {"q": "0.02 deg/hr"}}})
    with pytest.raises(LinerrError, match=r"sensors\.accel\.misalignment\.yy: unknown axis pair"):
        load_sensor_set({"accel": {"misalignment": {"yy": "1e-5"}}})


def test_toml_unknown_sensor_and_top_key():
    with pytest.raises(ScenarioError, match=r'sensors\.gyros: unknown key "gyros"'):
        load_sensor_set({"gyros": {}})


def test_toml_bad_sign():
    with pytest.raises(ScenarioError, match=r"sensors\.signs\.gyro\.bias\.x: sign must be"):
        load_sensor_set({"set": "thesis-laser", "signs": {"gyro.bias.x": 0}})
    with pytest.raises(ScenarioError, match=r"matches no source"):
        load_sensor_set({"set": "thesis-laser", "signs": {"gyro.g_dependent": -1}})


def test_toml_unknown_set_and_bad_tables(tmp_path):
    with pytest.raises(ScenarioError, match=r'unknown sensor set "thesis-lazer", allowed'):
        load_sensor_set("thesis-lazer")
    with pytest.raises(ScenarioError, match=r"expected a table"):
        load_sensor_set({"gyro": "0.01 deg/hr"})
    with pytest.raises(ScenarioError, match=r"\.ref: must be a string"):
        load_sensor_set({"gyro": {"bias": {"all": "1 deg/hr", "ref": 3}}})
    with pytest.raises(ScenarioError, match=r"not found"):
        load_sensor_set(str(tmp_path / "missing.toml"))
    circular = tmp_path / "loop.toml"
    circular.write_text(f'set = "{circular}"\n')
    with pytest.raises(ScenarioError, match=r"circular base sets"):
        load_sensor_set(str(circular))


def test_where_prefix_in_messages():
    with pytest.raises(LinerrError, match=r"^thesis\.toml: sensors\.gyro\.bias\.x: '-1 deg/hr' is"):
        load_sensor_set({"gyro": {"bias": {"x": "-1 deg/hr"}}}, where="thesis.toml: sensors")


def test_sensor_set_pickles_to_an_equal_set() -> None:
    import pickle

    original = load_sensor_set("thesis-laser")
    copy = pickle.loads(pickle.dumps(original))
    assert copy == original
    assert copy.source("gyro.bias.x") == original.source("gyro.bias.x")


@pytest.mark.parametrize(
    ("table", "pattern"),
    [
        (
            {"gyro": {"bias": "1e308 deg/hr"}},
            r"sensors\.gyro\.bias\.x: 1e\+308 deg/hr is above the "
            r"plausible 10 deg/s for gyro\.bias; if it is meant, add allow_implausible = "
            r"\[\"gyro\.bias\"\]",
        ),
        (
            {"accel": {"bias": {"z": "0.5 g"}}},
            r"sensors\.accel\.bias\.z: 0\.5 g is above the "
            r"plausible 0\.1 g",
        ),
        (
            {"accel": {"scale_factor": "20 %"}},
            r"accel\.scale_factor\.x: 20 % is above the "
            r"plausible 10 %",
        ),
    ],
)
def test_implausible_values_refused(table: dict, pattern: str) -> None:
    with pytest.raises(ScenarioError, match=pattern):
        parse_sensor_set({"set": "thesis-laser", **table})


def test_implausible_values_allowed_when_named() -> None:
    sset = parse_sensor_set(
        {"set": "thesis-laser", "gyro": {"bias": "100 deg/s"}, "allow_implausible": ["gyro.bias"]}
    )
    assert sset.source("gyro.bias.y").tolerance == pytest.approx(math.radians(100.0), rel=1e-12)
    assert parse_sensor_set(
        {"set": "thesis-laser", "accel": {"bias": "1 g"}, "allow_implausible": True}
    ).source("accel.bias.x").tolerance == pytest.approx(9.80665, rel=1e-12)
    with pytest.raises(ScenarioError, match=r"allow_implausible: unknown term \"gyro\.bais\""):
        parse_sensor_set({"set": "thesis-laser", "allow_implausible": ["gyro.bais"]})


def test_bundled_sets_are_plausible() -> None:
    for name in SENSOR_SET_NAMES:
        load_sensor_set(name)  # raises if a bundled value is above PLAUSIBLE_MAX
    from linerr.sensors.spec import PLAUSIBLE_MAX, TERMS

    assert set(PLAUSIBLE_MAX) == set(TERMS)  # every term has a stated range


@pytest.mark.parametrize("name", SENSOR_SET_NAMES)
def test_sensor_set_toml_round_trips(name: str) -> None:
    """The expanded table parses back to the same set: names, tolerances, signs, units, refs."""
    import tomllib

    from linerr.sensors import sensor_set_toml

    original = load_sensor_set(name)
    again = parse_sensor_set(tomllib.loads(sensor_set_toml(original, table="")))
    assert again.names == original.names
    for a, b in zip(original.sources, again.sources, strict=True):
        assert b.tolerance == pytest.approx(a.tolerance, rel=1e-14, abs=0.0)
        assert (b.sign, b.display_unit, b.ref) == (a.sign, a.display_unit, a.ref)
    assert (again.name, again.gyro_model, again.accel_model) == (
        original.name,
        original.gyro_model,
        original.accel_model,
    )


def test_scenario_show_expand_is_the_same_scenario() -> None:
    from click.testing import CliRunner

    from linerr.cli import main
    from linerr.scenario import load_scenario, parse_scenario

    result = CliRunner().invoke(main, ["scenario", "show", "thesis", "--expand"])
    assert result.exit_code == 0, result.output
    assert "[sensors.gyro.bias]" in result.output
    assert 'x = "0.01 deg/hr"' in result.output
    import tomllib

    expanded = parse_scenario(tomllib.loads(result.output), source="expanded.toml")
    bundled = load_scenario("thesis")
    assert expanded.sensors().names == bundled.sensors().names
    for a, b in zip(bundled.sensors().sources, expanded.sensors().sources, strict=True):
        assert (b.tolerance, b.sign) == (pytest.approx(a.tolerance, rel=1e-12), a.sign)
    assert expanded.limits == bundled.limits
    assert expanded.analysis == bundled.analysis


# ------------------------------------------------------------ bias instability (Gauss-Markov)
def _gm_table(**gyro):
    return {"set": "ideal", "gyro": {"bias_instability": gyro}}


def test_bias_instability_in_a_set_and_round_trip():
    from linerr.sensors import parse_sensor_set, sensor_set_toml
    from linerr.tomlfile import parse_toml_text

    s = parse_sensor_set(
        {
            "set": "tactical",
            "gyro": {"bias_instability": {"all": "0.5 deg/hr", "correlation_time": "5 min"}},
            "accel": {
                "bias_instability": {
                    "all": "50 ug",
                    "correlation_time": {"all": "600 s", "z": "100 s"},
                }
            },
        }
    )
    src = s.source("gyro.bias_instability.z")
    assert src.tolerance == pytest.approx(0.5 * math.pi / 180 / 3600, rel=1e-12)
    assert src.correlation_time == pytest.approx(300.0, rel=1e-12)
    assert s.source("accel.bias_instability.z").correlation_time == pytest.approx(100.0)
    assert s.source("accel.bias_instability.x").correlation_time == pytest.approx(600.0)
    text = sensor_set_toml(s, table="")
    back = parse_sensor_set(parse_toml_text(text, "round-trip"))
    for a, b in zip(s.sources, back.sources, strict=True):
        assert a.name == b.name
        assert b.tolerance == pytest.approx(a.tolerance, rel=1e-14)
        assert b.correlation_time == pytest.approx(a.correlation_time, rel=1e-14)


@pytest.mark.parametrize(
    ("table", "match"),
    [
        ({"all": "0.5 deg/hr"}, "needs correlation_time"),
        ("0.5 deg/hr", "needs correlation_time"),
        ({"all": "0.5 deg/hr", "correlation_time": "0 s"}, r"correlation_time\.all: must be > 0"),
        ({"all": "0.5 deg/hr", "correlation_time": "-3 s"}, "must be > 0"),
        ({"all": "0.5 deg/hr", "correlation_time": "300"}, "correlation_time"),
        ({"all": "0.5 deg/hr", "correlation_time": "300 m"}, "correlation_time"),
        ({"all": "0.5", "correlation_time": "300 s"}, r"bias_instability\.all"),
        ({"all": "-0.5 deg/hr", "correlation_time": "300 s"}, r"'-0\.5 deg/hr' is negative"),
        ({"all": "0.5 deg/hr", "correlation_time": {"q": "3 s"}}, r'unknown axis "q"'),
    ],
)
def test_bias_instability_bad_tables(table, match):
    from linerr.sensors import parse_sensor_set

    with pytest.raises(LinerrError, match=match):
        parse_sensor_set({"set": "ideal", "gyro": {"bias_instability": table}})


def test_correlation_time_refused_on_other_terms():
    from linerr.sensors import parse_sensor_set

    with pytest.raises(LinerrError, match="only a Gauss-Markov term"):
        parse_sensor_set(
            {"set": "ideal", "gyro": {"bias": {"all": "1 deg/hr", "correlation_time": "1 s"}}}
        )
