"""Spec objects: validation paths, names, groups."""

from __future__ import annotations

import dataclasses

import pytest

from linerr.errors import LinerrError, UnitError
from linerr.sensors import (
    TERMS,
    SensorSet,
    SourceSpec,
    TermSpec,
    load_sensor_set,
    match_sources,
    matches,
    source_names,
)


def test_source_spec_fields_from_term():
    src = SourceSpec("gyro.misalignment.xy", 5e-5, sign=-1)
    assert src.kind == "constant"
    assert src.si_unit == "rad"
    assert src.display_unit == "urad"
    assert (src.sensor, src.term, src.axes, src.axis, src.partner) == (
        "gyro",
        "misalignment",
        "xy",
        0,
        1,
    )
    assert src.deterministic_value == -5e-5
    assert src.display() == "50 urad"


def test_sheet_unit_shows_a_small_angle_as_a_data_sheet_does():
    # written in radians (the thesis's "5e-5 rad"): the term's own unit from TERMS
    mis = SourceSpec("accel.misalignment.xy", 5e-5, display_unit="rad")
    assert mis.display_unit == "rad"  # as written
    assert mis.sheet_unit == TERMS["accel.misalignment"].display_unit == "urad"
    assert SourceSpec("gyro.quantization.x", 7.6e-6, display_unit="rad").sheet_unit == "arcsec"
    # a data-sheet angle unit as written is kept, and so is every non-angle unit
    assert SourceSpec("gyro.misalignment.xy", 5e-5, display_unit="arcsec").sheet_unit == "arcsec"
    assert SourceSpec("gyro.misalignment.xy", 5e-5, display_unit="deg").sheet_unit == "deg"
    assert SourceSpec("gyro.bias.x", 4.8e-8, display_unit="rad/s").sheet_unit == "rad/s"
    thesis = load_sensor_set("thesis-laser")
    angles = [s for s in thesis.sources if s.quantity == "angle"]
    assert angles
    assert all(s.sheet_unit in ("urad", "arcsec") for s in angles)


def test_source_spec_is_frozen():
    src = SourceSpec("accel.bias.z", 1e-3)
    with pytest.raises(dataclasses.FrozenInstanceError):
        src.tolerance = 2.0  # type: ignore[misc]


def test_negative_tolerance_rejected():
    with pytest.raises(LinerrError, match=r"sensors\.gyro\.bias\.x: negative tolerance"):
        SourceSpec("gyro.bias.x", -1e-8)


def test_non_finite_and_non_number_tolerance_rejected():
    with pytest.raises(LinerrError, match=r"must be finite"):
        SourceSpec("gyro.bias.x", float("nan"))
    with pytest.raises(LinerrError, match=r"must be a number"):
        SourceSpec("gyro.bias.x", "0.01 deg/hr")  # type: ignore[arg-type]


def test_zero_limit_rejected():
    with pytest.raises(LinerrError, match=r"limit must be > 0"):
        SourceSpec("accel.limit.x", 0.0)


def test_unknown_axis_rejected():
    with pytest.raises(
        LinerrError, match=r'sensors\.gyro\.bias\.q: unknown axis "q", allowed x, y, z'
    ):
        SourceSpec("gyro.bias.q", 1e-8)


def test_misalignment_on_own_axis_rejected():
    with pytest.raises(
        LinerrError, match=r'unknown axis pair "xx", allowed xy, xz, yx, yz, zx, zy'
    ):
        SourceSpec("gyro.misalignment.xx", 1e-5)


def test_unknown_term_and_sensor_rejected():
    with pytest.raises(
        LinerrError, match=r'sensors\.gyro\.bais: unknown term "bais", allowed bias'
    ):
        SourceSpec("gyro.bais.x", 1e-8)
    with pytest.raises(LinerrError, match=r'unknown sensor "magnetometer"'):
        SourceSpec("magnetometer.bias.x", 1e-8)
    with pytest.raises(LinerrError, match=r"must be <sensor>.<term>.<axes>"):
        SourceSpec("gyro.bias", 1e-8)


def test_bad_sign_rejected():
    with pytest.raises(LinerrError, match=r"sign must be \+1 or -1, got 2"):
        SourceSpec("gyro.bias.x", 1e-8, sign=2)
    with pytest.raises(LinerrError, match=r"sign must be"):
        SourceSpec("gyro.bias.x", 1e-8, sign=True)  # type: ignore[arg-type]


def test_display_unit_of_wrong_dimension_rejected():
    with pytest.raises(UnitError, match=r"gyro\.bias\.x\.display_unit"):
        SourceSpec("gyro.bias.x", 1e-8, display_unit="ug")


