"""Reduced validation of the thesis mission (30 min, N = 200, one seed): the issue's bar."""

from __future__ import annotations

import json

import pytest

from linerr.scenario import load_scenario
from linerr.validate import MC_BAR_OUTPUTS, NRMS_BAR, OUTPUT_CLASS, build_cases
from linerr.validate.runner import run_validation


@pytest.fixture(scope="module")
def reduced():
    return run_validation(load_scenario("thesis"), n_runs=200, seeds=(11,), durations=(1800.0,))


def test_case_list_covers_every_term():
    from linerr.sensors import load_sensor_set

    cases = build_cases(load_sensor_set("thesis-laser"))
    labels = {c.label for c in cases}
    assert {
        "gyro",
        "accel",
        "all",
        "gyro@50%",
        "all@50%",
        "gyro.bias.x",
        "gyro.bias.x@10x",
    } <= labels
    assert not any("random_walk" in c.label or "quantization" in c.label for c in cases)


@pytest.mark.slow
def test_reduced_validation_meets_the_bar(reduced):
    r = reduced
    bar_cases = [c for c in r.cases if c.bar is not None and c.scored]
    assert len(bar_cases) > 300
    for c in bar_cases:
        assert c.nrms <= NRMS_BAR[OUTPUT_CLASS[c.output]], (c.case.label, c.output, c.nrms)
    assert not r.failures()
    for o in MC_BAR_OUTPUTS:
        m = r.monte_carlo[0].outputs[o]
        assert m.n_tested > 1000
        assert m.passed, (o, m.summary())
    assert all(a.passed for a in r.analytic)
    assert r.passed


@pytest.mark.slow
def test_json_schema(reduced, tmp_path):
    from linerr.validate import write_validation_report

    d = json.loads(json.dumps(reduced.to_dict(), allow_nan=False))
    for key in ("cases", "monte_carlo", "computational_error", "analytic", "thesis", "summary"):
        assert key in d
    case = d["cases"][0]
    for key in ("source", "output", "nrms", "peak_diff", "final_diff", "scored"):
        assert key in case
    assert d["monte_carlo"]["n_runs"] == 200
    assert set(MC_BAR_OUTPUTS) <= set(d["monte_carlo"]["fraction_inside"])
    seed = d["monte_carlo"]["per_seed"][0]
    assert set(MC_BAR_OUTPUTS) <= set(seed["max_statistic"]) & set(seed["critical"])
    assert set(d["computational_error"]) >= {"v_north", "lat", "yaw"}
    assert {c["id"] for c in d["thesis"]} >= {"gyro_scale_factor_roll_steps", "all_gyro_84min"}
    md = write_validation_report(reduced, tmp_path / "out")
    assert md.exists()
    assert (tmp_path / "out" / "validation.json").exists()
    assert (tmp_path / "out" / "figures" / "monte_carlo.png").stat().st_size > 1000
    assert "Thesis comparison" in md.read_text()
    # the figures drawn in this process instead of the pool: the same files, byte for byte
    one = write_validation_report(reduced, tmp_path / "one", workers=1)
    figures = [f"figures/{p.name}" for p in (md.parent / "figures").iterdir()]
    assert len(figures) == 4
    for name in ("validation.md", *figures):
        assert (one.parent / name).read_bytes() == (md.parent / name).read_bytes(), name


def test_bad_arguments():
    from linerr.errors import LinerrError

    with pytest.raises(LinerrError, match="n_runs"):
        run_validation(load_scenario("thesis"), n_runs=1)
    with pytest.raises(LinerrError, match="durations"):
        run_validation(load_scenario("thesis"), n_runs=0, durations=(-5.0,))
