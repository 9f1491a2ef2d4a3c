"""The compiled comparison (linerr.nav._compare) against its numpy composition, case by case."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from linerr.attitude import quat_from_euler, quat_from_rotvec, quat_multiply
from linerr.earth import THESIS_EARTH, WGS84
from linerr.frames import C_e_c, C_e_n
from linerr.nav.simulate import NavigatorStates, _navigation_errors_numpy, navigation_errors
from linerr.nav.truth import TruthSamples
from linerr.outputs import OUTPUT_NAMES


def _case(rng: np.random.Generator, n: int, earth, *, big_errors: bool):  # type: ignore[no-untyped-def]
    """Truth and navigator states at ``n`` epochs: every latitude band (both hemispheres),
    longitudes and wander angles around +-pi, pitch up to +-89.9 deg, small and large errors."""
    lat = rng.uniform(-1.55, 1.55, n)
    lon = rng.uniform(-np.pi, np.pi, n)
    lon[:4] = [np.pi, -np.pi + 1e-15, np.pi - 1e-15, 0.0]
    alt = rng.uniform(-100.0, 12000.0, n)
    euler = np.column_stack(
        [
            rng.uniform(-np.pi, np.pi, n),
            rng.uniform(-1.568, 1.568, n),
            rng.uniform(-np.pi, np.pi, n),
        ]
    )
    euler[4:8, 0] = [np.pi, -np.pi + 1e-15, np.pi - 1e-15, 0.0]  # roll at the wrap
    vel = rng.normal(0.0, 300.0, (n, 3))
    alpha = rng.uniform(-np.pi, np.pi, n)
    q_true = quat_from_euler(euler)
    # the navigator: the truth moved by position, velocity, attitude and wander errors
    scale = 0.3 if big_errors else 1e-5  # rad: 0.3 rad takes rotvec past its series branch
    d_pos = rng.normal(0.0, scale * 1e-2, (n, 2))
    nav_lat = np.clip(lat + d_pos[:, 0], -1.56, 1.56)
    nav_lon = lon + d_pos[:, 1]
    nav_alt = alt + rng.normal(0.0, 30.0, n)
    q_err = quat_from_rotvec(rng.normal(0.0, scale, (n, 3)))
    q_nb_nav = quat_multiply(q_err, q_true)
    half = 0.5 * alpha
    q_nc = np.column_stack([np.cos(half), 0 * half, 0 * half, np.sin(half)])
    q_cn = q_nc * np.array([1.0, -1.0, -1.0, -1.0])
    q_cb = quat_multiply(q_cn, q_nb_nav)
    q_cb[::3] *= -1.0  # the same rotations: error quaternions with w < 0 to canonicalize
    ca, sa = np.cos(alpha), np.sin(alpha)
    v_nav = vel + rng.normal(0.0, 1.0, (n, 3))
    v_c = np.column_stack(
        [ca * v_nav[:, 0] + sa * v_nav[:, 1], -sa * v_nav[:, 0] + ca * v_nav[:, 1], v_nav[:, 2]]
    )
    truth = TruthSamples(
        n_samples=n,
        steps_per_nav=1,
        navs_per_output=1,
        alt_nav=alt,
        index=np.arange(n),
        lat=lat,
        lon=lon,
        alt=alt,
        vel_n=vel,
        euler=euler,
        quat_nb=q_true,
        r_ecef=earth.geodetic_to_ecef(lat, lon, alt),
        C_e_n=C_e_n(lat, lon),
    )
    states = NavigatorStates(
        q_cb=np.ascontiguousarray(q_cb),
        v_c=np.ascontiguousarray(v_c),
        C_e_c=np.ascontiguousarray(C_e_c(nav_lat, nav_lon, alpha)),
        alt=nav_alt,
    )
    return truth, states


@pytest.mark.parametrize("earth", [THESIS_EARTH, WGS84], ids=["sphere", "wgs84"])
@pytest.mark.parametrize("big_errors", [False, True], ids=["small", "large"])
def test_compiled_comparison_is_the_numpy_composition(earth, big_errors: bool) -> None:  # type: ignore[no-untyped-def]
    truth, states = _case(np.random.default_rng(5), 4000, earth, big_errors=big_errors)
    time_s = np.arange(4000.0)
    fast, fast_nav = navigation_errors(truth, earth, states, time_s)
    ref, ref_nav = _navigation_errors_numpy(truth, earth, states)
    assert np.isnan(ref["roll"]).sum() > 0  # some truth pitches beyond the Euler limit
    # The same operations on the same libm: bit for bit here (measured on the project's
    # machine for all four cases). A numpy built with its own SIMD sin / cos / atan2 may differ
    # from libm by an ulp of the operands, so the bound is 8 ulp of each output's operands:
    # angles of up to pi, speeds of 1,000 m/s, altitudes of 12 km, ECEF positions of 6.4e6 m.
    operand = {"v_north": 1e3, "v_east": 1e3, "v_up": 1e3, "alt": 1.2e4}
    operand["horizontal_position"] = 6.4e6
    for name in OUTPUT_NAMES:
        a, b = fast[name], ref[name]
        assert np.array_equal(np.isnan(a), np.isnan(b)), name
        bound = 8 * np.spacing(operand.get(name, np.pi))
        assert np.nanmax(np.abs(a - b)) <= bound, name
    for key, size in (("lat", np.pi), ("lon", np.pi), ("wander", np.pi), ("euler", np.pi)):
        assert np.max(np.abs(fast_nav[key] - ref_nav[key])) <= 8 * np.spacing(size), key
    assert np.max(np.abs(fast_nav["vel_n"] - ref_nav["vel_n"])) <= 8 * np.spacing(1e3)
    assert np.array_equal(fast_nav["alt"], ref_nav["alt"])


def test_a_pole_falls_back_to_the_numpy_composition() -> None:
    truth, states = _case(np.random.default_rng(6), 20, THESIS_EARTH, big_errors=False)
    C = states.C_e_c.copy()
    C[7] = C_e_c(np.pi / 2, 0.0, 0.3)  # exactly at the North Pole: cos(lat) = 0
    at_pole = dataclasses.replace(states, C_e_c=C)
    fast, _ = navigation_errors(truth, THESIS_EARTH, at_pole, np.arange(20.0))
    ref, _ = _navigation_errors_numpy(truth, THESIS_EARTH, at_pole)
    for name in OUTPUT_NAMES:
        assert np.array_equal(fast[name], ref[name], equal_nan=True), name


def test_the_health_checks_still_decide_and_word_the_errors() -> None:
    from linerr.health import QUATERNION_NORM_TOL, NumericalHealthError

    truth, states = _case(np.random.default_rng(7), 20, THESIS_EARTH, big_errors=False)
    t = np.arange(20.0)
    v = states.v_c.copy()
    v[5, 1] = np.nan
    with pytest.raises(NumericalHealthError, match=r"velocity v_c at t = 5 s"):
        navigation_errors(truth, THESIS_EARTH, dataclasses.replace(states, v_c=v), t)
    h = states.alt.copy()
    h[9] = np.inf
    with pytest.raises(NumericalHealthError, match=r"altitude at t = 9 s"):
        navigation_errors(truth, THESIS_EARTH, dataclasses.replace(states, alt=h), t)
    C = states.C_e_c.copy()
    C[3] *= 1.0 + 1e-6
    with pytest.raises(NumericalHealthError, match=r"DCM C_e_c at t = 3 s: not orthonormal"):
        navigation_errors(truth, THESIS_EARTH, dataclasses.replace(states, C_e_c=C), t)
    # a norm between half the tolerance and the tolerance: screened, passed by the exact check,
    # compared by the numpy composition
    q = states.q_cb.copy()
    q[11] *= 1.0 + 0.7 * QUATERNION_NORM_TOL
    near = dataclasses.replace(states, q_cb=q)
    fast, _ = navigation_errors(truth, THESIS_EARTH, near, t)
    ref, _ = _navigation_errors_numpy(truth, THESIS_EARTH, near)
    for name in OUTPUT_NAMES:
        assert np.array_equal(fast[name], ref[name], equal_nan=True), name
    q[11] *= 1.0 + 0.6 * QUATERNION_NORM_TOL  # now 1.3 tol off
    with pytest.raises(NumericalHealthError, match=r"quaternion q_cb at t = 11 s: norm"):
        navigation_errors(truth, THESIS_EARTH, dataclasses.replace(states, q_cb=q), t)
