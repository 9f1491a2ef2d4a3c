"""The second-answer hook (linerr/report/sections/alignment.py): both answers side by side."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from linerr.report.context import Context
from linerr.report.sections.alignment import second_answer_section, wants_second_answer
from linerr.scenario import bundled_scenario_text, load_scenario


def _short(folder: Path) -> Any:
    text = bundled_scenario_text("thesis").replace('name = "thesis"', 'name = "thesis-short"')
    text = text.replace('sensor_rate = "50 Hz"', 'duration = "300 s"\nsensor_rate = "50 Hz"')
    path = folder / "short.toml"
    path.write_text(text, encoding="utf-8")
    return load_scenario(path)


def test_the_same_scenario_twice_gives_the_same_two_answers(tmp_path: Path) -> None:
    sc = _short(tmp_path)
    ctx = Context(sc, tmp_path, svg=False)
    assert not wants_second_answer(ctx)  # no second scenario: the section is left out
    ctx.second = _short(tmp_path)
    assert wants_second_answer(ctx)
    ctx.trajectory = sc.trajectory()
    ctx.sensor_set = sc.sensors()
    ctx.budget = sc.budget(trajectory=ctx.trajectory)
    sec = second_answer_section(ctx)
    table = next(b for b in sec.blocks if getattr(b, "name", "") == "second_answer")
    assert [r[0] for r in table.data] == [
        "statistical",
        "guaranteed (worst case, every sign)",
        "thesis's deterministic run (signed)",
    ]
    for row in table.data:
        assert row[1] == row[2]  # the nominal set's tightest limit, both scenarios
        assert float(row[3]) == float(row[4])  # the allocated cost, both scenarios
        assert np.isfinite(float(row[3]))
