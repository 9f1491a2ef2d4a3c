"""Metrics and the noise-floor rule against hand-computed values."""

from __future__ import annotations

import numpy as np
import pytest

from linerr.earth import THESIS_EARTH
from linerr.errors import LinerrError
from linerr.sensors import load_sensor_set
from linerr.validate import compare, final_diff, noise_floors, nrms, peak_diff

TOL = 1e-12  # relative (1)


def test_metrics_by_hand():
    nl = np.array([1.0, -2.0, 3.0, -4.0])
    lin = np.array([1.5, -2.0, 2.0, -4.0])
    # diff = [0.5, 0, -1, 0]; rms(diff) = sqrt(1.25/4); rms(nl) = sqrt(30/4)
    assert nrms(lin, nl) == pytest.approx(np.sqrt(1.25 / 30.0), rel=TOL)
    assert peak_diff(lin, nl) == pytest.approx(1.0, rel=TOL)
    assert final_diff(lin, nl) == 0.0
    assert final_diff([0.0, 2.0], [0.0, 3.0]) == pytest.approx(-1.0, rel=TOL)
    c = compare(lin, nl, floor=2.0)
    assert c.rms_nonlinear == pytest.approx(np.sqrt(7.5), rel=TOL)
    assert c.peak_nonlinear == 4.0
    assert c.scored  # sqrt(7.5) = 2.74 > 2
    assert not compare(lin, nl, floor=3.0).scored


def test_zero_reference():
    assert nrms([0.0, 0.0], [0.0, 0.0]) == 0.0
    assert nrms([1.0, 0.0], [0.0, 0.0]) == float("inf")


def test_bad_shapes():
    with pytest.raises(LinerrError, match="same non-zero length"):
        nrms([1.0, 2.0], [1.0])
    with pytest.raises(LinerrError, match="same non-zero length"):
        peak_diff([], [])


def test_noise_floors_from_quantization():
    ss = load_sensor_set("thesis-laser")
    f = noise_floors(ss, THESIS_EARTH)
    wg = 1.57 / 3600.0 * np.pi / 180.0  # rad
    wa = 9.80665 / 32000.0  # m/s
    ws = THESIS_EARTH.schuler_frequency(0.0, 0.0)  # rad/s
    assert f["yaw"] == pytest.approx(wg, rel=1e-9)
    assert f["v_up"] == pytest.approx(wa, rel=1e-9)
    assert f["lat"] == pytest.approx(wa / ws, rel=1e-9)
    assert f["horizontal_position"] == f["alt"]
    # a set without quantization falls back to the thesis's pulses
    fi = noise_floors(load_sensor_set("ideal"), THESIS_EARTH)
    assert fi == pytest.approx(f, rel=1e-12)


def _cancelling_group(scale_error: float = 0.0):
    """Two 147 m Schuler-like contributions that cancel to a 2.4 m rms residue (the
    thesis-aligned ``gyro.bias`` group's latitude), a linearization error of 2 % of the residue,
    and optionally a relative model error in one contribution."""
    t = np.linspace(0.0, 1800.0, 1801)
    ws = 2.0 * np.pi / 5060.0
    a = 147.0 * np.sqrt(2.0) * np.sin(ws * t)
    b = -(a - 2.4 * np.sqrt(2.0) * np.sin(3.0 * ws * t))
    nl = a + b
    lin = nl + 0.02 * nl[::-1] + scale_error * a
    return lin, nl


def test_within_one_pulse_is_its_own_verdict():
    from linerr.validate.metrics import NRMS_BAR

    lin, nl = _cancelling_group()
    c = compare(lin, nl, floor=0.25)
    assert c.scored
    assert c.nrms > NRMS_BAR["position"]
    assert c.rms_diff < 0.25
    assert c.within_floor
    assert c.verdict(NRMS_BAR["position"]) == (True, "within one pulse")
    assert c.verdict(None) == (None, "no bar")
    ok = compare(nl * 1.001, nl, floor=0.25)
    assert ok.verdict(0.01) == (True, "nrms")
    low = compare(nl * 0.01, nl * 0.01, floor=0.25)
    assert low.verdict(0.01) == (None, "not scored")


@pytest.mark.parametrize("error", [0.01, -0.01, 0.005])
def test_within_one_pulse_still_fails_a_model_error(error):
    """A 0.5-1 % error in one 147 m contribution leaves 0.7-1.5 m rms: fails both rules."""
    lin, nl = _cancelling_group(error)
    c = compare(lin, nl, floor=0.25)
    assert not c.within_floor
    assert c.verdict(0.01) == (False, "fails")
