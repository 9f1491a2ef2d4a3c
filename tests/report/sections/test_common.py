"""Shared section helpers (linerr/report/sections/common.py)."""

from __future__ import annotations

import pytest

from linerr.report.sections.common import group_title, margin_words, term_groups


@pytest.mark.parametrize(
    ("margin", "tol", "text"),
    [
        (0.123, 0.0, "within by 12 %"),
        (0.0, 0.0, "within by 0.00 %"),
        (-0.034, 0.0, "exceeds by 3.4 %"),
        (-0.5, 0.0, "exceeds by 50 %"),
        (-6e-11, 1e-6, "at the limit (0.00 % over, inside the 0.0001 % tolerance)"),
        (-0.05, 0.13, "at the limit (5.0 % over, inside the 13 % tolerance)"),
    ],
)
def test_margins_read_within_or_exceeds_never_a_negative_excess(
    margin: float, tol: float, text: str
) -> None:
    words = margin_words(margin, tolerance=tol)
    assert words == text
    assert "-" not in words


def test_groups_come_from_the_sensor_set_so_new_terms_appear(thesis_scenario: object) -> None:
    from linerr.sensors.spec import SensorSet

    ss = thesis_scenario.sensors()  # type: ignore[attr-defined]
    groups = [g for g, _ in term_groups(ss)]
    assert groups[0].startswith("gyro.")
    assert "accel.bias" in groups
    # drop a term: it leaves every list; nothing is hard-coded
    fewer = SensorSet(ss.name, tuple(s for s in ss.sources if not s.name.startswith("accel.lag")))
    assert "accel.lag" not in [g for g, _ in term_groups(fewer)]
    assert group_title("gyro.scale_factor") == "gyro scale-factor error"
    assert group_title("accel.gauss_markov") == "accelerometer gauss markov"
