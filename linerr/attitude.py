"""Attitude representations and conversions: DCM, Euler angles, quaternions, rotation vectors.

Conventions (see ``docs/conventions.md``):

* ``C_n_b = Rz(yaw) @ Ry(pitch) @ Rx(roll)`` projects body (FRD) vectors into NED:
  ``v_n = C_n_b @ v_b``.
  ``Rx``, ``Ry``, ``Rz`` are the usual right-handed elementary rotation matrices, e.g.
  ``Rz(a) = [[cos a, -sin a, 0], [sin a, cos a, 0], [0, 0, 1]]``.
* Euler arrays are ordered ``(roll, pitch, yaw)`` in radians (aerospace z-y-x sequence).
* Quaternions are scalar first ``[w, x, y, z]`` with the Hamilton product. ``q_nb`` describes the
  same rotation as ``C_n_b`` (``dcm_from_quat(q_nb) == C_n_b``), and
  ``dcm_from_quat(quat_multiply(q_ab, q_bc)) == C_a_b @ C_b_c``.
* A rotation vector ``phi`` (rad) is the axis times the angle of the same rotation:
  ``dcm_from_rotvec(phi) = expm(skew(phi))`` and ``quat_from_rotvec(phi) = [cos(|phi|/2),
  sin(|phi|/2) phi / |phi|]``.

Canonical quaternion sign: every function that *builds* a quaternion from another representation
(:func:`quat_from_dcm`, :func:`quat_from_euler`, :func:`quat_from_rotvec`) returns the one with
``w >= 0``; when ``w == 0`` exactly (a half-turn) the first nonzero of ``x, y, z`` is made positive.
:func:`quat_multiply`, :func:`quat_conjugate` and :func:`quat_normalize` keep the sign they are
given (an integrator needs a continuous quaternion history).

Gimbal lock: :func:`euler_from_dcm` uses atan2 forms throughout, so it stays accurate close to
pitch = +-90 deg. When ``hypot(C[2,1], C[2,2]) <= GIMBAL_LOCK_TOL`` (``|pitch|`` within about
1e-13 rad of 90 deg) roll is not observable; it is then set to exactly 0 and the whole rotation
about the vertical goes into yaw (at pitch +90 deg the DCM fixes only ``yaw - roll``, at -90 deg
only ``yaw + roll``). The returned angles always reproduce the DCM.

All functions accept a single item (``(3,)``, ``(4,)`` or ``(3, 3)``) or a stack with leading axes
(time first, ``(n, 3)``, ``(n, 4)``, ``(n, 3, 3)``; more leading axes work too) and return the
matching shape. Inputs with a wrong trailing shape raise :class:`linerr.errors.LinerrError` (a
``ValueError``) naming the argument and its shape. ``scipy.spatial.transform.Rotation`` (scalar
last) is used internally for the DCM/quaternion/Euler conversions; its "active" rotation matrix of a
quaternion is exactly our ``C_n_b`` for ``q_nb``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from linerr.errors import LinerrError

if TYPE_CHECKING:
    from scipy.spatial.transform import Rotation

__all__ = [
    "GIMBAL_LOCK_TOL",
    "dcm_from_euler",
    "dcm_from_quat",
    "dcm_from_rotvec",
    "dcm_orthonormality_error",
    "euler_from_dcm",
    "euler_from_quat",
    "quat_conjugate",
    "quat_from_dcm",
    "quat_from_euler",
    "quat_from_rotvec",
    "quat_multiply",
    "quat_normalize",
    "rotvec_from_dcm",
    "rotvec_from_quat",
    "skew",
    "wrap_angle",
]

FloatArray = NDArray[np.float64]

#: Threshold on ``hypot(C[2,1], C[2,2])`` (= cos(pitch)) below which roll is taken as 0.
GIMBAL_LOCK_TOL = 1e-13

# Below these magnitudes the closed forms are replaced by Taylor series (both are accurate to
# machine precision where they meet; the series avoid 0/0 and any loss for tiny angles).
_SMALL_ANGLE = 1e-3  # rad, |rotvec| for quat_from_rotvec
_SMALL_RATIO = 1e-3  # |v| / w for rotvec_from_quat


# --------------------------------------------------------------------------------------------
# input checking
# --------------------------------------------------------------------------------------------
def _as_float(x: ArrayLike, name: str) -> FloatArray:
    try:
        arr = np.asarray(x, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise LinerrError(f"{name} must be a numeric array; got {x!r}") from exc
    return arr


def _vec(x: ArrayLike, name: str, n: int) -> FloatArray:
    """Check ``x`` has shape ``(..., n)`` and return it as a float array."""
    arr = _as_float(x, name)
    if arr.ndim < 1 or arr.shape[-1] != n:
        raise LinerrError(
            f"{name} must have shape ({n},) or (..., {n}) (e.g. (n_time, {n})); "
            f"got shape {arr.shape}"
        )
    return arr


def _mat(x: ArrayLike, name: str) -> FloatArray:
    """Check ``x`` has shape ``(..., 3, 3)`` and return it as a float array."""
    arr = _as_float(x, name)
    if arr.ndim < 2 or arr.shape[-2:] != (3, 3):
        raise LinerrError(
            f"{name} must have shape (3, 3) or (..., 3, 3) (e.g. (n_time, 3, 3)); "
            f"got shape {arr.shape}"
        )
    return arr


def _check_nonzero_quat(q: FloatArray, name: str) -> FloatArray:
    """Return the norms of ``q`` (..., 4), raising if any is zero or not finite."""
    norm = np.sqrt(np.sum(q * q, axis=-1))
    bad = ~(np.isfinite(norm) & (norm > 0.0))
    if np.any(bad):
        idx = tuple(int(i) for i in np.argwhere(np.atleast_1d(bad))[0])
        where = f"{name}[{', '.join(map(str, idx))}]" if q.ndim > 1 else name
        raw = q[idx] if q.ndim > 1 else q
        raise LinerrError(
            f"{where} must be a nonzero finite quaternion [w, x, y, z]; got {raw.tolist()}"
        )
    return norm


# --------------------------------------------------------------------------------------------
# scipy bridge (scalar last <-> scalar first), flattened so any leading shape works
# --------------------------------------------------------------------------------------------
def _from_scipy_quat(rot: Rotation, lead: tuple[int, ...]) -> FloatArray:
    xyzw = np.asarray(rot.as_quat(), dtype=np.float64).reshape(-1, 4)
    q = xyzw[:, [3, 0, 1, 2]]
    return _canonical(q).reshape(*lead, 4)


def _canonical(q: FloatArray) -> FloatArray:
    """Flip quaternions so that w >= 0 (and, for w == 0, the first nonzero vector part is > 0)."""
    w = q[..., 0]
    vec = q[..., 1:]
    nz = vec != 0.0
    first = np.take_along_axis(vec, np.argmax(nz, axis=-1)[..., None], axis=-1)[..., 0]
    flip = (w < 0.0) | ((w == 0.0) & (first < 0.0))
    out = np.where(flip[..., None], -q, q)
    # no -0.0 scalar part, so "w >= 0" also holds for signbit checks
    out[..., 0] = np.abs(out[..., 0])
    return out


# --------------------------------------------------------------------------------------------
# small hand-written pieces
# --------------------------------------------------------------------------------------------
def skew(v: ArrayLike) -> FloatArray:
    """Skew-symmetric (cross-product) matrix.

    Parameters
    ----------
    v : array_like, shape (3,) or (..., 3)
        Vector(s), any unit.

    Returns
    -------
    ndarray, shape (3, 3) or (..., 3, 3)
        ``S`` with ``S @ u == cross(v, u)``: ``[[0, -z, y], [z, 0, -x], [-y, x, 0]]``.
    """
    a = _vec(v, "v", 3)
    out = np.zeros((*a.shape[:-1], 3, 3))
    x, y, z = a[..., 0], a[..., 1], a[..., 2]
    out[..., 0, 1] = -z
    out[..., 0, 2] = y
    out[..., 1, 0] = z
    out[..., 1, 2] = -x
    out[..., 2, 0] = -y
    out[..., 2, 1] = x
    return out


def wrap_angle(x: ArrayLike) -> Any:
    """Wrap angles to the half-open interval (-pi, pi].

    Values already inside (-pi, pi] are returned bit-for-bit unchanged (no loss of precision for
    small angles); ``-pi`` maps to ``+pi``.

    Parameters
    ----------
    x : float or array_like, any shape
        Angle(s), rad.

    Returns
    -------
    float or ndarray
        Wrapped angle(s), rad, same shape as ``x`` (a Python ``float`` for scalar input).
    """
    a = _as_float(x, "x")
    inside = (a > -np.pi) & (a <= np.pi)
    wrapped = np.pi - np.mod(np.pi - a, 2.0 * np.pi)
    # np.mod can round up to exactly 2 pi for tiny negative arguments, giving -pi: fix it.
    wrapped = np.where(wrapped <= -np.pi, wrapped + 2.0 * np.pi, wrapped)
    out = np.where(inside, a, wrapped)
    if out.ndim == 0:
        return float(out)
    return out


def quat_multiply(p: ArrayLike, q: ArrayLike) -> FloatArray:
    """Hamilton product ``p (x) q`` of scalar-first quaternions.

    Composition rule: ``dcm_from_quat(quat_multiply(q_ab, q_bc)) == C_a_b @ C_b_c``, i.e.
    ``q_ac = quat_multiply(q_ab, q_bc)``.

    Parameters
    ----------
    p, q : array_like, shape (4,) or (..., 4)
        Quaternions ``[w, x, y, z]``; leading axes broadcast against each other.

    Returns
    -------
    ndarray, shape (4,) or broadcast (..., 4)
        The product (not renormalized, sign kept).
    """
    a = _vec(p, "p", 4)
    b = _vec(q, "q", 4)
    pw, px, py, pz = a[..., 0], a[..., 1], a[..., 2], a[..., 3]
    qw, qx, qy, qz = b[..., 0], b[..., 1], b[..., 2], b[..., 3]
    return np.stack(
        [
            pw * qw - px * qx - py * qy - pz * qz,
            pw * qx + px * qw + py * qz - pz * qy,
            pw * qy - px * qz + py * qw + pz * qx,
            pw * qz + px * qy - py * qx + pz * qw,
        ],
        axis=-1,
    )


def quat_conjugate(q: ArrayLike) -> FloatArray:
    """Quaternion conjugate ``[w, -x, -y, -z]`` (the inverse rotation for a unit quaternion).

    Parameters
    ----------
    q : array_like, shape (4,) or (..., 4)
        Quaternion(s) ``[w, x, y, z]``; ``quat_conjugate(q_nb)`` is ``q_bn``.

    Returns
    -------
    ndarray, shape like ``q``
    """
    a = _vec(q, "q", 4)
    out = -a
    out[..., 0] = a[..., 0]
    return out


def quat_normalize(q: ArrayLike) -> FloatArray:
    """Scale quaternion(s) to unit norm, keeping their sign.

    Parameters
    ----------
    q : array_like, shape (4,) or (..., 4)
        Nonzero finite quaternion(s) ``[w, x, y, z]``.

    Returns
    -------
    ndarray, shape like ``q``

    Raises
    ------
    LinerrError
        If any quaternion has zero or non-finite norm.
    """
    a = _vec(q, "q", 4)
    norm = _check_nonzero_quat(a, "q")
    return a / norm[..., None]


# --------------------------------------------------------------------------------------------
# DCM <-> quaternion <-> Euler (scipy where it fits)
# --------------------------------------------------------------------------------------------
def dcm_from_quat(q: ArrayLike) -> FloatArray:
    """Direction cosine matrix of a quaternion.

    Parameters
    ----------
    q : array_like, shape (4,) or (..., 4)
        Quaternion(s) ``q_nb = [w, x, y, z]``; normalized internally (must be nonzero).

    Returns
    -------
    ndarray, shape (3, 3) or (..., 3, 3)
        ``C_n_b`` (projects b into n).
    """
    a = _vec(q, "q", 4)
    _check_nonzero_quat(a, "q")
    lead = a.shape[:-1]
    if a.size == 0:
        return np.zeros((*lead, 3, 3))
    # Closed form in plain numpy (no scipy import): normalized as scipy's Rotation does (norm
    # summed x, y, z, w; divided), then its matrix formula, term for term: the same floats.
    flat = a.reshape(-1, 4)
    w, x, y, z = flat[:, 0], flat[:, 1], flat[:, 2], flat[:, 3]
    norm = np.sqrt(((x * x + y * y) + z * z) + w * w)
    w, x, y, z = w / norm, x / norm, y / norm, z / norm
    x2, y2, z2, w2 = x * x, y * y, z * z, w * w
    xy, zw, xz, yw, yz, xw = x * y, z * w, x * z, y * w, y * z, x * w
    mat = np.empty((flat.shape[0], 3, 3))
    mat[:, 0, 0] = x2 - y2 - z2 + w2
    mat[:, 1, 0] = 2.0 * (xy + zw)
    mat[:, 2, 0] = 2.0 * (xz - yw)
    mat[:, 0, 1] = 2.0 * (xy - zw)
    mat[:, 1, 1] = -x2 + y2 - z2 + w2
    mat[:, 2, 1] = 2.0 * (yz + xw)
    mat[:, 0, 2] = 2.0 * (xz + yw)
    mat[:, 1, 2] = 2.0 * (yz - xw)
    mat[:, 2, 2] = -x2 - y2 + z2 + w2
    return mat.reshape(*lead, 3, 3)


def quat_from_dcm(C: ArrayLike) -> FloatArray:
    """Quaternion of a direction cosine matrix, canonical sign ``w >= 0``.

    Parameters
    ----------
    C : array_like, shape (3, 3) or (..., 3, 3)
        ``C_n_b``, assumed orthonormal (a slightly non-orthonormal matrix is mapped to a nearby
        rotation by scipy).

    Returns
    -------
    ndarray, shape (4,) or (..., 4)
        Unit ``q_nb = [w, x, y, z]`` with ``w >= 0`` (for ``w == 0`` the first nonzero of x, y, z
        is positive).
    """
    a = _mat(C, "C")
    lead = a.shape[:-2]
    if a.size == 0:
        return np.zeros((*lead, 4))
    from scipy.spatial.transform import Rotation

    return _from_scipy_quat(Rotation.from_matrix(a.reshape(-1, 3, 3)), lead)


def dcm_from_euler(euler: ArrayLike) -> FloatArray:
    """DCM ``C_n_b = Rz(yaw) Ry(pitch) Rx(roll)`` from Euler angles.

    Parameters
    ----------
    euler : array_like, shape (3,) or (..., 3)
        ``(roll, pitch, yaw)``, rad. Any real values are accepted.

    Returns
    -------
    ndarray, shape (3, 3) or (..., 3, 3)
        ``C_n_b`` (projects body into NED).
    """
    e = _vec(euler, "euler", 3)
    # Closed form in plain numpy: scipy's Rotation is ~10x slower for the 10^6-point arrays of
    # the trajectory generator.
    sr, cr = np.sin(e[..., 0]), np.cos(e[..., 0])
    sp, cp = np.sin(e[..., 1]), np.cos(e[..., 1])
    sy, cy = np.sin(e[..., 2]), np.cos(e[..., 2])
    C = np.empty((*e.shape[:-1], 3, 3))
    C[..., 0, 0] = cp * cy
    C[..., 0, 1] = sr * sp * cy - cr * sy
    C[..., 0, 2] = cr * sp * cy + sr * sy
    C[..., 1, 0] = cp * sy
    C[..., 1, 1] = sr * sp * sy + cr * cy
    C[..., 1, 2] = cr * sp * sy - sr * cy
    C[..., 2, 0] = -sp
    C[..., 2, 1] = sr * cp
    C[..., 2, 2] = cr * cp
    return C


def quat_from_euler(euler: ArrayLike) -> FloatArray:
    """Quaternion ``q_nb`` from Euler angles, canonical sign ``w >= 0``.

    Parameters
    ----------
    euler : array_like, shape (3,) or (..., 3)
        ``(roll, pitch, yaw)``, rad.

    Returns
    -------
    ndarray, shape (4,) or (..., 4)
        Unit ``q_nb = qz(yaw) (x) qy(pitch) (x) qx(roll)``, ``[w, x, y, z]`` with ``w >= 0``.
    """
    h = 0.5 * _vec(euler, "euler", 3)
    sr, cr = np.sin(h[..., 0]), np.cos(h[..., 0])
    sp, cp = np.sin(h[..., 1]), np.cos(h[..., 1])
    sy, cy = np.sin(h[..., 2]), np.cos(h[..., 2])
    q = np.stack(
        [
            cr * cp * cy + sr * sp * sy,
            sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy,
        ],
        axis=-1,
    )
    return _canonical(q)


def euler_from_dcm(C: ArrayLike) -> FloatArray:
    """Euler angles (roll, pitch, yaw) of ``C_n_b = Rz(yaw) Ry(pitch) Rx(roll)``.

    Uses only atan2 forms::

        pitch = atan2(-C20, hypot(C00, C10))            in [-pi/2, pi/2]
        roll  = atan2(C21, C22)                         in (-pi, pi]
        yaw   = atan2(C02 sin(roll) - C01 cos(roll),
                      C11 cos(roll) - C12 sin(roll))    in (-pi, pi]

    (yaw is read from ``C @ Rx(-roll) = Rz(yaw) Ry(pitch)``, so it is consistent with the roll
    actually returned and the angles reproduce ``C`` to rounding even close to gimbal lock.)

    Gimbal lock: when ``hypot(C21, C22) <= GIMBAL_LOCK_TOL`` (pitch within ~1e-13 rad of +-90 deg),
    roll is set to exactly 0 and yaw = ``atan2(-C01, C11)`` carries the whole rotation about the
    vertical (``yaw - roll`` at +90 deg, ``yaw + roll`` at -90 deg). Never returns NaN for finite
    input.

    Parameters
    ----------
    C : array_like, shape (3, 3) or (..., 3, 3)
        ``C_n_b``, assumed orthonormal.

    Returns
    -------
    ndarray, shape (3,) or (..., 3)
        ``(roll, pitch, yaw)``, rad; roll and yaw in (-pi, pi], pitch in [-pi/2, pi/2].
    """
    a = _mat(C, "C")
    c00, c01, c02 = a[..., 0, 0], a[..., 0, 1], a[..., 0, 2]
    c10, c11, c12 = a[..., 1, 0], a[..., 1, 1], a[..., 1, 2]
    c20, c21, c22 = a[..., 2, 0], a[..., 2, 1], a[..., 2, 2]
    pitch = np.arctan2(-c20, np.hypot(c00, c10))
    locked = np.hypot(c21, c22) <= GIMBAL_LOCK_TOL
    roll = np.where(locked, 0.0, np.arctan2(c21, c22))
    sr, cr = np.sin(roll), np.cos(roll)
    yaw = np.arctan2(c02 * sr - c01 * cr, c11 * cr - c12 * sr)
    out = np.stack([roll, pitch, yaw], axis=-1)
    # atan2 returns -pi for (-0.0, negative); map to the documented half-open range
    out[..., 0] = wrap_angle(out[..., 0])
    out[..., 2] = wrap_angle(out[..., 2])
    return out


def euler_from_quat(q: ArrayLike) -> FloatArray:
    """Euler angles (roll, pitch, yaw) of a quaternion ``q_nb``.

    Same conventions (ranges, gimbal lock) as :func:`euler_from_dcm`, applied to
    ``dcm_from_quat(q)``.

    Parameters
    ----------
    q : array_like, shape (4,) or (..., 4)
        ``q_nb = [w, x, y, z]``, nonzero (normalized internally).

    Returns
    -------
    ndarray, shape (3,) or (..., 3)
        ``(roll, pitch, yaw)``, rad.
    """
    a = _vec(q, "q", 4)
    return euler_from_dcm(dcm_from_quat(a))


# --------------------------------------------------------------------------------------------
# rotation vectors (hand-written, series for small angles)
# --------------------------------------------------------------------------------------------
def quat_from_rotvec(rotvec: ArrayLike) -> FloatArray:
    """Quaternion of a rotation vector (the exponential map), canonical sign ``w >= 0``.

    ``q = [cos(theta/2), sin(theta/2) / theta * rotvec]`` with ``theta = |rotvec|``; below
    ``theta = 1e-3`` rad both factors come from their Taylor series (to theta**6), so the result
    is accurate to machine precision from ``theta = 0`` up. ``rotvec`` is expressed in the same
    sense as the quaternion: ``dcm_from_quat(quat_from_rotvec(phi)) == expm(skew(phi))``.

    Parameters
    ----------
    rotvec : array_like, shape (3,) or (..., 3)
        Rotation vector(s), rad (axis times angle). Norms above pi are allowed; the returned
        quaternion is then sign-flipped to keep ``w >= 0``.

    Returns
    -------
    ndarray, shape (4,) or (..., 4)
        Unit quaternion(s) ``[w, x, y, z]``, ``w >= 0``.
    """
    v = _vec(rotvec, "rotvec", 3)
    theta2 = np.sum(v * v, axis=-1)
    theta = np.sqrt(theta2)
    small = theta < _SMALL_ANGLE
    half = 0.5 * theta
    with np.errstate(invalid="ignore", divide="ignore"):
        k_big = np.sin(half) / np.where(small, 1.0, theta)
    # sin(t/2)/t = 1/2 - t^2/48 + t^4/3840 - t^6/645120 ; cos(t/2) = 1 - t^2/8 + t^4/384 - t^6/46080
    k_small = 0.5 + theta2 * (-1.0 / 48.0 + theta2 * (1.0 / 3840.0 - theta2 / 645120.0))
    w_small = 1.0 + theta2 * (-1.0 / 8.0 + theta2 * (1.0 / 384.0 - theta2 / 46080.0))
    k = np.where(small, k_small, k_big)
    w = np.where(small, w_small, np.cos(half))
    q = np.concatenate([w[..., None], k[..., None] * v], axis=-1)
    return _canonical(q)


def rotvec_from_quat(q: ArrayLike) -> FloatArray:
    """Rotation vector (the logarithmic map) of a quaternion, angle in [0, pi].

    The quaternion is first put in canonical sign (``w >= 0``), so the result has norm
    ``theta = 2 atan2(|v|, w)`` in [0, pi]. With ``v = [x, y, z]`` the result is
    ``2 atan2(|v|, w) / |v| * v``; when ``|v| / w < 1e-3`` the factor comes from the series of
    ``atan(t)/t`` (to t**8), accurate to machine precision down to ``theta = 0``. The input does not
    have to be unit (the formula is scale invariant).

    Parameters
    ----------
    q : array_like, shape (4,) or (..., 4)
        Nonzero quaternion(s) ``[w, x, y, z]``.

    Returns
    -------
    ndarray, shape (3,) or (..., 3)
        Rotation vector(s), rad.
    """
    a = _vec(q, "q", 4)
    _check_nonzero_quat(a, "q")
    c = _canonical(a)
    w = c[..., 0]
    vec = c[..., 1:]
    s = np.sqrt(np.sum(vec * vec, axis=-1))
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        t = s / w  # >= 0 ; inf (or huge) when w == 0 (or tiny)
        small = t < _SMALL_RATIO
        k_big = 2.0 * np.arctan2(s, w) / np.where(small, 1.0, s)
        t2 = np.where(small, t * t, 0.0)
        # 2 atan(t) / (t w) with atan(t)/t = 1 - t^2/3 + t^4/5 - t^6/7 + t^8/9
        series = 1.0 + t2 * (-1.0 / 3.0 + t2 * (1.0 / 5.0 + t2 * (-1.0 / 7.0 + t2 / 9.0)))
        k_small = 2.0 * series / np.where(small, w, 1.0)
    k = np.where(small, k_small, k_big)
    return k[..., None] * vec


def dcm_from_rotvec(rotvec: ArrayLike) -> FloatArray:
    """DCM of a rotation vector, ``expm(skew(rotvec))``.

    Computed through :func:`quat_from_rotvec`, so it is accurate to machine precision for tiny
    angles.

    Parameters
    ----------
    rotvec : array_like, shape (3,) or (..., 3)
        Rotation vector(s), rad.

    Returns
    -------
    ndarray, shape (3, 3) or (..., 3, 3)
    """
    v = _vec(rotvec, "rotvec", 3)
    return dcm_from_quat(quat_from_rotvec(v))


def rotvec_from_dcm(C: ArrayLike) -> FloatArray:
    """Rotation vector of a DCM (the matrix logarithm, angle in [0, pi]).

    Parameters
    ----------
    C : array_like, shape (3, 3) or (..., 3, 3)
        Orthonormal DCM(s).

    Returns
    -------
    ndarray, shape (3,) or (..., 3)
        ``phi`` with ``dcm_from_rotvec(phi) == C``, ``|phi| <= pi``, rad.
    """
    a = _mat(C, "C")
    return rotvec_from_quat(quat_from_dcm(a))


def dcm_orthonormality_error(C: ArrayLike) -> Any:
    """Largest absolute element of ``C @ C.T - I``, per matrix.

    Parameters
    ----------
    C : array_like, shape (3, 3) or (..., 3, 3)
        Matrix or matrices.

    Returns
    -------
    float or ndarray, shape (...)
        ``max |C C^T - I|`` (dimensionless); a ``float`` for a single matrix.
    """
    a = _mat(C, "C")
    err = np.abs(a @ np.swapaxes(a, -1, -2) - np.eye(3))
    out = np.max(err, axis=(-2, -1))
    if out.ndim == 0:
        return float(out)
    return out
