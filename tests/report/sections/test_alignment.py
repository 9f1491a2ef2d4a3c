"""The second answer (linerr/report/sections/alignment.py): both answers side by side."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from linerr.report.context import Context
from linerr.report.sections.alignment import (
    default_second,
    second_answer_section,
    summary_line,
    wants_second_answer,
)
from linerr.scenario import bundled_scenario_text, load_scenario


def _short(folder: Path) -> Any:
    text = bundled_scenario_text("thesis").replace('name = "thesis"', 'name = "thesis-short"')
    text = text.replace('sensor_rate = "50 Hz"', 'duration = "300 s"\nsensor_rate = "50 Hz"')
    path = folder / "short.toml"
    path.write_text(text, encoding="utf-8")
    return load_scenario(path)


def _context(sc: Any, folder: Path, second: Any) -> Context:
    ctx = Context(sc, folder, svg=False)
    ctx.second = second
    ctx.trajectory = sc.trajectory()
    ctx.sensor_set = sc.sensors()
    ctx.budget = sc.budget(trajectory=ctx.trajectory)
    return ctx


def test_default_second_is_the_other_start() -> None:
    th = load_scenario("thesis")
    aligned = load_scenario("thesis-aligned")
    second = default_second(th)
    # truth start -> the bundled thesis-aligned alignment, everything else the scenario's own
    assert second.alignment == aligned.alignment
    assert second.alignment.mode == "stationary"
    assert (second.name, second.sensors_raw, second.limits) == (th.name, th.sensors_raw, th.limits)
    assert second.profile_raw == th.profile_raw
    # aligned -> the same scenario at truth (its own extra terms kept)
    back = default_second(aligned)
    assert back.alignment.mode == "truth"
    assert back.sensors_raw == aligned.sensors_raw
    assert back.gravity_raw == aligned.gravity_raw


def test_the_same_scenario_twice_gives_the_same_two_answers(tmp_path: Path) -> None:
    sc = _short(tmp_path)
    ctx = _context(sc, tmp_path, None)
    assert not wants_second_answer(ctx)  # no second scenario: the section is left out
    ctx.second = _short(tmp_path)
    assert wants_second_answer(ctx)
    sec = second_answer_section(ctx)
    tables = {getattr(b, "name", ""): b for b in sec.blocks}
    for row in tables["second_answer"].data:
        assert row[2] == row[3], row  # every headline number, both scenarios
    verdicts = tables["second_verdicts"].data
    assert [r[0] for r in verdicts[::3]] == [
        "statistical",
        "guaranteed (worst case, every sign)",
        "thesis's deterministic run (signed)",
    ]
    for row in verdicts:
        assert (row[4], row[5]) == (row[6], row[7])
    for row in tables["second_contributors"].data:
        assert row[1] == row[2]


def test_aligned_answer_is_the_aligned_budget(tmp_path: Path) -> None:
    """The second answer's numbers are the aligned scenario's own linear budget, and the
    aligned start changes them (a test that the second budget is not the first one again)."""
    sc = _short(tmp_path)
    second = default_second(sc)
    ctx = _context(sc, tmp_path, second)
    sec = second_answer_section(ctx)
    table = next(b for b in sec.blocks if getattr(b, "name", "") == "second_answer")
    rows = {r[0]: r for r in table.data}
    ref = second.budget()
    cov = ref.covariance
    expected = {
        "CEP at the end": float(cov.cep()[-1]) / 1852.0,
        "CEP rate at the end": float(cov.cep_rate()[-1]) * 3600.0 / 1852.0,
        "one sigma v_north at the end": float(cov.sigma()["v_north"][-1]) / 0.3048,
        "one sigma v_east at the end": float(cov.sigma()["v_east"][-1]) / 0.3048,
    }
    first = ctx.budget.covariance
    for name, value in expected.items():
        assert float(rows[name][3]) == pytest.approx(value, rel=1e-9), name
    assert float(rows["CEP at the end"][2]) == pytest.approx(float(first.cep()[-1]) / 1852.0)
    assert float(rows["CEP at the end"][3]) != pytest.approx(float(rows["CEP at the end"][2]))
    line = summary_line(ctx)
    assert line is not None
    assert "{ref:sec:second-answer}" in line
    assert "10-min stationary alignment" in line
    assert f"{expected['CEP rate at the end']:.3g} nmi/hr" in line
