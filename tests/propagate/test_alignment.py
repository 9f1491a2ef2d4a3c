"""Linear model of the stationary alignment against the nonlinear alignment and simulator."""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np
import pytest
from scipy import stats

from linerr.alignment import Alignment, stationary_reference
from linerr.attitude import dcm_from_euler, euler_from_dcm
from linerr.earth import get_earth
from linerr.nav.align import aligned_attitude, triad
from linerr.propagate.alignment import alignment_map, tilt_heading_map
from linerr.validate.metrics import NRMS_BAR, OUTPUT_CLASS

ALIGN = Alignment(mode="stationary", duration=600.0)


@pytest.fixture(scope="module")
def aligned_budget(thesis_scenario: Any, thesis_trajectory: Any) -> Any:
    sc = dataclasses.replace(thesis_scenario, alignment=ALIGN)
    return sc.budget(trajectory=thesis_trajectory)


def test_map_is_the_triad_linearized() -> None:
    """Against the nonlinear TRIAD on a tilted, yawed body on the thesis sphere (whose gravity
    has a north component), with sensor errors of 1e-4 rad effect: second order is ~1e-4."""
    earth = get_earth("thesis")
    lat = math.radians(39.8)
    eul = np.array([0.02, -0.03, 1.0])
    C = dcm_from_euler(eul)
    f_n, w_n = stationary_reference(earth, lat, 300.0)
    A_f, A_w = tilt_heading_map(f_n, w_n, C)
    from linerr.errormodel import euler_rate_matrix

    E = euler_rate_matrix(eul)
    rng = np.random.default_rng(5)
    for _ in range(5):
        df, dw = rng.normal(size=3) * 1e-3, rng.normal(size=3) * 5e-9
        d_nl = euler_from_dcm(triad(C.T @ f_n + df, C.T @ w_n + dw, f_n, w_n)) - eul
        d_lin = np.linalg.solve(E, A_f @ df + A_w @ dw)
        np.testing.assert_allclose(d_lin, d_nl, rtol=0, atol=1e-3 * np.abs(d_nl).max())


def test_textbook_per_source_values(aligned_budget: Any, thesis_trajectory: Any) -> None:
    """Level, heading north at the start: pitch = b_x / g, roll = -b_y / g, yaw from the east
    (y) gyro = -1 / (W cos L) per unit bias."""
    amap = aligned_budget.alignment_map
    earth = thesis_trajectory.earth
    lat = float(thesis_trajectory.lat[0])
    f_n, _ = stationary_reference(earth, lat, float(thesis_trajectory.alt[0]))
    g = float(np.linalg.norm(f_n))
    np.testing.assert_allclose(thesis_trajectory.euler[0], 0.0, atol=1e-12)
    # f_n has a north part on the thesis sphere (g_N / g = 1.7e-3) that couples the heading
    # error (-tan L phi_N) into the east tilt: the textbook 1/g holds to 2.5e-3 there
    np.testing.assert_allclose(amap.source("accel.bias.x")[1], 1.0 / g, rtol=2.5e-3)
    np.testing.assert_allclose(amap.source("accel.bias.y")[0], -1.0 / g, rtol=2.5e-3)
    yaw = amap.source("gyro.bias.y")[2]
    np.testing.assert_allclose(yaw, -1.0 / (earth.rate * math.cos(lat)), rtol=2.5e-3)
    np.testing.assert_allclose(amap.source("gyro.bias.z"), 0.0, atol=1e-9)  # along the vertical


@pytest.mark.parametrize(
    "source",
    ["accel.bias.x", "accel.bias.y", "gyro.bias.y", "accel.misalignment.xz", "gyro.scale_factor.x"],
)
def test_linear_matches_nonlinear_aligned_start(
    source: str, aligned_budget: Any, thesis_scenario: Any, thesis_trajectory: Any
) -> None:
    from linerr.nav import simulate
    from linerr.validate.cases import difference, linear_outputs, nonlinear_outputs
    from linerr.validate.metrics import compare, noise_floors

    sc = dataclasses.replace(thesis_scenario, alignment=ALIGN)
    opts = sc.simulator_options()
    ss = sc.sensors()
    ideal = nonlinear_outputs(simulate(thesis_trajectory, None, **opts))
    res = simulate(thesis_trajectory, ss, only=[source], **opts)
    nl = difference(nonlinear_outputs(res), ideal)
    lin = linear_outputs(aligned_budget.responses, [source], 1.0, len(res.time_s))
    floors = noise_floors(ss, thesis_trajectory.earth)
    scored = 0
    for o in ("roll", "pitch", "yaw", "v_north", "v_east", "lat", "lon"):
        c = compare(lin[o], nl[o], floors[o])
        if c.scored:
            scored += 1
            assert c.nrms <= NRMS_BAR[OUTPUT_CLASS[o]], (source, o, c.nrms)
    assert scored >= 3