def test_term_spec_validation():
    with pytest.raises(LinerrError, match=r"TermSpec.kind"):
        TermSpec("gyro", "x", "sometimes", "angle", "axis", "rad", "")
    with pytest.raises(LinerrError, match=r"TermSpec.quantity"):
        TermSpec("gyro", "x", "constant", "furlong", "axis", "rad", "")
    with pytest.raises(LinerrError, match=r"TermSpec.sensor"):
        TermSpec("baro", "x", "constant", "angle", "axis", "rad", "")
    with pytest.raises(LinerrError, match=r"TermSpec.axes"):
        TermSpec("gyro", "x", "constant", "angle", "diagonal", "rad", "")


def test_every_term_display_unit_has_its_dimension():
    for prefix, term in TERMS.items():
        key = term.axis_keys[0]
        tau = 1.0 if term.kind == "gauss_markov" else 0.0
        src = SourceSpec(f"{prefix}.{key}", 1.0, correlation_time=tau)
        assert src.display_unit == term.display_unit


def test_duplicate_sources_rejected():
    a = SourceSpec("gyro.bias.x", 1e-8)
    with pytest.raises(LinerrError, match=r"duplicate source"):
        SensorSet("dup", (a, a))


def test_sources_sorted_canonically():
    s = SensorSet(
        "t",
        (
            SourceSpec("accel.bias.y", 1e-3),
            SourceSpec("gyro.misalignment.zy", 1e-5),
            SourceSpec("gyro.bias.z", 1e-8),
            SourceSpec("accel.bias.x", 1e-3),
        ),
    )
    assert s.names == ("gyro.bias.z", "gyro.misalignment.zy", "accel.bias.x", "accel.bias.y")


def test_matching_and_groups():
    assert matches("gyro.bias.x", "gyro")
    assert matches("gyro.bias.x", "gyro.bias")
    assert matches("gyro.bias.x", "gyro.bias.x")
    assert not matches("gyro.bias.x", "gyro.bi")
    assert matches("accel.bias.x", "*.bias")
    assert matches("gyro.scale_factor.x", "gyro.*.x")
    assert not matches("gyro.scale_factor.y", "gyro.*.x")
    s = load_sensor_set("thesis-laser")
    assert source_names(s, "gyro.bias") == ("gyro.bias.x", "gyro.bias.y", "gyro.bias.z")
    assert len(source_names(s, "accel.misalignment")) == 6
    assert len(source_names(s, "gyro")) == 18
    assert source_names(s) == s.names
    assert match_sources(s, ["gyro.bias.x", "accel.bias"]) == (
        "gyro.bias.x",
        "accel.bias.x",
        "accel.bias.y",
        "accel.bias.z",
    )


def test_unknown_group_rejected():
    s = load_sensor_set("thesis-laser")
    with pytest.raises(LinerrError, match=r'"gyro.bais" matches no source of set "thesis-laser"'):
        source_names(s, "gyro.bais")
    with pytest.raises(LinerrError, match=r"no source"):
        s.source("gyro.g_dependent.xx")


# ------------------------------------------------------------ bias instability (Gauss-Markov)
def test_bias_instability_terms():
    from linerr.sensors import KINDS, TERMS
    from linerr.sensors.spec import PLAUSIBLE_MAX

    assert "gauss_markov" in KINDS
    for sensor, unit in (("gyro", "deg/hr"), ("accel", "ug")):
        spec = TERMS[f"{sensor}.bias_instability"]
        assert spec.kind == "gauss_markov"
        assert spec.display_unit == unit
        assert f"{sensor}.bias_instability" in PLAUSIBLE_MAX
    src = SourceSpec("gyro.bias_instability.y", 1e-6, correlation_time=300.0)
    assert src.kind == "gauss_markov"
    assert src.correlation_time == 300.0


@pytest.mark.parametrize("tau", [0.0, -5.0, float("inf"), float("nan")])
def test_bias_instability_needs_a_positive_correlation_time(tau):
    with pytest.raises(LinerrError, match=r"gyro\.bias_instability\.x: correlation_time must"):
        SourceSpec("gyro.bias_instability.x", 1e-6, correlation_time=tau)


def test_bias_instability_bad_inputs():
    with pytest.raises(LinerrError, match="negative tolerance"):
        SourceSpec("accel.bias_instability.x", -1e-4, correlation_time=60.0)
    with pytest.raises(LinerrError, match="correlation_time must be a number"):
        SourceSpec("accel.bias_instability.x", 1e-4, correlation_time="60 s")  # type: ignore[arg-type]
    with pytest.raises(LinerrError, match="only allowed on a gauss_markov term"):
        SourceSpec("gyro.bias.x", 1e-6, correlation_time=60.0)
