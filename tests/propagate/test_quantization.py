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
    the linear sigma, inside the simultaneous 99 % band at every tested time (the test of
    linerr.validate.montecarlo)."""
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
        assert out[o].passed, (o, out[o].summary())


# ---------------------------------------------- the quantizer running on from an alignment
@pytest.mark.parametrize("pulses", [0.0, 3.0, 0.25, 7.6, 1234.9])
def test_window_modes_give_the_sawtooth_variance(pulses: float) -> None:
    """A window of known pulses ``S`` (no spread): the modes' variance summed over many modes is
    the variance of the window's accumulated error, ``f (1 - f)`` pulses^2 with
    ``f = frac(S)`` (zero for a whole number of pulses: a quantizer that moves a whole number of
    pulses returns to its phase), and nothing is left independent."""
    from linerr.propagate.alignment import quantization_window_modes

    n_modes = 4000
    modes, residual = quantization_window_modes(pulses, 0.0, 1.0, n_modes)
    n = np.arange(1, n_modes + 1, dtype=float)
    q = np.tile(1.0 / (2.0 * np.pi**2 * n**2), 2)
    f = pulses % 1.0
    assert float(np.sum(q * modes**2)) == pytest.approx(f * (1.0 - f), abs=2e-4)
    assert residual == 0.0


def test_window_modes_with_a_spread_phase() -> None:
    """A window whose pulses are spread over many pulses by the other sources: only the end it
    shares with the flight (``d(0)``, cosine coefficient ``1 / T``) stays correlated; the start is
    an independent ``w^2 / 12``."""
    from linerr.propagate.alignment import quantization_window_modes

    modes, residual = quantization_window_modes(17.3, 5.0, 600.0)
    k = modes.size // 2
    np.testing.assert_allclose(modes[:k], 1.0 / 600.0, rtol=1e-12)
    np.testing.assert_allclose(modes[k:], 0.0, atol=1e-15)
    assert residual == pytest.approx(np.sqrt(1.0 / 12.0) / 600.0, rel=1e-5)
    # a spread of a fraction of a pulse: partly each
    modes, residual = quantization_window_modes(0.3, 0.1, 1.0)
    assert 0.0 < residual < np.sqrt(1.0 / 12.0)


def test_aligned_quantization_monte_carlo(thesis_scenario: Any) -> None:
    """Gyro and accelerometer quantization alone through a 10-min alignment into the first 300 s
    of the mission, one sensor stream (remainders carried): 400 runs against the covariance with
    the alignment's share of each quantizer in the flight's modes, the simultaneous 99 % test.
    The window pulses are known exactly here (no other source), the case where the shared phase
    matters most: modelling the alignment's quantization as an independent w^2/12 (commit 0d953b7)
    put yaw 10 to 160 times too high."""
    from linerr.alignment import Alignment
    from linerr.nav import monte_carlo
    from linerr.propagate import error_budget
    from linerr.sensors import parse_sensor_set
    from linerr.validate import compare_monte_carlo
    from linerr.validate.metrics import noise_floors

    sc = thesis_scenario
    tr = sc.trajectory(duration=300.0)
    ss = parse_sensor_set(
        {
            "set": "ideal",
            "gyro": {"quantization": {"all": "1.57 arcsec"}},
            "accel": {"quantization": {"all": "32000 pulses/s/g"}},
        }
    )
    align = Alignment(mode="stationary", duration=600.0, levelling_time=600.0)
    opts = {**sc.simulator_options(), "alignment": align}
    mc = monte_carlo(tr, ss, 400, seed=23, workers=1, **opts)
    bud = error_budget(tr, ss, vertical=opts["vertical"], alignment=align)
    outs, _ = compare_monte_carlo(mc, bud.covariance, noise_floors(ss, tr.earth))
    tested = [o for o, out in outs.items() if out.n_tested > 100]
    assert {"v_north", "v_east", "lat", "lon"} <= set(tested)
    for o in tested:
        assert outs[o].passed, (o, outs[o].summary())