@pytest.mark.parametrize("axis", ["x", "y"])
def test_aligned_accel_bias_is_a_fraction(
    axis: str, aligned_budget: Any, thesis_budget: Any
) -> None:
    """The tilts cancel the level accelerometer biases until the aircraft turns: at 30 min the
    horizontal position response is under 30 % of the truth-start one (measured 28 %)."""
    n = f"accel.bias.{axis}"
    a = aligned_budget.responses.final()[n]["horizontal_position"]
    t = thesis_budget.responses.final()[n]["horizontal_position"]
    assert a < 0.30 * t


def test_truth_start_budget_unchanged(thesis_scenario: Any, thesis_budget: Any) -> None:
    """The thesis scenario starts at truth: its budget is the alignment-free one, bit for bit."""
    assert thesis_scenario.alignment.mode == "truth"
    assert "alignment" not in thesis_scenario.simulator_options()
    assert thesis_budget.alignment is None
    assert thesis_budget.covariance.align_names == ()


def test_noise_residual_in_covariance(aligned_budget: Any, thesis_budget: Any) -> None:
    """A random walk starts at zero from truth, but not after an alignment; the residual then
    propagates, and the state covariance carries it."""
    v_truth = thesis_budget.covariance.variances("gyro.random_walk")["yaw"]
    v_al = aligned_budget.covariance.variances("gyro.random_walk")["yaw"]
    assert v_truth[0] == 0.0
    amap = aligned_budget.alignment_map
    expect = sum(amap.source(f"gyro.random_walk.{a}")[2] ** 2 for a in "xyz")
    np.testing.assert_allclose(v_al[0], expect, rtol=1e-9)
    P0 = aligned_budget.covariance.state(0, "gyro.random_walk")
    assert P0[2, 2] > 0.0


def test_noise_residual_monte_carlo(thesis_trajectory: Any) -> None:
    """Monte Carlo of the nonlinear alignment with gyro and accelerometer random walks alone
    against the linear residual sigma, per Euler angle: the sample sigma of N runs must lie in
    its 99 % chi-square band (a fixed seed). The heading residual stays small (0.14 deg) so the
    second-order coupling of heading into pitch through the sphere's north gravity is 1e-8 rad."""
    from linerr.sensors import load_sensor_set, make_draw

    align = Alignment(mode="stationary", duration=120.0, levelling_time=60.0)
    ss = load_sensor_set(
        {
            "name": "random-walks",
            "gyro": {"model": "ring-laser", "random_walk": {"all": "0.005 deg/sqrt(hr)"}},
            "accel": {"model": "quartz-flexure", "random_walk": {"all": "20 ug/sqrt(Hz)"}},
        }
    )
    amap = alignment_map(thesis_trajectory, ss, align)
    names = [n for n in amap.noise_names if ".random_walk." in n]
    sigma = np.sqrt(sum(amap.source(n) ** 2 for n in names))
    draw = make_draw(ss, only=["gyro.random_walk", "accel.random_walk"])
    rng = np.random.default_rng(19)
    n_runs = 300
    eul0 = np.asarray(thesis_trajectory.euler[0])
    errs = np.array(
        [
            euler_from_dcm(aligned_attitude(thesis_trajectory, ss, draw, rng, align)) - eul0
            for _ in range(n_runs)
        ]
    )
    s = errs.std(axis=0, ddof=1)
    lo = math.sqrt(stats.chi2.ppf(0.005, n_runs - 1) / (n_runs - 1))
    hi = math.sqrt(stats.chi2.ppf(0.995, n_runs - 1) / (n_runs - 1))
    ratio = s / sigma
    assert np.all((ratio > lo) & (ratio < hi)), ratio


