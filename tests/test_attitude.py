"""Tests for linerr.attitude: conventions, round trips, gimbal lock, small angles, shapes, errors.

Tolerances (all dimensionless or rad; stated at each use):
* DCM and quaternion elements are compared with an absolute tolerance (their scale is 1).
* Euler angles are compared as wrapped differences, absolute, rad.
* Rotation vectors are compared absolutely for |phi| >= 1e-3 rad and relatively (to |phi|) for
  tiny angles, where an absolute bound would say nothing.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp
from numpy.typing import ArrayLike

from linerr.attitude import (
    GIMBAL_LOCK_TOL,
    dcm_from_euler,
    dcm_from_quat,
    dcm_from_rotvec,
    dcm_orthonormality_error,
    euler_from_dcm,
    euler_from_quat,
    quat_conjugate,
    quat_from_dcm,
    quat_from_euler,
    quat_from_rotvec,
    quat_multiply,
    quat_normalize,
    rotvec_from_dcm,
    rotvec_from_quat,
    skew,
    wrap_angle,
)
from linerr.errors import LinerrError

atol = 1e-12  # dimensionless (DCM / quaternion elements) or rad (angles)
rtol_small = 1e-12  # relative, for tiny rotation vectors
tight = 1e-14  # dimensionless, where only a few roundings are involved

PITCH_NEAR_LOCK = np.deg2rad(89.9)  # rad


# ---------------------------------------------------------------------------------------------
# hand-built references
# ---------------------------------------------------------------------------------------------
def Rx(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def Ry(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def Rz(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def ref_dcm(roll: float, pitch: float, yaw: float) -> np.ndarray:
    return Rz(yaw) @ Ry(pitch) @ Rx(roll)


def ref_quat_rotvec(phi: np.ndarray) -> np.ndarray:
    """Closed-form exponential map (fine away from 0)."""
    th = np.linalg.norm(phi)
    return np.concatenate([[np.cos(th / 2)], np.sin(th / 2) * phi / th])


def angle_diff(a: ArrayLike, b: ArrayLike) -> np.ndarray:
    return np.abs(wrap_angle(np.asarray(a) - np.asarray(b)))


def quat_close(p: np.ndarray, q: np.ndarray, tol: float) -> bool:
    """Equal as rotations (q and -q are the same rotation)."""
    return bool(min(np.max(np.abs(p - q)), np.max(np.abs(p + q))) <= tol)


# ---------------------------------------------------------------------------------------------
# hypothesis strategies
# ---------------------------------------------------------------------------------------------
finite = st.floats(-1.0, 1.0, allow_nan=False, allow_infinity=False)


@st.composite
def unit_quats(draw: st.DrawFn) -> np.ndarray:
    q = np.array(draw(st.lists(finite, min_size=4, max_size=4)))
    n = float(np.linalg.norm(q))
    if n < 1e-3:
        q = np.array([1.0, 0.0, 0.0, 0.0])
        n = 1.0
    return q / n


angle = st.floats(-np.pi, np.pi, allow_nan=False)
pitch_ok = st.floats(-PITCH_NEAR_LOCK, PITCH_NEAR_LOCK, allow_nan=False)
eulers = st.tuples(angle, pitch_ok, angle).map(np.array)
eulers_full = st.tuples(angle, st.floats(-np.pi / 2, np.pi / 2), angle).map(np.array)


@st.composite
def rotvecs(draw: st.DrawFn) -> np.ndarray:
    axis = np.array(draw(st.lists(finite, min_size=3, max_size=3)))
    n = float(np.linalg.norm(axis))
    if n < 1e-3:
        axis, n = np.array([0.0, 0.0, 1.0]), 1.0
    # log-uniform-ish magnitudes from 1e-12 up to just below pi
    mag = draw(
        st.one_of(
            st.floats(1e-12, 1e-3),
            st.floats(1e-3, np.pi * (1 - 1e-9)),
        )
    )
    return axis / n * mag


# ---------------------------------------------------------------------------------------------
# known single-axis rotations and the C_n_b convention
# ---------------------------------------------------------------------------------------------
@pytest.mark.parametrize("a", [0.0, 0.3, -1.2, np.pi / 2, 3.0])
def test_single_axis_dcm_matches_hand_built(a: float) -> None:
    np.testing.assert_allclose(dcm_from_euler([a, 0.0, 0.0]), Rx(a), rtol=0, atol=tight)
    np.testing.assert_allclose(dcm_from_euler([0.0, a, 0.0]), Ry(a), rtol=0, atol=tight)
    np.testing.assert_allclose(dcm_from_euler([0.0, 0.0, a]), Rz(a), rtol=0, atol=tight)


@pytest.mark.parametrize("a", [0.3, -1.2, 2.5])
def test_single_axis_quaternions(a: float) -> None:
    c, s = np.cos(a / 2), np.sin(a / 2)
    np.testing.assert_allclose(quat_from_euler([a, 0, 0]), [c, s, 0, 0], atol=tight)
    np.testing.assert_allclose(quat_from_euler([0, a, 0]), [c, 0, s, 0], atol=tight)
    np.testing.assert_allclose(quat_from_euler([0, 0, a]), [c, 0, 0, s], atol=tight)
    np.testing.assert_allclose(quat_from_rotvec([0, 0, a]), [c, 0, 0, s], atol=tight)
    np.testing.assert_allclose(dcm_from_rotvec([a, 0, 0]), Rx(a), atol=tight)
    np.testing.assert_allclose(dcm_from_rotvec([0, a, 0]), Ry(a), atol=tight)


def test_physical_meaning_of_euler_angles() -> None:
    nose, right_wing = np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0])
    # yaw +90 deg: nose points East
    np.testing.assert_allclose(dcm_from_euler([0, 0, np.pi / 2]) @ nose, [0, 1, 0], atol=tight)
    # pitch +30 deg: nose up (negative Down component)
    p = np.deg2rad(30.0)
    np.testing.assert_allclose(
        dcm_from_euler([0, p, 0]) @ nose, [np.cos(p), 0, -np.sin(p)], atol=tight
    )
    # roll +20 deg: right wing down
    r = np.deg2rad(20.0)
    np.testing.assert_allclose(
        dcm_from_euler([r, 0, 0]) @ right_wing, [0, np.cos(r), np.sin(r)], atol=tight
    )


@given(eulers_full)
def test_dcm_from_euler_is_Rz_Ry_Rx(e: np.ndarray) -> None:
    np.testing.assert_allclose(dcm_from_euler(e), ref_dcm(*e), rtol=0, atol=tight)


@given(eulers_full)
def test_quat_from_euler_is_product_of_axis_quaternions(e: np.ndarray) -> None:
    r, p, y = e
    qx = np.array([np.cos(r / 2), np.sin(r / 2), 0, 0])
    qy = np.array([np.cos(p / 2), 0, np.sin(p / 2), 0])
    qz = np.array([np.cos(y / 2), 0, 0, np.sin(y / 2)])
    ref = quat_multiply(qz, quat_multiply(qy, qx))
    assert quat_close(quat_from_euler(e), ref, tight)


def test_quaternion_and_dcm_mean_the_same_rotation() -> None:
    # rotation of 90 deg about z: q = [cos45, 0, 0, sin45], C = Rz(90 deg)
    q = np.array([np.cos(np.pi / 4), 0.0, 0.0, np.sin(np.pi / 4)])
    np.testing.assert_allclose(dcm_from_quat(q), Rz(np.pi / 2), atol=tight)
    # and q v q* == C v for a pure vector quaternion
    v = np.array([0.3, -0.4, 1.2])
    qv = quat_multiply(quat_multiply(q, np.r_[0.0, v]), quat_conjugate(q))
    np.testing.assert_allclose(qv[1:], Rz(np.pi / 2) @ v, atol=tight)


# ---------------------------------------------------------------------------------------------
# Hamilton product and composition
# ---------------------------------------------------------------------------------------------
def test_hamilton_units() -> None:
    one, i, j, k = np.eye(4)
    np.testing.assert_array_equal(quat_multiply(i, j), k)
    np.testing.assert_array_equal(quat_multiply(j, k), i)
    np.testing.assert_array_equal(quat_multiply(k, i), j)
    np.testing.assert_array_equal(quat_multiply(j, i), -k)
    np.testing.assert_array_equal(quat_multiply(i, i), -one)
    np.testing.assert_array_equal(quat_multiply(one, k), k)


@given(unit_quats(), unit_quats())
def test_composition_matches_matrix_product(q_ab: np.ndarray, q_bc: np.ndarray) -> None:
    C_ab, C_bc = dcm_from_quat(q_ab), dcm_from_quat(q_bc)
    C_ac = dcm_from_quat(quat_multiply(q_ab, q_bc))
    np.testing.assert_allclose(C_ac, C_ab @ C_bc, rtol=0, atol=atol)


@given(eulers_full, eulers_full)
def test_composition_of_euler_built_rotations(e1: np.ndarray, e2: np.ndarray) -> None:
    q = quat_multiply(quat_from_euler(e1), quat_from_euler(e2))
    np.testing.assert_allclose(dcm_from_quat(q), ref_dcm(*e1) @ ref_dcm(*e2), rtol=0, atol=atol)


@given(unit_quats())
def test_conjugate_is_inverse(q: np.ndarray) -> None:
    np.testing.assert_allclose(quat_multiply(q, quat_conjugate(q)), [1, 0, 0, 0], atol=tight)
    np.testing.assert_allclose(dcm_from_quat(quat_conjugate(q)), dcm_from_quat(q).T, atol=tight)


def test_quat_multiply_broadcasts() -> None:
    rng = np.random.default_rng(1)
    p = quat_normalize(rng.normal(size=4))
    qs = quat_normalize(rng.normal(size=(7, 4)))
    out = quat_multiply(p, qs)
    assert out.shape == (7, 4)
    for n in range(7):
        np.testing.assert_allclose(out[n], quat_multiply(p, qs[n]), rtol=0, atol=0)


def test_quat_normalize_keeps_sign() -> None:
    q = np.array([-2.0, 0.0, 0.0, 0.0])
    np.testing.assert_array_equal(quat_normalize(q), [-1.0, 0.0, 0.0, 0.0])
    qs = np.array([[0.0, 3.0, 4.0, 0.0], [1.0, 1.0, 1.0, 1.0]])
    np.testing.assert_allclose(quat_normalize(qs), [[0, 0.6, 0.8, 0], [0.5, 0.5, 0.5, 0.5]])


def test_quat_normalize_zero_raises() -> None:
    with pytest.raises(LinerrError, match=r"q\[1\] must be a nonzero finite quaternion"):
        quat_normalize([[1.0, 0, 0, 0], [0.0, 0, 0, 0]])
    with pytest.raises(LinerrError, match=r"q must be a nonzero finite quaternion.*0\.0"):
        dcm_from_quat([0.0, 0, 0, 0])
    with pytest.raises(LinerrError, match=r"nonzero finite quaternion"):
        rotvec_from_quat([np.nan, 0, 0, 0])


# ---------------------------------------------------------------------------------------------
# round trips
# ---------------------------------------------------------------------------------------------
@settings(deadline=None)  # the first call imports scipy's Rotation (lazily, ~0.3-0.6 s)
@given(unit_quats())
def test_quat_dcm_quat(q: np.ndarray) -> None:
    assert quat_close(quat_from_dcm(dcm_from_quat(q)), q, atol)


@given(unit_quats())
def test_quat_euler_quat(q: np.ndarray) -> None:
    # any rotation, including near gimbal lock: compare as rotations
    assert quat_close(quat_from_euler(euler_from_quat(q)), q, atol)


@given(eulers)
def test_euler_dcm_euler(e: np.ndarray) -> None:
    # |pitch| <= 89.9 deg: angles are recovered individually
    assert np.all(angle_diff(euler_from_dcm(dcm_from_euler(e)), e) <= atol)


@given(eulers)
def test_euler_quat_euler(e: np.ndarray) -> None:
    assert np.all(angle_diff(euler_from_quat(quat_from_euler(e)), e) <= atol)


@given(eulers_full)
def test_dcm_euler_dcm_any_pitch(e: np.ndarray) -> None:
    # over the whole pitch range (gimbal lock included) the angles reproduce the matrix
    C = ref_dcm(*e)
    np.testing.assert_allclose(dcm_from_euler(euler_from_dcm(C)), C, rtol=0, atol=atol)


@given(rotvecs())
def test_rotvec_quat_rotvec(phi: np.ndarray) -> None:
    back = rotvec_from_quat(quat_from_rotvec(phi))
    th = np.linalg.norm(phi)
    if th < 1e-3:
        assert np.max(np.abs(back - phi)) <= rtol_small * th
    else:
        np.testing.assert_allclose(back, phi, rtol=0, atol=atol)


@given(rotvecs())
def test_rotvec_dcm_rotvec(phi: np.ndarray) -> None:
    back = rotvec_from_dcm(dcm_from_rotvec(phi))
    th = np.linalg.norm(phi)
    if th < 1e-3:
        assert np.max(np.abs(back - phi)) <= rtol_small * th
    else:
        np.testing.assert_allclose(back, phi, rtol=0, atol=atol)


@given(rotvecs())
def test_quat_from_rotvec_matches_closed_form(phi: np.ndarray) -> None:
    q = quat_from_rotvec(phi)
    ref = ref_quat_rotvec(phi)  # sin and division are relatively accurate even for tiny angles
    th = float(np.linalg.norm(phi))
    if th < 1e-3:
        # vector part relative to its size |q_vec| ~ th/2 (not per element: elements may be
        # subnormal), scalar part absolute
        assert np.max(np.abs(q[1:] - ref[1:])) <= rtol_small * th
        assert abs(q[0] - ref[0]) <= tight
    else:
        # absolute, dimensionless (near pi, w = cos(theta/2) is tiny, so not relative)
        np.testing.assert_allclose(q, ref, rtol=0, atol=tight)


@given(unit_quats())
def test_quat_rotvec_quat(q: np.ndarray) -> None:
    assert quat_close(quat_from_rotvec(rotvec_from_quat(q)), q, atol)


@given(unit_quats())
def test_rotvec_from_quat_norm_at_most_pi(q: np.ndarray) -> None:
    assert np.linalg.norm(rotvec_from_quat(q)) <= np.pi + 1e-15


@given(eulers_full)
def test_rotvec_euler_consistency(e: np.ndarray) -> None:
    C = ref_dcm(*e)
    np.testing.assert_allclose(dcm_from_rotvec(rotvec_from_dcm(C)), C, rtol=0, atol=atol)


def test_dcm_from_rotvec_matches_series_of_expm() -> None:
    phi = np.array([0.4, -0.7, 0.2])
    S = skew(phi)
    expm = np.eye(3)
    term = np.eye(3)
    for n in range(1, 40):
        term = term @ S / n
        expm = expm + term
    np.testing.assert_allclose(dcm_from_rotvec(phi), expm, rtol=0, atol=tight)


# ---------------------------------------------------------------------------------------------
# small angles and half-turns
# ---------------------------------------------------------------------------------------------
@pytest.mark.parametrize("mag", [0.0, 1e-300, 1e-12, 1e-9, 1e-6, 9.99e-4, 1e-3, 1.01e-3])
def test_tiny_rotation_vectors(mag: float) -> None:
    axis = np.array([2.0, -3.0, 6.0]) / 7.0
    phi = axis * mag
    q = quat_from_rotvec(phi)
    th2 = mag * mag
    # exact to double precision: w = 1 - th^2/8 + ..., vector = phi (1/2 - th^2/48 + ...)
    np.testing.assert_allclose(q[0], 1.0 - th2 / 8 + th2 * th2 / 384, rtol=1e-15, atol=0)
    np.testing.assert_allclose(q[1:], phi * (0.5 - th2 / 48 + th2 * th2 / 3840), rtol=1e-15)
    back = rotvec_from_quat(q)
    np.testing.assert_allclose(back, phi, rtol=rtol_small, atol=0)
    back_dcm = rotvec_from_dcm(dcm_from_rotvec(phi))
    np.testing.assert_allclose(back_dcm, phi, rtol=rtol_small, atol=0)


def test_rotvec_from_quat_scale_invariant_and_zero() -> None:
    q = quat_from_rotvec([1e-12, 0.0, -2e-12])
    np.testing.assert_allclose(rotvec_from_quat(5.0 * q), [1e-12, 0, -2e-12], rtol=rtol_small)
    np.testing.assert_array_equal(rotvec_from_quat([1.0, 0, 0, 0]), [0.0, 0.0, 0.0])
    np.testing.assert_array_equal(rotvec_from_quat([-1.0, 0, 0, 0]), [0.0, 0.0, 0.0])


@pytest.mark.parametrize("delta", [0.0, 1e-12, 1e-9, 1e-6])
def test_rotvec_near_pi(delta: float) -> None:
    axis = np.array([1.0, 2.0, 2.0]) / 3.0
    phi = axis * (np.pi - delta)
    np.testing.assert_allclose(rotvec_from_quat(quat_from_rotvec(phi)), phi, rtol=0, atol=atol)
    C = dcm_from_rotvec(phi)
    back = rotvec_from_dcm(C)
    # at exactly pi, phi and -phi are the same rotation
    assert min(np.max(np.abs(back - phi)), np.max(np.abs(back + phi))) <= atol
    np.testing.assert_allclose(dcm_from_rotvec(back), C, rtol=0, atol=atol)


def test_quat_from_rotvec_beyond_pi_is_canonical() -> None:
    phi = np.array([0.0, 0.0, 1.5 * np.pi])  # same rotation as -pi/2 about z
    q = quat_from_rotvec(phi)
    assert q[0] >= 0.0
    np.testing.assert_allclose(dcm_from_quat(q), Rz(1.5 * np.pi), atol=tight)
    np.testing.assert_allclose(rotvec_from_quat(q), [0, 0, -np.pi / 2], atol=tight)


# ---------------------------------------------------------------------------------------------
# canonical sign
# ---------------------------------------------------------------------------------------------
@given(unit_quats())
def test_builders_return_w_nonnegative(q: np.ndarray) -> None:
    assert quat_from_dcm(dcm_from_quat(q))[0] >= 0.0
    assert quat_from_euler(euler_from_quat(q))[0] >= 0.0
    assert quat_from_rotvec(rotvec_from_quat(q))[0] >= 0.0
    assert not np.signbit(quat_from_dcm(dcm_from_quat(q))[0])


def test_half_turn_sign_rule() -> None:
    # w == 0: first nonzero of (x, y, z) is positive
    for C, expected in [
        (np.diag([1.0, -1.0, -1.0]), [0, 1, 0, 0]),
        (np.diag([-1.0, 1.0, -1.0]), [0, 0, 1, 0]),
        (np.diag([-1.0, -1.0, 1.0]), [0, 0, 0, 1]),
    ]:
        np.testing.assert_allclose(quat_from_dcm(C), expected, atol=tight)
    q = quat_from_rotvec([0.0, -np.pi, 0.0])
    assert q[0] >= 0.0
    np.testing.assert_allclose(dcm_from_quat(q), Ry(np.pi), atol=tight)


def test_canonical_sign_vectorized() -> None:
    rng = np.random.default_rng(7)
    q = quat_normalize(rng.normal(size=(50, 4)))
    out = quat_from_dcm(dcm_from_quat(q))
    assert np.all(out[:, 0] >= 0.0)
    flip = np.where(q[:, :1] < 0, -1.0, 1.0)
    np.testing.assert_allclose(out, q * flip, rtol=0, atol=atol)


# ---------------------------------------------------------------------------------------------
# gimbal lock
# ---------------------------------------------------------------------------------------------
@pytest.mark.parametrize("sign", [1.0, -1.0])
@pytest.mark.parametrize("roll_yaw", [(0.3, 1.0), (-2.0, 2.9), (3.0, -3.0), (0.0, 0.5)])
def test_near_gimbal_lock_89_9_deg(sign: float, roll_yaw: tuple[float, float]) -> None:
    r, y = roll_yaw
    e = np.array([r, sign * PITCH_NEAR_LOCK, y])
    C = ref_dcm(*e)
    assert np.all(angle_diff(euler_from_dcm(C), e) <= atol)
    assert np.all(angle_diff(euler_from_quat(quat_from_euler(e)), e) <= atol)
    assert quat_close(quat_from_euler(euler_from_dcm(C)), quat_from_dcm(C), atol)


@pytest.mark.parametrize("roll_yaw", [(0.3, 1.0), (-2.0, 2.9), (3.0, -3.0), (0.7, 0.0)])
def test_exact_gimbal_lock_convention(roll_yaw: tuple[float, float]) -> None:
    r, y = roll_yaw
    for sign in (1.0, -1.0):
        C = ref_dcm(r, sign * np.pi / 2, y)
        out = euler_from_dcm(C)
        assert not np.any(np.isnan(out))
        assert out[0] == 0.0  # roll: exactly zero by convention
        assert abs(out[1] - sign * np.pi / 2) <= atol
        # +90: only yaw - roll is defined; -90: only yaw + roll
        assert angle_diff(out[2], y - sign * r) <= atol
        np.testing.assert_allclose(dcm_from_euler(out), C, rtol=0, atol=atol)
        out_q = euler_from_quat(quat_from_dcm(C))
        assert out_q[0] == 0.0
        assert angle_diff(out_q[2], y - sign * r) <= atol


def test_gimbal_lock_threshold_neighbourhood() -> None:
    # just outside the lock threshold the generic branch still reproduces the DCM
    for dp in (10 * GIMBAL_LOCK_TOL, 1e-10, 1e-7):
        C = ref_dcm(0.4, np.pi / 2 - dp, -1.1)
        out = euler_from_dcm(C)
        np.testing.assert_allclose(dcm_from_euler(out), C, rtol=0, atol=atol)


def test_euler_ranges() -> None:
    C = ref_dcm(np.pi, 0.2, np.pi)
    out = euler_from_dcm(C)
    assert -np.pi < out[0] <= np.pi
    assert -np.pi < out[2] <= np.pi
    np.testing.assert_allclose(dcm_from_euler(out), C, atol=tight)
    # out of range input angles come back wrapped, pitch folded into [-90, 90] deg
    e = np.array([4.0, 2.0, -7.0])
    out = euler_from_dcm(dcm_from_euler(e))
    assert abs(out[1]) <= np.pi / 2
    np.testing.assert_allclose(dcm_from_euler(out), dcm_from_euler(e), atol=tight)


# ---------------------------------------------------------------------------------------------
# skew, wrap_angle, orthonormality
# ---------------------------------------------------------------------------------------------
@given(
    hnp.arrays(np.float64, 3, elements=st.floats(-10, 10)),
    hnp.arrays(np.float64, 3, elements=st.floats(-10, 10)),
)
def test_skew_is_cross_product(a: np.ndarray, b: np.ndarray) -> None:
    np.testing.assert_allclose(skew(a) @ b, np.cross(a, b), rtol=0, atol=1e-12)
    np.testing.assert_array_equal(skew(a), -skew(a).T)


def test_skew_vectorized() -> None:
    v = np.arange(12.0).reshape(4, 3)
    S = skew(v)
    assert S.shape == (4, 3, 3)
    for n in range(4):
        np.testing.assert_array_equal(S[n], skew(v[n]))


@pytest.mark.parametrize(
    ("x", "expected"),
    [
        (0.0, 0.0),
        (np.pi, np.pi),
        (-np.pi, np.pi),
        (3 * np.pi, np.pi),
        (-3 * np.pi, np.pi),
        (2 * np.pi, 0.0),
        (1.5 * np.pi, -0.5 * np.pi),
        (-1e-20, -1e-20),
        (1e-12, 1e-12),
    ],
)
def test_wrap_angle_values(x: float, expected: float) -> None:
    out = wrap_angle(x)
    assert isinstance(out, float)
    assert abs(out - expected) <= 4 * np.finfo(float).eps * max(1.0, abs(x))


def test_wrap_angle_tiny_below_minus_pi() -> None:
    x = np.nextafter(-np.pi, -4.0)
    out = wrap_angle(x)
    assert -np.pi < out <= np.pi


@given(st.floats(-1e4, 1e4, allow_nan=False))
def test_wrap_angle_property(x: float) -> None:
    out = wrap_angle(x)
    assert -np.pi < out <= np.pi
    k = (x - out) / (2 * np.pi)
    assert abs(k - round(k)) <= 1e-12 * max(1.0, abs(x))
    if -np.pi < x <= np.pi:
        assert out == x


def test_wrap_angle_array_shape() -> None:
    x = np.linspace(-20, 20, 24).reshape(2, 3, 4)
    out = wrap_angle(x)
    assert out.shape == (2, 3, 4)
    np.testing.assert_allclose(np.sin(out), np.sin(x), atol=1e-13)
    np.testing.assert_allclose(np.cos(out), np.cos(x), atol=1e-13)


def test_dcm_orthonormality_error() -> None:
    assert dcm_orthonormality_error(np.eye(3)) == 0.0
    C = ref_dcm(0.1, 0.2, 0.3)
    assert dcm_orthonormality_error(C) <= tight
    bad = C * (1.0 + 1e-6)
    # C C^T = (1 + 1e-6)^2 I, so the error is 2e-6 + 1e-12
    np.testing.assert_allclose(dcm_orthonormality_error(bad), 2e-6 + 1e-12, rtol=1e-9)
    stack = np.stack([np.eye(3), bad, 2 * np.eye(3)])
    out = dcm_orthonormality_error(stack)
    assert out.shape == (3,)
    np.testing.assert_allclose(out, [0.0, 2e-6 + 1e-12, 3.0], rtol=1e-9)


# ---------------------------------------------------------------------------------------------
# vectorized shapes
# ---------------------------------------------------------------------------------------------
VEC_FUNCS = [
    (dcm_from_euler, 3, (3, 3)),
    (quat_from_euler, 3, (4,)),
    (quat_from_rotvec, 3, (4,)),
    (dcm_from_rotvec, 3, (3, 3)),
    (skew, 3, (3, 3)),
    (dcm_from_quat, 4, (3, 3)),
    (euler_from_quat, 4, (3,)),
    (rotvec_from_quat, 4, (3,)),
    (quat_conjugate, 4, (4,)),
    (quat_normalize, 4, (4,)),
]
MAT_FUNCS = [
    (euler_from_dcm, (3,)),
    (quat_from_dcm, (4,)),
    (rotvec_from_dcm, (3,)),
]


@pytest.mark.parametrize(("func", "n_in", "out_tail"), VEC_FUNCS)
@pytest.mark.parametrize("lead", [(), (1,), (6,), (2, 5)])
def test_vector_input_shapes(
    func: Callable[..., Any], n_in: int, out_tail: tuple[int, ...], lead: tuple[int, ...]
) -> None:
    rng = np.random.default_rng(3)
    x = rng.normal(size=(*lead, n_in))
    out = func(x)
    assert out.shape == (*lead, *out_tail)
    flat_in = x.reshape(-1, n_in)
    flat_out = out.reshape(-1, *out_tail)
    for n in range(flat_in.shape[0]):
        np.testing.assert_allclose(flat_out[n], func(flat_in[n]), rtol=0, atol=tight)


@pytest.mark.parametrize(("func", "out_tail"), MAT_FUNCS)
@pytest.mark.parametrize("lead", [(), (1,), (6,), (2, 5)])
def test_matrix_input_shapes(
    func: Callable[..., Any], out_tail: tuple[int, ...], lead: tuple[int, ...]
) -> None:
    rng = np.random.default_rng(4)
    C = dcm_from_euler(rng.uniform(-1.5, 1.5, size=(*lead, 3)))
    out = func(C)
    assert out.shape == (*lead, *out_tail)
    flat_in = C.reshape(-1, 3, 3)
    flat_out = out.reshape(-1, *out_tail)
    for n in range(flat_in.shape[0]):
        np.testing.assert_allclose(flat_out[n], func(flat_in[n]), rtol=0, atol=tight)


def test_empty_time_axis() -> None:
    assert dcm_from_euler(np.zeros((0, 3))).shape == (0, 3, 3)
    assert quat_from_dcm(np.zeros((0, 3, 3))).shape == (0, 4)
    assert euler_from_dcm(np.zeros((0, 3, 3))).shape == (0, 3)
    assert dcm_from_quat(np.zeros((0, 4))).shape == (0, 3, 3)
    assert rotvec_from_quat(np.zeros((0, 4))).shape == (0, 3)


def test_accepts_lists_and_ints() -> None:
    np.testing.assert_allclose(dcm_from_euler([0, 0, 0]), np.eye(3), atol=0)
    np.testing.assert_allclose(quat_from_dcm(np.eye(3, dtype=int)), [1, 0, 0, 0], atol=0)


# ---------------------------------------------------------------------------------------------
# bad shapes
# ---------------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("func", "name", "bad"),
    [
        (dcm_from_euler, "euler", np.zeros(4)),
        (quat_from_euler, "euler", np.zeros((5, 2))),
        (quat_from_rotvec, "rotvec", np.zeros((3, 4))),
        (dcm_from_rotvec, "rotvec", np.float64(1.0)),
        (skew, "v", np.zeros(2)),
        (dcm_from_quat, "q", np.zeros(3)),
        (euler_from_quat, "q", np.zeros((2, 3))),
        (rotvec_from_quat, "q", np.zeros((4, 3))),
        (quat_conjugate, "q", np.zeros(5)),
        (quat_normalize, "q", np.zeros((1, 3))),
        (euler_from_dcm, "C", np.zeros(9)),
        (quat_from_dcm, "C", np.zeros((3, 4))),
        (rotvec_from_dcm, "C", np.zeros((5, 4, 3))),
        (dcm_orthonormality_error, "C", np.zeros((2, 2))),
    ],
)
def test_bad_shape_raises(func: Callable[..., Any], name: str, bad: np.ndarray) -> None:
    shape = str(bad.shape).replace("(", r"\(").replace(")", r"\)")
    with pytest.raises(ValueError, match=rf"^{name} must have shape .*got shape {shape}$"):
        func(bad)


def test_bad_shape_raises_linerr_error_for_both_product_arguments() -> None:
    with pytest.raises(LinerrError, match=r"^p must have shape .*got shape \(3,\)"):
        quat_multiply(np.zeros(3), np.zeros(4))
    with pytest.raises(LinerrError, match=r"^q must have shape .*got shape \(2, 5\)"):
        quat_multiply(np.zeros(4), np.zeros((2, 5)))


def test_non_numeric_input_raises() -> None:
    with pytest.raises(LinerrError, match=r"euler must be a numeric array"):
        dcm_from_euler(["a", "b", "c"])


@settings(max_examples=50)
@given(hnp.arrays(np.float64, (8, 3), elements=st.floats(-np.pi, np.pi)))
def test_vectorized_round_trip_property(e: np.ndarray) -> None:
    e = e.copy()
    e[:, 1] = np.clip(e[:, 1], -PITCH_NEAR_LOCK, PITCH_NEAR_LOCK)
    assert np.all(angle_diff(euler_from_dcm(dcm_from_euler(e)), e) <= atol)


def test_dcm_from_quat_is_scipys_matrix_bit_for_bit() -> None:
    """The closed form (no scipy import) gives scipy's Rotation.as_matrix floats exactly, for
    unit and unnormalized quaternions over 10 decades of norm and any leading shape."""
    from scipy.spatial.transform import Rotation

    rng = np.random.default_rng(20)
    q = rng.standard_normal((50_000, 4)) * np.exp(rng.uniform(-11.0, 11.0, (50_000, 1)))
    q[:500] /= np.linalg.norm(q[:500], axis=1)[:, None]
    q[500] = [0.0, 0.0, 0.0, 2.0]
    ref = Rotation.from_quat(q[:, [1, 2, 3, 0]]).as_matrix()
    assert np.array_equal(dcm_from_quat(q), ref)
    assert np.array_equal(dcm_from_quat(q[:12].reshape(3, 4, 4)), ref[:12].reshape(3, 4, 3, 3))
    assert np.array_equal(dcm_from_quat(q[7]), ref[7])
