"""Tests of linerr.scenario: loading, defaults, and every bad-input path of the loader."""

from __future__ import annotations

import copy
import math
import tomllib
from pathlib import Path
from typing import Any

import pytest

from linerr.errors import LinerrError, ScenarioError
from linerr.scenario import (
    AnalysisOptions,
    bundled_scenario_names,
    bundled_scenario_text,
    load_scenario,
    parse_scenario,
)

NMI = 1852.0  # m
FT = 0.3048  # m


def thesis_raw() -> dict[str, Any]:
    return tomllib.loads(bundled_scenario_text("thesis"))


def with_change(path: str, value: Any) -> dict[str, Any]:
    """The thesis scenario with one key set (``a.b`` or ``limits[1].max``); value None deletes."""
    raw = copy.deepcopy(thesis_raw())
    node: Any = raw
    parts = path.replace("]", "").replace("[", ".").split(".")
    for part in parts[:-1]:
        node = node[int(part)] if part.isdigit() else node.setdefault(part, {})
    last = parts[-1]
    if value is None:
        del node[last]
    else:
        node[int(last) if last.isdigit() else last] = value
    return raw


def test_bundled_thesis_loads_with_documented_defaults() -> None:
    sc = load_scenario()
    assert sc.name == "thesis"
    assert sc.source == "bundled:thesis"
    assert sc.earth_model == "thesis"
    assert sc.analysis.sensor_rate == 50.0
    assert sc.analysis.nav_rate == 5.0
    assert sc.analysis.algorithm == "thesis"
    assert sc.analysis.seed == 1979
    assert len(sc.sha256) == 64
    assert "thesis" in bundled_scenario_names()


def test_thesis_limits_are_the_spec() -> None:
    limits = {lim.output: lim for lim in load_scenario("thesis").limits}
    pos = limits["horizontal_position"]
    assert pos.rate == pytest.approx(NMI / 3600.0, rel=1e-12)
    assert pos.bound(3600.0) == pytest.approx(NMI, rel=1e-12)
    assert pos.bound(60.0) == pytest.approx(0.1 * NMI, rel=1e-12)  # the floor in the first minutes
    assert limits["v_north"].max == pytest.approx(3 * FT, rel=1e-12)
    assert limits["v_east"].bound(1000.0) == pytest.approx(3 * FT, rel=1e-12)
    assert limits["v_east"].end == math.inf


def test_minimal_scenario_gets_defaults() -> None:
    sc = parse_scenario({"profile": {"preset": "thesis"}}, source="mini.toml")
    assert sc.analysis == AnalysisOptions()
    assert sc.limits == ()
    assert sc.name == "mini"


def test_load_from_file_and_hash_changes_with_text(tmp_path: Path) -> None:
    text = bundled_scenario_text("thesis")
    a = tmp_path / "a.toml"
    a.write_text(text)
    b = tmp_path / "b.toml"
    b.write_text(text + "\n# a comment\n")
    sa, sb = load_scenario(a), load_scenario(b)
    assert sa.source == str(a)
    assert sa.sha256 != sb.sha256
    assert sa.analysis == sb.analysis


def test_scenario_is_frozen() -> None:
    sc = load_scenario()
    with pytest.raises(AttributeError):
        sc.name = "other"  # type: ignore[misc]