@pytest.mark.parametrize(
    ("name", "value"),
    [
        ("init.attitude.roll", 1e-4),
        ("init.attitude.pitch", -1e-4),
        ("init.attitude.yaw", 1e-3),
        ("init.velocity.north", 0.1),
        ("init.velocity.east", -0.1),
        ("init.position.north", 30.0),
        ("init.position.east", -30.0),
    ],
)
def test_given_initial_errors_linear_vs_nonlinear(
    name: str, value: float, thesis_scenario: Any, thesis_trajectory: Any
) -> None:
    """The simulator's initial errors (a ``given`` alignment) against the linear model's
    initial-condition sources, 30-min mission, to the validation's NRMS bars."""
    from linerr.nav import simulate
    from linerr.propagate import error_budget
    from linerr.validate.cases import difference, nonlinear_outputs
    from linerr.validate.metrics import compare, noise_floors

    opts = thesis_scenario.simulator_options()
    b = error_budget(
        thesis_trajectory, None, vertical=opts["vertical"], init_tolerances={name: abs(value)}
    )
    ideal = nonlinear_outputs(simulate(thesis_trajectory, None, **opts))
    res = simulate(thesis_trajectory, None, initial={name: value}, **opts)
    nl = difference(nonlinear_outputs(res), ideal)
    lin = b.responses.combine(values={name: value})
    floors = noise_floors(thesis_scenario.sensors(), thesis_trajectory.earth)
    n = len(res.time_s)
    scored = 0
    for o, key in (("yaw", "yaw"), ("v_north", "v_north"), ("lat", "north"), ("lon", "east")):
        c = compare(lin[key][:n], nl[o], floors[o])
        if c.scored:
            scored += 1
            assert c.nrms <= NRMS_BAR[OUTPUT_CLASS[o]], (name, o, c.nrms)
    assert scored >= 1


def test_bad_initial_error_name(thesis_trajectory: Any) -> None:
    from linerr.errors import LinerrError
    from linerr.nav import simulate

    with pytest.raises(LinerrError, match=r"initial\['init.attitude.heading'\] is not an initial"):
        simulate(thesis_trajectory, None, initial={"init.attitude.heading": 1e-3})
    with pytest.raises(LinerrError, match=r"initial\['init.velocity.up'\] = nan"):
        simulate(thesis_trajectory, None, initial={"init.velocity.up": float("nan")})


def test_gyro_bias_group_agrees_within_one_pulse(
    aligned_budget: Any, thesis_budget: Any, thesis_scenario: Any, thesis_trajectory: Any
) -> None:
    """The aligned ``gyro.bias`` group's latitude: the gyrocompass heading nearly cancels the
    east bias's Schuler error, so the NRMS exceeds the 1 % bar on a 2 m residue, while the RMS
    difference is a fraction of the 0.25 m position floor ("within one pulse"). A 1 % error in
    the alignment part of the response (the gyrocompass heading's) fails the rule: the guard is
    not a free pass."""
    from linerr.nav import simulate
    from linerr.validate.cases import difference, linear_outputs, nonlinear_outputs
    from linerr.validate.metrics import compare, noise_floors

    sc = dataclasses.replace(thesis_scenario, alignment=ALIGN)
    opts = sc.simulator_options()
    ss = sc.sensors()
    names = [n for n in aligned_budget.responses.names if n.startswith("gyro.bias.")]
    ideal = nonlinear_outputs(simulate(thesis_trajectory, None, **opts))
    res = simulate(thesis_trajectory, ss, only=names, **opts)
    nl = difference(nonlinear_outputs(res), ideal)
    lin = linear_outputs(aligned_budget.responses, names, 1.0, len(res.time_s))
    floor = noise_floors(ss, thesis_trajectory.earth)["lat"]
    c = compare(lin["lat"], nl["lat"], floor)
    assert c.scored
    passed, how = c.verdict(NRMS_BAR["position"])
    assert passed, (c.nrms, c.rms_diff)
    assert how in ("nrms", "within one pulse")
    assert c.rms_diff < 0.5 * floor
    # the parts: the biases from a truth start and the alignment's (their difference)
    start = linear_outputs(thesis_budget.responses, names, 1.0, len(res.time_s))["lat"]
    part = lin["lat"] - start
    assert np.sqrt(np.mean(part**2)) > 40.0 * np.sqrt(np.mean(nl["lat"] ** 2))  # cancellation
    wrong = compare(lin["lat"] + 0.01 * part, nl["lat"], floor)
    assert wrong.verdict(NRMS_BAR["position"]) == (False, "fails"), wrong.rms_diff
