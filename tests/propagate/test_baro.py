"""The baro reference's sources in the linear model (linerr.propagate.baro) and against the
nonlinear simulator."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from linerr.baro import BaroErrors
from linerr.earth import THESIS_EARTH
from linerr.propagate import error_budget
from tests.errormodel.synth import stationary

_CLIMB = {
    "name": "steady-climb",
    "start": {"lat": "40 deg", "lon": "0 deg", "alt": "1000 m", "speed": "150 m/s"},
    "segment": [
        {"type": "level", "duration": "60 s"},
        {"type": "climb", "gamma": "3 deg", "duration": "1500 s"},
    ],
}


@pytest.fixture(scope="module")
def climb() -> Any:
    from linerr.profile import generate_trajectory, parse_profile

    return generate_trajectory(parse_profile(_CLIMB), THESIS_EARTH, sensor_rate=50.0)


def test_bias_at_steady_state_is_the_altitude_error(still_earth: Any) -> None:
    # the third-order loop follows its reference: x3' = k3 (dh - b) = 0 at rest, so dh -> b;
    # after 30 tau the triple pole's transient (t/tau)^2 exp(-t/tau) / 2 is below 1e-9 (a still
    # earth: on the rotating one the altitude error also drives the horizontal channel through
    # the centripetal part of gravity, which feeds back at 3e-6 of the bias)
    tr = stationary(still_earth, duration=3000.0, lat=0.7)
    b = error_budget(tr, None, baro=BaroErrors(bias=10.0), vertical=None)
    alt = b.responses.at_tolerance("alt", "baro.bias.alt")
    assert alt[0] == 0.0
    assert alt[-1] == pytest.approx(10.0, rel=1e-9)
    assert abs(b.responses.at_tolerance("v_up", "baro.bias.alt")[-1]) < 1e-10
    # the budget row and the covariance carry it as a random constant of one sigma = bias
    assert b.covariance.sigma("baro.bias.alt")["alt"][-1] == pytest.approx(10.0, rel=1e-9)
    assert "baro.bias.alt" in b.covariance.budget()


def test_lag_in_a_steady_climb_is_rate_times_tau(climb: Any) -> None:
    tau = 0.5
    b = error_budget(climb, None, baro=BaroErrors(lag=tau))
    rate = -np.asarray(climb.vel_n)[-1, 2]
    assert rate == pytest.approx(150.0 * np.sin(np.radians(3.0)), rel=1e-3)
    alt = b.responses.at_tolerance("alt", "baro.lag.alt")
    # 1500 s = 15 loop time constants into the climb: the transient is below 1e-4 of r tau
    assert alt[-1] == pytest.approx(-rate * tau, rel=1e-4)


def test_scale_factor_follows_the_altitude_above_the_reference(climb: Any) -> None:
    s, h0 = 1e-3, 500.0
    b = error_budget(climb, None, baro=BaroErrors(scale_factor=s, reference_altitude=h0))
    alt = b.responses.at_tolerance("alt", "baro.scale_factor.alt")
    h = float(np.asarray(climb.alt)[-1])
    rate = -float(np.asarray(climb.vel_n)[-1, 2])
    # dh - dh_ref = dh_ref (2 ws^2 s - s^3) / D(s): a ramp reference error s (h - h0) of slope
    # a = s rate is followed with the steady offset a 2 ws^2 / k3 (the loop's gain k2 cancels
    # 2 ws^2 of the gravity feedback, the rest is what x3 integrates)
    vc = b.model.vertical
    ws2 = (vc.k2 - 3.0 / 100.0**2) / 2.0
    expected = s * (h - h0) + s * rate * 2.0 * ws2 / vc.k3
    assert alt[-1] == pytest.approx(expected, rel=1e-4)


@pytest.mark.parametrize(
    ("baro", "name", "bar"),
    [
        # measured NRMS on alt / v_up over 600 s: 3e-4 / 1e-3 (bias), 2e-4 / 9e-4 (scale factor)
        (BaroErrors(bias=10.0), "baro.bias.alt", 2e-3),
        (BaroErrors(scale_factor=2e-3), "baro.scale_factor.alt", 2e-3),
    ],
)
def test_linear_matches_the_simulator(
    thesis_scenario: Any, thesis_trajectory: Any, baro: Any, name: str, bar: float
) -> None:
    from linerr.nav import simulate
    from linerr.validate.cases import difference, nonlinear_outputs

    opts = thesis_scenario.simulator_options()
    b = error_budget(thesis_trajectory, None, vertical=opts["vertical"], baro=baro)
    ideal = nonlinear_outputs(simulate(thesis_trajectory, None, **opts))
    d = difference(nonlinear_outputs(simulate(thesis_trajectory, None, baro=baro, **opts)), ideal)
    for o in ("alt", "v_up"):
        lin = b.responses.at_tolerance(o, name)[: len(d[o])]
        nrms = np.sqrt(np.mean((lin - d[o]) ** 2) / np.mean(d[o] ** 2))
        assert nrms < bar, (o, nrms)