@pytest.mark.parametrize(
    ("path", "value", "match"),
    [
        ("bogus", {}, r"bogus: unknown key; allowed: scenario, earth"),
        ("scenario.title", "x", r"scenario\.title: unknown key"),
        ("scenario.name", 3, r"scenario\.name: must be a string, got 3"),
        (
            "earth.model",
            "flat",
            r"earth\.model: unknown model 'flat'; allowed: thesis, spherical, wgs84",
        ),
        ("earth.radius", "1 m", r"earth\.radius: unknown key; allowed: model"),
        ("analysis", "fast", r"analysis: must be a table, got str 'fast'"),
        ("analysis.rate", "5 Hz", r"analysis\.rate: unknown key; allowed: duration"),
        ("analysis.nav_rate", "5 m", r"analysis\.nav_rate: .*expected frequency"),
        (
            "analysis.nav_rate",
            "3 Hz",
            r"sensor_rate / nav_rate must be a whole number >= 1, got 50 / 3",
        ),
        ("analysis.nav_rate", "100 Hz", r"sensor_rate / nav_rate must be a whole number >= 1"),
        (
            "analysis.sensor_rate",
            "-50 Hz",
            r"analysis\.sensor_rate: must be positive, got '-50 Hz'",
        ),
        (
            "analysis.output_rate",
            "10 Hz",
            r"analysis\.output_rate: must not exceed nav_rate \(5 Hz\)",
        ),
        ("analysis.duration", "0 s", r"analysis\.duration: must be positive"),
        ("analysis.duration", True, r"analysis\.duration: must be a quantity string"),
        (
            "analysis.algorithm",
            "rk4",
            r"analysis\.algorithm: unknown algorithm 'rk4'; allowed: thesis, exact",
        ),
        ("analysis.monte_carlo_runs", 0, r"analysis\.monte_carlo_runs: must be >= 1, got 0"),
        (
            "analysis.monte_carlo_runs",
            2.5,
            r"analysis\.monte_carlo_runs: must be an integer, got 2\.5",
        ),
        ("analysis.seed", -1, r"analysis\.seed: must be >= 0, got -1"),
        ("limits", {"output": "v_north"}, r"limits: must be an array of tables"),
        (
            "limits[1].output",
            "speed",
            r"limits\[1\]\.output: unknown output 'speed'; allowed: roll",
        ),
        ("limits[1].max", "-3 ft/s", r"limits\[1\]\.max: must be positive, got '-3 ft/s'"),
        ("limits[1].max", "3 ft", r"limits\[1\]\.max: .*expected velocity"),
        ("limits[1].rate", "1 ft/s", r"limits\[1\]: give exactly one of 'max' or 'rate'"),
        ("limits[0].rate", None, r"limits\[0\]: give exactly one of 'max' or 'rate'"),
        ("limits[0].floor", "-1 nmi", r"limits\[0\]\.floor: must not be negative"),
        ("limits[0].colour", "red", r"limits\[0\]\.colour: unknown key"),
        ("limits[1].start", "10 min", r"limits\[1\]\.start"),
    ],
)
def test_bad_scenario_names_key_path(path: str, value: Any, match: str) -> None:
    raw = with_change(path, value)
    if path == "limits[1].start":  # a window that ends before it starts
        raw["limits"][1]["end"] = "5 min"
        match = r"limits\[1\]: time window \['10 min', '5 min'\] \(start, end\) is empty"
    with pytest.raises(ScenarioError, match=match):
        parse_scenario(raw, source="bad.toml")


def test_error_message_starts_with_the_file_name() -> None:
    with pytest.raises(ScenarioError, match=r"^bad\.toml: earth\.model"):
        parse_scenario(with_change("earth.model", "flat"), source="bad.toml")


def test_velocity_limit_cannot_have_a_rate() -> None:
    raw = with_change("limits[1].max", None)
    raw["limits"][1]["rate"] = "1 ft/s/hr"
    with pytest.raises(
        ScenarioError, match=r"limits\[1\]\.rate: a rate limit applies to positions"
    ):
        parse_scenario(raw, source="bad.toml")


def test_missing_profile_is_an_error() -> None:
    with pytest.raises(ScenarioError, match=r"profile: missing"):
        parse_scenario(with_change("profile", None), source="bad.toml")


def test_unknown_bundled_name_lists_bundled() -> None:
    with pytest.raises(ScenarioError, match=r"unknown bundled scenario 'nope'; bundled: .*thesis"):
        load_scenario("nope")


def test_missing_file_and_bad_toml(tmp_path: Path) -> None:
    with pytest.raises(ScenarioError, match=r"missing\.toml: scenario file not found"):
        load_scenario(tmp_path / "missing.toml")
    bad = tmp_path / "broken.toml"
    bad.write_text("[analysis\nnav_rate = 5")
    with pytest.raises(ScenarioError, match=r"broken\.toml: not valid TOML"):
        load_scenario(bad)


def test_structure_table_is_validated_at_load_time() -> None:
    raw = thesis_raw()
    raw["structure"] = {"coupling": "glued"}
    with pytest.raises(ScenarioError, match=r"bad\.toml: structure.*coupling.*glued"):
        parse_scenario(raw, source="bad.toml")
    raw["structure"] = {"coupling": "additive", "station": "2 m"}
    cfg = parse_scenario(raw, source="ok.toml").structure()
    assert cfg["coupling"] == "additive"
    assert cfg["station"] == pytest.approx(2.0)


def test_structure_defaults_when_absent() -> None:
    cfg = load_scenario().structure()
    assert cfg["enabled"] is True
    assert len(cfg["spec"].modes) == 6  # three longitudinal and three lateral, as the thesis's F-4


@pytest.mark.parametrize(
    ("path", "value", "pattern"),
    [
        ("analysis.duration", "1e-9 s", r"analysis\.duration: '1e-9 s' is shorter than two output"),
        (
            "analysis.sensor_rate",
            "1e308 Hz",
            r"analysis\.sensor_rate: '1e308 Hz' is outside .*"
            r"1 Hz to 10 kHz",
        ),
        (
            "analysis.vertical_time_constant",
            "1e-6 s",
            r"analysis\.vertical_time_constant: '1e-6 s' is "
            r"outside the range linerr accepts, 2 s \(and 10 navigation periods\) to 1e5 s",
        ),
        ("analysis.monte_carlo_runs", 10**12, r"analysis\.monte_carlo_runs: must be <= 1,000,000"),
    ],
)
def test_analysis_ranges(path: str, value: Any, pattern: str) -> None:
    with pytest.raises(ScenarioError, match=r"^t\.toml: " + pattern):
        parse_scenario(with_change(path, value), source="t.toml")


