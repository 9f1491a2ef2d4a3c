"""The linear-versus-nonlinear case list with the baro reference's terms (linerr.validate.cases)."""

from __future__ import annotations

from typing import Any

import numpy as np

from linerr.baro import BaroErrors
from linerr.validate.cases import build_cases, nonlinear_outputs, run_case


def test_baro_terms_are_cases(thesis_scenario: Any) -> None:
    ss = thesis_scenario.sensors()
    plain = build_cases(ss, include_10x=False, include_50=False)
    cases = build_cases(ss, include_10x=False, include_50=False, baro=BaroErrors(bias=5.0, lag=0.1))
    labels = [c.label for c in cases]
    assert "baro.bias.alt" in labels
    assert "baro.lag.alt" in labels
    assert "baro.scale_factor.alt" not in labels  # off (zero)
    assert "baro" in labels
    assert "baro.lag" in labels
    all_case = next(c for c in cases if c.label == "all")
    assert "baro.bias.alt" in all_case.names
    assert len(cases) == len(plain) + 5  # two sources, the baro group and two term groups


def test_run_case_switches_on_only_the_case_terms(
    thesis_scenario: Any, thesis_trajectory: Any
) -> None:
    from linerr.nav import simulate
    from linerr.propagate import error_budget
    from linerr.validate.metrics import noise_floors

    ss = thesis_scenario.sensors()
    baro = BaroErrors(bias=10.0, scale_factor=1e-3, lag=0.05)
    opts = thesis_scenario.simulator_options()
    bud = error_budget(thesis_trajectory, ss, vertical=opts["vertical"], baro=baro)
    ideal = nonlinear_outputs(simulate(thesis_trajectory, None, **opts))
    floors = noise_floors(ss, thesis_trajectory.earth)
    cases = {c.label: c for c in build_cases(ss, baro=baro)}
    for label in ("baro.bias.alt", "baro@50%"):
        res, _ = run_case(
            cases[label],
            thesis_trajectory,
            ss,
            bud.responses,
            ideal,
            floors,
            sim_options=opts,
            baro=baro,
        )
        by = {r.output: r for r in res}
        # the altitude follows the reference: scored and within the position bar (1 %)
        assert by["alt"].scored
        assert by["alt"].passed, (label, by["alt"].nrms)
        # a baro term moves the horizontal channel a little (the altitude error in the transport
        # rate and gravity: 1.05 m peak for the 10 m bias), and the linear model has that too
        for o in ("lat", "lon"):
            assert by[o].peak_nonlinear < 0.15 * baro.bias
            assert by[o].passed is not False, (label, o, by[o].nrms)
    assert np.isfinite(by["v_up"].nrms)
