"""The truth a nonlinear run is compared with, sampled once at the navigator's epochs.

Every run along one trajectory with one set of rates compares its navigator with the same truth
samples: the true altitude at the low-speed epochs (the reference of the baro-damped vertical
channel) and the true position, velocity and attitude at the output epochs, with the truth's ECEF
position and local-level axes that the pole-safe position error needs
(:mod:`linerr.nav.polesafe`). :func:`truth_samples` takes them once; a Monte Carlo passes them to
every run (:func:`linerr.nav.simulate`'s ``truth``) instead of re-indexing the 50 Hz arrays and
recomputing the truth's ECEF position and frames run after run.
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from linerr.earth import EarthModel
from linerr.errors import LinerrError
from linerr.frames import C_e_n
from linerr.profile.trajectory import Trajectory, TrajectoryLike

__all__ = ["TruthSamples", "cached_truth_samples", "truth_samples"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class TruthSamples:
    """Truth of one trajectory at the navigator's epochs (SI; made by :func:`truth_samples`).

    The arrays are read-only: one set of samples serves many runs.

    Attributes
    ----------
    n_samples : int
        Sensor intervals of the trajectory these samples were taken from.
    steps_per_nav, navs_per_output : int
        Sensor intervals per navigation cycle and navigation cycles per output.
    alt_nav : ndarray, shape (n_nav + 1,)
        True altitude at every navigation epoch, m.
    index : ndarray of int, shape (n_out + 1,)
        Sample index of every output epoch.
    lat, lon, alt : ndarray, shape (n_out + 1,)
        True latitude, longitude (rad) and altitude (m) at the output epochs.
    vel_n : ndarray, shape (n_out + 1, 3)
        True NED velocity, m/s.
    euler : ndarray, shape (n_out + 1, 3)
        True roll, pitch, yaw, rad.
    quat_nb : ndarray, shape (n_out + 1, 4)
        True body-to-NED quaternion.
    r_ecef : ndarray, shape (n_out + 1, 3)
        True ECEF position, m.
    C_e_n : ndarray, shape (n_out + 1, 3, 3)
        True NED-to-ECEF direction-cosine matrices.
    """

    n_samples: int
    steps_per_nav: int
    navs_per_output: int
    alt_nav: FloatArray
    index: NDArray[np.int64]
    lat: FloatArray
    lon: FloatArray
    alt: FloatArray
    vel_n: FloatArray
    euler: FloatArray
    quat_nb: FloatArray
    r_ecef: FloatArray
    C_e_n: FloatArray

    def check_matches(self, n_samples: int, steps_per_nav: int, navs_per_output: int) -> None:
        """Raise unless these samples belong to a run of this length and these rates.

        Raises
        ------
        LinerrError
            The samples were taken for another trajectory length or other rates.
        """
        mine = (self.n_samples, self.steps_per_nav, self.navs_per_output)
        wanted = (n_samples, steps_per_nav, navs_per_output)
        if mine != wanted:
            raise LinerrError(
                f"truth = samples of {mine[0]} sensor intervals at {mine[1]} intervals per "
                f"navigation cycle and {mine[2]} cycles per output; this run has {wanted[0]}, "
                f"{wanted[1]} and {wanted[2]} (take them with truth_samples of this trajectory "
                f"and these rates)"
            )


def truth_samples(
    trajectory: TrajectoryLike, steps_per_nav: int, navs_per_output: int
) -> TruthSamples:
    """Sample a trajectory's truth at the navigator's epochs.

    Parameters
    ----------
    trajectory : TrajectoryLike
        The trajectory the runs fly (its ``earth``, truth arrays and increments).
    steps_per_nav : int
        Sensor intervals per navigation (low-speed) cycle (:func:`linerr.nav.loop_steps`).
    navs_per_output : int
        Navigation cycles per output instant.

    Returns
    -------
    TruthSamples

    Raises
    ------
    LinerrError
        Non-positive step counts, or a trajectory shorter than one output interval.
    """
    if steps_per_nav < 1 or navs_per_output < 1:
        raise LinerrError(
            f"steps_per_nav = {steps_per_nav!r}, navs_per_output = {navs_per_output!r}; "
            f"both must be whole numbers >= 1"
        )
    n = int(np.shape(trajectory.delta_theta)[0])
    n_nav = n // steps_per_nav
    if n_nav < navs_per_output:
        raise LinerrError(
            f"trajectory of {n} samples is shorter than one output interval "
            f"({steps_per_nav * navs_per_output} samples)"
        )
    n_out = n_nav // navs_per_output
    alt_all = np.asarray(trajectory.alt, dtype=float)
    index = np.arange(n_out + 1) * (steps_per_nav * navs_per_output)
    lat = np.asarray(trajectory.lat, dtype=float)[index]
    lon = np.asarray(trajectory.lon, dtype=float)[index]
    alt = alt_all[index]
    earth: EarthModel = trajectory.earth
    samples = TruthSamples(
        n_samples=n,
        steps_per_nav=int(steps_per_nav),
        navs_per_output=int(navs_per_output),
        alt_nav=alt_all[np.arange(n_nav + 1) * steps_per_nav],
        index=index,
        lat=lat,
        lon=lon,
        alt=alt,
        vel_n=np.asarray(trajectory.vel_n, dtype=float)[index],
        euler=np.asarray(trajectory.euler, dtype=float)[index],
        quat_nb=np.asarray(trajectory.quat_nb, dtype=float)[index],
        r_ecef=np.asarray(earth.geodetic_to_ecef(lat, lon, alt), dtype=float),
        C_e_n=np.asarray(C_e_n(lat, lon), dtype=float),
    )
    for name in _ARRAYS:  # shared by every run (and cached): nobody may write into them
        getattr(samples, name).flags.writeable = False
    return samples


_ARRAYS = ("alt_nav", "index", "lat", "lon", "alt", "vel_n", "euler", "quat_nb", "r_ecef", "C_e_n")


_CACHE: weakref.WeakKeyDictionary[object, dict[tuple[int, int], TruthSamples]] = (
    weakref.WeakKeyDictionary()
)


def cached_truth_samples(
    trajectory: TrajectoryLike, steps_per_nav: int, navs_per_output: int
) -> TruthSamples:
    """:func:`truth_samples`, kept for as long as the trajectory object lives.

    Only for an immutable trajectory (:class:`linerr.profile.Trajectory`: frozen, read-only
    arrays, hashed by identity), whose truth cannot change under the cache; any other
    trajectory-like object is sampled afresh on every call.

    Parameters
    ----------
    trajectory : TrajectoryLike
    steps_per_nav, navs_per_output : int
        As :func:`truth_samples`.

    Returns
    -------
    TruthSamples
    """
    if type(trajectory) is not Trajectory:
        return truth_samples(trajectory, steps_per_nav, navs_per_output)
    per_rates = _CACHE.setdefault(trajectory, {})
    key = (int(steps_per_nav), int(navs_per_output))
    if key not in per_rates:
        per_rates[key] = truth_samples(trajectory, steps_per_nav, navs_per_output)
    return per_rates[key]