def test_nine_days_answers_at_load_time_with_the_estimate() -> None:
    """The sample count is checked before anything is allocated (was 14 GB RSS, exit 1)."""
    import time

    start = time.perf_counter()
    with pytest.raises(
        ScenarioError,
        match=r"^t\.toml: analysis\.duration: 777600 s \(216 h\) at 50 Hz is 3\.888e\+07 sensor "
        r"samples, whose trajectory alone needs about 8\.4 GB; at most 10,000,000 samples",
    ):
        parse_scenario(with_change("analysis.duration", "9 day"), source="t.toml")
    assert time.perf_counter() - start < 1.0


def test_trajectory_size_checked_before_the_controls() -> None:
    from linerr.earth import get_earth
    from linerr.profile import generate_trajectory, load_profile

    with pytest.raises(LinerrError, match=r"^duration: 777600 s \(216 h\) at 50 Hz"):
        generate_trajectory(
            load_profile("thesis"), get_earth("thesis"), sensor_rate=50.0, duration=9 * 86400.0
        )


def test_relative_sensor_set_resolves_against_the_scenario_file(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    folder = tmp_path / "study"
    (folder / "imu").mkdir(parents=True)
    (folder / "imu" / "base.toml").write_text('set = "thesis-laser"\n[gyro]\nbias = "0.5 deg/hr"\n')
    (folder / "imu" / "mine.toml").write_text('set = "base.toml"\n[accel]\nbias = "20 ug"\n')
    (folder / "s.toml").write_text(
        '[profile]\npreset = "thesis"\n[sensors]\nset = "imu/mine.toml"\n'
    )
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    sensors = load_scenario(folder / "s.toml").sensors()
    assert sensors.source("gyro.bias.x").tolerance == pytest.approx(
        0.5 * math.pi / 180 / 3600, rel=1e-12
    )
    assert sensors.source("accel.bias.x").tolerance == pytest.approx(20e-6 * 9.80665, rel=1e-12)


# ------------------------------------------------------------------------------ [alignment]
def _with_alignment(table: str) -> str:
    return '[profile]\npreset = "thesis"\n[analysis]\nduration = "2 min"\n' + table


def test_alignment_table_parsed(tmp_path) -> None:
    from linerr.scenario import load_scenario

    p = tmp_path / "a.toml"
    p.write_text(_with_alignment('[alignment]\nmode = "stationary"\nduration = "5 min"\n'))
    sc = load_scenario(p)
    assert sc.alignment.mode == "stationary"
    assert sc.alignment.duration == 300.0
    assert sc.simulator_options()["alignment"] is sc.alignment


def test_alignment_table_errors_name_the_file(tmp_path) -> None:
    import pytest

    from linerr.errors import ScenarioError
    from linerr.scenario import load_scenario

    p = tmp_path / "bad.toml"
    p.write_text(_with_alignment('[alignment]\nmode = "stationary"\nduration = "5"\n'))
    with pytest.raises(ScenarioError, match=r"bad\.toml: alignment\.duration: .*unit"):
        load_scenario(p)
    p.write_text('alignment = "stationary"\n' + _with_alignment(""))
    with pytest.raises(ScenarioError, match=r"alignment: must be a table"):
        load_scenario(p)


def test_bundled_alignment_modes() -> None:
    from linerr.scenario import bundled_scenario_names, load_scenario

    assert "thesis-aligned" in bundled_scenario_names()
    assert load_scenario("thesis").alignment.mode == "truth"
    sc = load_scenario("thesis-aligned")
    assert (sc.alignment.mode, sc.alignment.duration, sc.alignment.levelling_time) == (
        "stationary",
        600.0,
        600.0,
    )
    # the thesis mission and sensor set, plus the issue-19 terms (thesis itself unchanged)
    th = load_scenario("thesis")
    assert sc.analysis == th.analysis
    assert sc.limits == th.limits
    assert sc.profile_raw == th.profile_raw
    assert sc.sensors_raw["set"] == th.sensors_raw["set"]
    extra = {k: v for k, v in sc.sensors_raw.items() if k != "set"}
    assert set(extra) == {"gyro", "accel"}
    assert all(set(v) == {"bias_instability"} for v in extra.values())
    assert set(th.sensors_raw) == {"set"}
    assert sc.gravity() is not None
    assert sc.baro() is not None
    assert th.gravity() is None
    assert th.baro() is None


def test_with_alignment() -> None:
    import pytest

    from linerr.errors import ScenarioError
    from linerr.scenario import load_scenario

    th = load_scenario("thesis")
    al = th.with_alignment({"mode": "stationary", "duration": "10 min"})
    assert al.alignment == load_scenario("thesis-aligned").alignment
    assert th.alignment.mode == "truth"  # the original is unchanged
    with pytest.raises(ScenarioError, match=r"bundled:thesis: alignment\.duration: missing"):
        th.with_alignment({"mode": "stationary"})


# ------------------------------------------------------------------ the [gravity] table
def test_gravity_table_is_optional_and_parsed() -> None:
    from linerr.gravity import TYPICAL

    assert parse_scenario(thesis_raw()).gravity() is None
    raw = thesis_raw()
    raw["gravity"] = dict(TYPICAL)
    sc = parse_scenario(raw)
    g = sc.gravity()
    assert g is not None
    assert g.anomaly == pytest.approx(30e-5, rel=1e-12)
    assert sc.simulator_options()["gravity"] == g
    assert "gravity" not in parse_scenario(thesis_raw()).simulator_options()


def test_baro_table_parsed_and_used() -> None:
    raw = with_change("baro", {"bias": "30 ft", "scale_factor": "0.1 %", "lag": "0.2 s"})
    sc = parse_scenario(raw, source="baro.toml")
    b = sc.baro()
    assert b.bias == pytest.approx(30 * FT)
    assert b.scale_factor == pytest.approx(1e-3)
    assert b.lag == 0.2
    assert sc.simulator_options()["baro"] == b
    assert load_scenario("thesis").baro() is None
    assert "baro" not in load_scenario("thesis").simulator_options()


@pytest.mark.parametrize(
    ("table", "match"),
    [
        ({"anomaly": "30 mGal"}, r"gravity\.anomaly: needs anomaly_correlation_distance"),
        ({"anomaly": "30", "anomaly_correlation_distance": "20 nmi"}, r"gravity\.anomaly"),
        ({"deflection": "-5 arcsec", "deflection_correlation_distance": "9 km"}, "negative"),
        ({"anomaly_rms": "30 mGal"}, 'unknown key "anomaly_rms"'),
    ],
)
def test_bad_gravity_table_fails_at_load(table: dict[str, Any], match: str) -> None:
    raw = thesis_raw()
    raw["gravity"] = table
    with pytest.raises(LinerrError, match=match):
        parse_scenario(raw, source="my.toml")


@pytest.mark.parametrize(
    ("table", "match"),
    [
        ({"bias": 30}, r"baro\.toml: baro\.bias = 30 is not allowed; give a number with its unit"),
        ({"lag": "-0.5 s"}, r"baro\.toml: baro\.lag = \"-0\.5 s\" is not allowed; it must be >= 0"),
        ({"lag": "0.5 ft"}, r"baro\.toml: baro\.lag"),
        ({"drift": "1 m"}, r"baro\.toml: baro\.drift: unknown key"),
    ],
)
def test_bad_baro_table_fails_at_load_time(table: dict[str, Any], match: str) -> None:
    with pytest.raises(LinerrError, match=match):
        parse_scenario(with_change("baro", table), source="baro.toml")


def test_expand_replaces_the_baro_table() -> None:
    from linerr.baro import BaroErrors, baro_toml, parse_baro
    from linerr.scenario import replace_sensors_table

    text = bundled_scenario_text("thesis") + '\n[baro]\nbias = "30 ft"\n'
    out = replace_sensors_table(text, baro_toml(BaroErrors(bias=30 * FT)), table="baro")
    raw = tomllib.loads(out)
    assert set(raw["baro"]) == {"bias", "scale_factor", "reference_altitude", "lag", "noise"}
    assert parse_baro(raw["baro"]).bias == pytest.approx(30 * FT, rel=1e-6)
    assert raw["sensors"] == thesis_raw()["sensors"]


@pytest.mark.parametrize(
    ("path", "value", "key"),
    [
        ("limits[1].max", "3 ft", "limits[1].max"),
        ("analysis.nav_rate", "5 m", "analysis.nav_rate"),
        ("analysis.duration", "20", "analysis.duration"),
        ("limits[0].floor", "0.1 nmi/hr", "limits[0].floor"),
    ],
)
def test_messages_name_the_key_once_and_quote_the_value(path: str, value: Any, key: str) -> None:
    """'limits[1].max: limits[1].max: ...' said the key path twice (issue 17 item 2)."""
    raw = with_change(path, value)
    with pytest.raises(ScenarioError) as info:
        parse_scenario(raw, source="bad.toml")
    message = str(info.value)
    assert message.startswith(f"bad.toml: {key}: ")
    assert message.count(key) == 1
    assert f'"{value}"' in message
