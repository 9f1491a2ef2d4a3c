"""Pole-safe horizontal position errors of the nonlinear simulator.

Latitude and longitude errors are ill-conditioned near a pole: within a position error of the pole
the navigator and the truth can sit on meridians 180 deg apart, so ``lon_nav - lon_true`` jumps by
up to pi while the real separation is metres. The pole-safe form used here (and by the linear
model's ``north`` / ``east`` outputs, which come from the wander-frame position-angle error and
contain no ``1 / cos(lat)``) is the ground-distance error vector: the navigator's position minus
the truth's in ECEF, projected on the truth's local north and east axes (m). To first order it
equals ``((R_N + h) dlat, (R_E + h) cos(lat) dlon)``. Its length is continuous everywhere; its
north / east components change sign at a pole crossing because the geographic axes themselves
turn by 180 deg there. The components on the wander-azimuth axes ``x_c, y_c`` (truth wander angle
``alpha``, which gains pi at the same instant) are continuous through the pole:
:func:`wander_frame_error`.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from linerr.earth import EarthModel
from linerr.frames import C_e_n

__all__ = ["ground_position_error", "ground_position_error_from_ecef", "wander_frame_error"]

FloatArray = NDArray[np.float64]


def ground_position_error(
    earth: EarthModel,
    nav_lat: FloatArray,
    nav_lon: FloatArray,
    nav_alt: FloatArray,
    true_lat: FloatArray,
    true_lon: FloatArray,
    true_alt: FloatArray,
) -> tuple[FloatArray, FloatArray]:
    """North and east ground-distance position errors (navigator minus truth), pole-safe.

    Parameters
    ----------
    earth : EarthModel
        Earth model of both positions.
    nav_lat, nav_lon, nav_alt : ndarray, shape (n,)
        Navigator latitude (rad), longitude (rad) and altitude (m).
    true_lat, true_lon, true_alt : ndarray, shape (n,)
        Truth latitude (rad, in [-pi/2, pi/2]), longitude (rad) and altitude (m).

    Returns
    -------
    north, east : ndarray, shape (n,)
        ``C_n_e(true) (r_nav - r_true)`` components along the truth's north and east axes, m.
    """
    r_true = np.asarray(earth.geodetic_to_ecef(true_lat, true_lon, true_alt), dtype=float)
    C_true = np.asarray(C_e_n(true_lat, true_lon), dtype=float)
    return ground_position_error_from_ecef(earth, nav_lat, nav_lon, nav_alt, r_true, C_true)


def ground_position_error_from_ecef(
    earth: EarthModel,
    nav_lat: FloatArray,
    nav_lon: FloatArray,
    nav_alt: FloatArray,
    true_ecef: FloatArray,
    true_C_e_n: FloatArray,
) -> tuple[FloatArray, FloatArray]:
    """:func:`ground_position_error` with the truth's ECEF position and NED axes given.

    For many runs along one truth (:class:`linerr.nav.truth.TruthSamples`).

    Parameters
    ----------
    earth : EarthModel
    nav_lat, nav_lon, nav_alt : ndarray, shape (n,)
        Navigator latitude (rad), longitude (rad) and altitude (m).
    true_ecef : ndarray, shape (n, 3)
        Truth ECEF position, m.
    true_C_e_n : ndarray, shape (n, 3, 3)
        Truth NED-to-ECEF direction-cosine matrices.

    Returns
    -------
    north, east : ndarray, shape (n,)
        As :func:`ground_position_error`, m.
    """
    r_nav = np.asarray(earth.geodetic_to_ecef(nav_lat, nav_lon, nav_alt), dtype=float)
    d_n = np.einsum("nji,nj->ni", true_C_e_n, r_nav - true_ecef)
    return np.asarray(d_n[:, 0]), np.asarray(d_n[:, 1])


def wander_frame_error(
    north: FloatArray, east: FloatArray, alpha: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """Horizontal error components on the wander-azimuth axes (continuous at a pole).

    Parameters
    ----------
    north, east : ndarray, shape (n,)
        Ground-distance errors along the truth's north and east axes, m.
    alpha : ndarray, shape (n,)
        Truth wander angle, rad (azimuth of ``x_c`` from north toward east).

    Returns
    -------
    x, y : ndarray, shape (n,)
        ``x = cos(alpha) N + sin(alpha) E``, ``y = -sin(alpha) N + cos(alpha) E``, m.
    """
    ca, sa = np.cos(alpha), np.sin(alpha)
    return np.asarray(ca * north + sa * east), np.asarray(-sa * north + ca * east)
