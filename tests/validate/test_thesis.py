"""The thesis-claims table: small claim functions, and the structural claim from the structure
module's result."""

from __future__ import annotations

from typing import Any

import pytest

from linerr.validate.structural import StructuralCase
from linerr.validate.thesis import CLAIMS, FT, NMI, ClaimContext, thesis_claims

LIMITS = {"velocity": 3.0 * FT, "position_rate": NMI / 3600.0, "position_floor": 0.1 * NMI}


def _case(coupling: str, v_north: float, lat: float) -> StructuralCase:
    return StructuralCase(
        coupling=coupling,
        station=10.6,
        rms={"v_north": abs(v_north), "v_east": 0.0, "lat": abs(lat), "lon": 0.0},
        final={"v_north": v_north, "v_east": 0.0, "lat": lat, "lon": 0.0},
        explained={"first": {"v_north": 0.9997, "v_east": None, "lat": 0.9998, "lon": None}},
    )


@pytest.fixture(scope="module")
def claims_30(thesis_budget: Any, thesis_trajectory: Any) -> list[Any]:
    return thesis_claims(thesis_budget, None, thesis_trajectory, LIMITS)


def test_every_claim_function_is_small() -> None:
    import inspect

    for fn in CLAIMS:
        assert len(inspect.getsource(fn).splitlines()) < 110, fn.__name__


def test_table_order_and_no_84_min(claims_30: list[Any]) -> None:
    ids = [c.id for c in claims_30]
    assert ids[0] == "gyro_bias_yaw_ramp"
    assert ids[-1] == "structural_modes"
    assert "all_gyro_84min" not in ids  # no 84-min budget given
    assert len(ids) == len(set(ids))


def test_structural_claim_without_cases(claims_30: list[Any]) -> None:
    c = claims_30[-1]
    assert c.verdict == "not compared"
    assert "were not run" in c.sentence


def test_structural_claim_reports_the_structure_result(
    thesis_budget: Any, thesis_trajectory: Any
) -> None:
    cases = [_case("kinematic", 1.2e-5, 3.5e-3), _case("additive", -1.0592, -1439.93)]
    ctx = ClaimContext(thesis_budget, None, [], 3.0 * FT, NMI / 3600.0, 0.1 * NMI, cases)
    (c,) = CLAIMS[-1](ctx)
    assert c.id == "structural_modes"
    assert c.numbers["v_north_final_ft_s[additive]"] == pytest.approx(-1.0592 / FT)
    assert c.numbers["lat_final_nmi[additive]"] == pytest.approx(-1439.93 / NMI)
    assert c.numbers["lat_explained_first_order[additive]"] == 0.9998
    # -3.48 ft/s and 0.78 nmi against the thesis's -18 ft/s and 3.6 nmi: beyond a factor 3
    assert c.verdict == "differs"
    assert "-3.48 ft/s" in c.sentence
    assert "-0.778 nmi" in c.sentence
    # at a station where bending gives the thesis's size, the claim agrees
    near = [_case("additive", -17.5 * FT, 3.9 * NMI)]
    ctx2 = ClaimContext(thesis_budget, None, [], 3.0 * FT, NMI / 3600.0, 0.1 * NMI, near)
    assert CLAIMS[-1](ctx2)[0].verdict == "agrees"
