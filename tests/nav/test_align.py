"""The nonlinear stationary alignment: exact with ideal sensors, the textbook steady state."""

from __future__ import annotations

import math

import numpy as np
import pytest

from linerr.alignment import stationary_increments, stationary_reference
from linerr.attitude import dcm_from_euler, euler_from_dcm
from linerr.earth import get_earth
from linerr.errors import LinerrError
from linerr.nav.align import align_stationary, triad

LAT = math.radians(45.0)
DT = 0.02  # s, 50 Hz


def _measured(C: np.ndarray, bias_f: np.ndarray, bias_w: np.ndarray, earth_name: str = "wgs84"):
    earth = get_earth(earth_name)
    dth, dv = stationary_increments(earth, LAT, 0.0, C, 60.0, 1.0 / DT)
    f_n, w_n = stationary_reference(earth, LAT, 0.0)
    return dth + bias_w * DT, dv + bias_f * DT, f_n, w_n, earth


@pytest.mark.parametrize("earth_name", ["wgs84", "thesis"])
def test_ideal_sensors_align_exactly(earth_name: str) -> None:
    C = dcm_from_euler(np.array([0.03, -0.05, 2.0]))
    dth, dv, f_n, w_n, _ = _measured(C, np.zeros(3), np.zeros(3), earth_name)
    C_hat = align_stationary(dth, dv, DT, f_n, w_n)
    # rounding only: 60 s of identical increments summed
    np.testing.assert_allclose(C_hat, C, atol=1e-12)


def test_textbook_steady_state() -> None:
    """Level, heading north: tilts cancel the accelerometer biases, heading from the east gyro."""
    b = np.array([2e-4, -3e-4, 0.0])  # m/s^2, north and east accelerometer biases (~20-30 ug)
    eps = np.array([0.0, 1e-8, 0.0])  # rad/s, east gyro bias (~0.002 deg/hr)
    dth, dv, f_n, w_n, earth = _measured(np.eye(3), b, eps)
    g = -f_n[2]
    d = euler_from_dcm(align_stationary(dth, dv, DT, f_n, w_n))
    phi_n, phi_e = -b[1] / g, b[0] / g  # roll and pitch for a level, north-pointing body
    yaw = -eps[1] / (earth.rate * math.cos(LAT)) - phi_n * math.tan(LAT)
    # second-order terms: (3e-5 rad)^2 on the tilts, 1e-4 relative on the heading
    np.testing.assert_allclose(d[:2], [phi_n, phi_e], rtol=1e-4)
    np.testing.assert_allclose(d[2], yaw, rtol=1e-3)
    # the levelled navigator sees no horizontal specific force: the tilt cancels the bias
    C_hat = dcm_from_euler(d)
    f_seen = C_hat @ (dv[0] / DT)
    np.testing.assert_allclose(f_seen[:2], 0.0, atol=1e-12)


def test_levelling_window_uses_the_last_samples() -> None:
    dth, dv, f_n, w_n, _ = _measured(np.eye(3), np.zeros(3), np.zeros(3))
    dv = dv.copy()
    dv[:100, 0] += 1.0  # a disturbance early in the alignment
    C_all = align_stationary(dth, dv, DT, f_n, w_n)
    C_late = align_stationary(dth, dv, DT, f_n, w_n, levelling_samples=len(dv) - 100)
    assert abs(euler_from_dcm(C_all)[1]) > 1e-3
    np.testing.assert_allclose(C_late, np.eye(3), atol=1e-12)


def test_bad_inputs() -> None:
    dth, dv, f_n, w_n, _ = _measured(np.eye(3), np.zeros(3), np.zeros(3))
    with pytest.raises(LinerrError, match=r"two \(N, 3\) arrays of one shape"):
        align_stationary(dth[:, :2], dv, DT, f_n, w_n)
    with pytest.raises(LinerrError, match=r"levelling_samples = 0; allowed 1\.\.3000"):
        align_stationary(dth, dv, DT, f_n, w_n, levelling_samples=0)
    with pytest.raises(LinerrError, match="at a pole"):
        triad(f_n, f_n, f_n, w_n)
    with pytest.raises(LinerrError, match="has no direction"):
        triad(np.zeros(3), w_n, f_n, w_n)
