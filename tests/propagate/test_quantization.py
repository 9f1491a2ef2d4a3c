"""Quantization with the remainder carried, in both branches (linerr.propagate.quantization)."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from linerr.errormodel.layout import LINEAR_OUTPUTS
from linerr.propagate.quantization import quantization_response, tail_fraction

_ROW = {n: i for i, n in enumerate(LINEAR_OUTPUTS)}
_OUT = {"lat": "north", "lon": "east", "v_north": "v_north", "v_east": "v_east", "alt": "alt"}


@pytest.fixture(scope="module")
def short(thesis_scenario: Any) -> Any:
    """The first 600 s of the thesis mission (descent, three snap rolls, dive, pull-up, evasive
    manoeuvre) and its budget."""
    tr = thesis_scenario.trajectory(duration=600.0)
    return tr, thesis_scenario.budget(trajectory=tr)


def _inputs(thesis_scenario: Any, tr: Any, model: Any) -> Any:
    from linerr.sensors import error_inputs

    n = model.n_samples
    return error_inputs(
        np.asarray(tr.delta_theta)[:n],
        np.asarray(tr.delta_v)[:n],
        1.0 / model.sensor_rate,
        thesis_scenario.sensors(),
    )


def test_tail_fraction() -> None:
    assert tail_fraction(0) == 1.0
    assert tail_fraction(8) == pytest.approx(1.0 - 6.0 / np.pi**2 * 1.527422052, rel=1e-8)


@pytest.mark.parametrize(("sensor", "phase"), [("gyro", 0.0), ("gyro", 0.5), ("accel", 0.0)])
def test_linear_response_to_a_given_start_matches_the_simulator(
    thesis_scenario: Any, thesis_trajectory: Any, thesis_budget: Any, sensor: str, phase: float
) -> None:
    """For a given start the quantization error is deterministic: the linear response to its
    increments equals the simulator run (minus the ideal run). Phase 0 is the quantizer that
    starts at a zero remainder: its -1/2 pulse mean offset drives the Schuler error (+63.7 m
    north, -36.5 m east at 30 min for the gyros)."""
    from linerr.nav import simulate
    from linerr.sensors import Draw
    from linerr.validate.cases import difference, nonlinear_outputs
    from linerr.validate.metrics import NRMS_BAR, OUTPUT_CLASS, noise_floors

    ss = thesis_scenario.sensors()
    opts = thesis_scenario.simulator_options()
    model = thesis_budget.model
    ins = _inputs(thesis_scenario, thesis_trajectory, model)
    lin = np.zeros((len(model.time), len(LINEAR_OUTPUTS)))
    values, phases = {}, {}
    for i, name in enumerate(ins.quantization_names):
        if not name.startswith(sensor):
            continue
        w = float(ins.quantization_weight[i])
        ax = int(ins.quantization_axis[i])
        lin += quantization_response(model, sensor, ax, w, ins.quantization_pulses[i], phase)[1]
        values[name], phases[name] = w, phase
    ideal = nonlinear_outputs(simulate(thesis_trajectory, None, **opts))
    run = simulate(thesis_trajectory, ss, Draw(ss.name, values, phases=phases), **opts)
    d = difference(nonlinear_outputs(run), ideal)
    floors = noise_floors(ss, thesis_trajectory.earth)
    for o, row in _OUT.items():
        nl = d[o]
        ref = lin[: len(nl), _ROW[row]]
        rms = np.sqrt(np.mean(nl**2))
        if rms > 10.0 * floors[o]:
            # well above the noise floor: the validation's NRMS bar (1 % for position and
            # velocity); measured 4e-5 .. 6e-4 (gyro, phase 0)
            nrms = np.sqrt(np.mean((ref - nl) ** 2)) / rms
            assert nrms < NRMS_BAR[OUTPUT_CLASS[o]], (o, nrms)
        else:
            # near the floor (the centred start, the accelerometers: errors of centimetres):
            # the difference stays below the floor (the quantization pulse's own scale)
            assert np.max(np.abs(ref - nl)) < floors[o], (o, np.max(np.abs(ref - nl)))
    if sensor == "gyro" and phase == 0.0:
        assert d["lat"][-1] == pytest.approx(63.7, abs=0.1)
        assert d["lon"][-1] == pytest.approx(-36.5, abs=0.1)


def test_monte_carlo_matches_the_covariance(thesis_scenario: Any, short: Any) -> None:
    """Random starts (uniform phase per run and axis): the sample deviation of 200 runs against
    the linear sigma, chi-square at 99 % pointwise, at least 95 % of the tested times inside
    (the rule of linerr.validate.montecarlo)."""
    from linerr.nav import monte_carlo
    from linerr.validate.metrics import noise_floors
    from linerr.validate.montecarlo import compare_monte_carlo

    tr, bud = short
    ss = thesis_scenario.sensors()
    opts = thesis_scenario.simulator_options()
    mc = monte_carlo(tr, ss, 200, seed=5, workers=1, only="gyro.quantization", **opts)

    class _Only:  # the covariance of the gyro quantization alone
        responses = bud.covariance.responses

        @staticmethod
        def sigma(only: Any = None) -> Any:
            return bud.covariance.sigma("gyro.quantization")

    floors = noise_floors(ss, tr.earth)
    out, _ = compare_monte_carlo(mc, _Only(), floors, confidence=0.99)
    for o in ("v_north", "v_east", "lat", "lon"):
        assert out[o].n_tested > 400, o
        assert out[o].fraction_inside >= 0.95, (o, out[o].summary())
