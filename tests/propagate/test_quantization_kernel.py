"""The quantizers' fused mode kernel (linerr.propagate._quantization_kernel) against its array
form (tests/propagate/quantization_reference.py) and its trigonometry against extended
precision."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from numba import njit

from linerr.errormodel.layout import LINEAR_OUTPUTS
from linerr.propagate._quantization_kernel import cos_sin_2pi
from linerr.propagate.quantization import quantization_covariances
from tests.propagate import quantization_reference


@njit(cache=False)
def _cos_sin_all(f: np.ndarray) -> np.ndarray:  # pragma: no cover - compiled
    out = np.empty((2, f.size))
    for i in range(f.size):
        out[0, i], out[1, i] = cos_sin_2pi(f[i])
    return out


def test_cos_sin_2pi_to_two_tenths_of_a_femto() -> None:
    """Every octant, its edges and the top of [0, 1) to 2e-16 absolute (the docstring's claim;
    measured 1.7e-16 over these points). The reference is long double (64-bit significand) with
    pi to 36 digits; numpy's cos(2 pi f) in double is 7e-16 off near f = 1, where 2 pi f is
    rounded, so this bound also shows the kernel's phase is the more accurate one."""
    assert np.finfo(np.longdouble).eps < 1e-18, "the reference needs an extended long double"
    rng = np.random.default_rng(11)
    edges = np.arange(9) / 8.0
    f = np.concatenate(
        [
            rng.random(200_000),
            edges[:-1],
            np.nextafter(edges[1:], 0.0),
            np.nextafter(edges[:-1], 1.0),
            [1e-300, 2.0**-40, 0.5 - 2.0**-54],
        ]
    )
    got = _cos_sin_all(f)
    th = 2 * np.longdouble("3.14159265358979323846264338327950288") * f.astype(np.longdouble)
    err = max(
        float(np.max(np.abs(got[0] - np.cos(th)))), float(np.max(np.abs(got[1] - np.sin(th))))
    )
    assert err <= 2e-16
    # the quadrants' swaps and signs: exact values at the octant edges
    edge = _cos_sin_all(np.array([0.0, 0.25, 0.5, 0.75]))
    assert np.array_equal(edge, [[1.0, 0.0, -1.0, 0.0], [0.0, 1.0, 0.0, -1.0]])


@pytest.fixture(scope="module")
def short_case(thesis_scenario: Any, thesis_vertical: Any) -> Any:
    """The first 300 s of the thesis mission (descent, snap rolls, dive): model and inputs."""
    from linerr.errormodel import build_error_model
    from linerr.sensors import error_inputs

    tr = thesis_scenario.trajectory(duration=300.0)
    model = build_error_model(tr, vertical=thesis_vertical)
    n = model.n_samples
    ins = error_inputs(
        np.asarray(tr.delta_theta)[:n],
        np.asarray(tr.delta_v)[:n],
        1.0 / model.sensor_rate,
        thesis_scenario.sensors(),
    )
    return model, ins


@pytest.mark.parametrize("n_modes", [8, 5])
def test_mode_covariances_match_the_array_form(short_case: Any, n_modes: int) -> None:
    """Every gyro and accelerometer quantizer of the thesis set, from nonzero initial states of
    every mode (an alignment's share): state covariance, output variances and the north-east
    covariance agree with the array form to 1e-12 of each array's scale (measured 1e-14: the
    array form's phase comes from cos(2 pi f) with 2 pi f rounded, see above). An odd
    ``n_modes`` gives a column count that is not a multiple of four."""
    model, ins = short_case
    q = range(len(ins.quantization_names))
    sensors = [ins.quantization_sensor[i] for i in q]
    assert sorted(set(sensors)) == ["accel", "gyro"]
    axes = [int(ins.quantization_axis[i]) for i in q]
    weights = [float(ins.quantization_weight[i]) for i in q]
    pulses = [ins.quantization_pulses[i] for i in q]
    i_n, i_e = LINEAR_OUTPUTS.index("north"), LINEAR_OUTPUTS.index("east")
    per = 2 * n_modes
    rng = np.random.default_rng(3)
    initial = [rng.standard_normal((11, per)) * 1e-3 for _ in q]
    got = quantization_covariances(
        model, sensors, axes, weights, i_n, i_e, pulses, n_modes, initial
    )
    ref = quantization_reference.mode_covariances(
        model, sensors, axes, weights, i_n, i_e, pulses, n_modes, np.hstack(initial)
    )
    for (P, var, cross), (Pr, var_r, cross_r) in zip(got, ref, strict=True):
        assert P.shape == Pr.shape == (model.n_steps + 1, 11, 11)
        for a, r in ((P, Pr), (var, var_r), (cross, cross_r)):
            assert np.max(np.abs(a - r)) <= 1e-12 * np.max(np.abs(r))
        assert np.array_equal(P, np.swapaxes(P, 1, 2))  # a Gram matrix: symmetric bit for bit
        assert np.all(np.diagonal(P, axis1=1, axis2=2) >= 0.0)
