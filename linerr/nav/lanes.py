"""Several runs through the navigator at once: its lanes.

The thesis algorithm's high-speed loop is a chain of dependent products per sample; one run
leaves most of the core's vector units idle. The navigation kernel
(:func:`linerr.nav.mechanization.run_navigation`) therefore takes ``R`` runs that share the
trajectory's sampling, the algorithm, the earth model and the vertical channel, and computes
:data:`NAV_LANES` of them in the same vector instructions; every run's numbers are the ones it
gets alone (the same operations in the same order).

A :class:`LaneBlock` holds the increments of up to :data:`NAV_LANES` runs as one
``(R, N, 3)`` array: the sensor models write each run's outputs straight into its row
(:func:`linerr.sensors.corrupt_increments` ``out=``), so the runs navigate together without a
copy, and the block is reused batch after batch (fresh memory costs its page faults).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from linerr._native import kernel

__all__ = [
    "LANE_BLOCK_MAX_BYTES",
    "NAV_LANES",
    "LaneBlock",
    "NavigatorInputs",
    "NavigatorStates",
    "navigate",
]

FloatArray = NDArray[np.float64]

NAV_LANES = 16
"""Runs the navigation kernel computes in one vector pass (with AVX2, as here: 4 doubles a vector,
4 vectors interleaved; the compiler leaves fewer lanes scalar)."""

LANE_BLOCK_MAX_BYTES = 256 * 2**20
"""Largest lane block (bytes): runs of more samples than fit 16 to a block of this size
(about 111 min at 50 Hz) navigate one at a time, as before the lanes, so that a long mission's
Monte Carlo does not hold 16 runs' increments per process (1.1 GB at 8 h)."""

_PAD_FROM = 10
"""A short batch of at least this many runs navigates as a full one (the unused lanes compute
and are dropped): 16 lanes cost about as much as 10 runs one at a time."""


@dataclass(frozen=True)
class NavigatorStates:
    """The navigator's state at the output epochs of one run.

    Attributes
    ----------
    q_cb : ndarray, shape (n, 4)
        Body-to-computational-frame quaternion.
    v_c : ndarray, shape (n, 3)
        Velocity in the computational (wander-azimuth) frame, m/s.
    C_e_c : ndarray, shape (n, 3, 3)
        Position direction-cosine matrix.
    alt : ndarray, shape (n,)
        Altitude, m.
    """

    q_cb: FloatArray
    v_c: FloatArray
    C_e_c: FloatArray
    alt: FloatArray


@dataclass(frozen=True)
class NavigatorInputs:
    """What the navigator needs of one run.

    Attributes
    ----------
    dtheta, dv : ndarray, shape (N, 3)
        Measured gyro (rad) and accelerometer (m/s) increments, C-contiguous float64.
    q0 : ndarray (4,)
        Initial ``q_cb``.
    v0 : ndarray (3,)
        Initial velocity in c, m/s.
    C0 : ndarray (3, 3)
        Initial ``C_e_c``.
    alt0 : float
        Initial altitude, m.
    h_ref : ndarray (n_nav + 1,)
        Reference (baro) altitude at every navigation epoch, m.
    shared : tuple
        ``(dt, steps_per_nav, navs_per_output, algorithm code, packed earth, gains)``: the same
        for every run of a batch (checked).
    """

    dtheta: FloatArray
    dv: FloatArray
    q0: FloatArray
    v0: FloatArray
    C0: FloatArray
    alt0: float
    h_ref: FloatArray
    shared: tuple[float, int, int, int, FloatArray, FloatArray]


class LaneBlock:
    """The increments of up to :data:`NAV_LANES` runs, one row per run, reused batch by batch.

    Parameters
    ----------
    n_samples : int
        Sensor samples per run.

    Attributes
    ----------
    lanes : int
        Rows: :data:`NAV_LANES`, or 1 when 16 runs' increments would pass
        :data:`LANE_BLOCK_MAX_BYTES` (the runs then navigate one at a time).
    """

    def __init__(self, n_samples: int) -> None:
        per_run = 2 * 3 * 8 * int(n_samples)
        self.lanes = NAV_LANES if NAV_LANES * per_run <= LANE_BLOCK_MAX_BYTES else 1
        # zeros: a short batch's unused rows navigate too (their results are dropped), from
        # finite numbers
        self.dtheta = np.zeros((self.lanes, n_samples, 3))
        self.dv = np.zeros((self.lanes, n_samples, 3))

    @property
    def n_samples(self) -> int:
        """Sensor samples per run."""
        return int(self.dtheta.shape[1])

    def row(self, r: int) -> tuple[FloatArray, FloatArray]:
        """Row ``r``'s gyro and accelerometer increments (views to write a run's outputs into)."""
        return self.dtheta[r], self.dv[r]


def _in_row(run: NavigatorInputs, block: LaneBlock, r: int) -> bool:
    """Whether a run's increments are row ``r`` of the block (written there, not copied)."""
    return (
        run.dtheta.ctypes.data == block.dtheta[r].ctypes.data
        and run.dv.ctypes.data == block.dv[r].ctypes.data
    )


def _same_shared(a: tuple, b: tuple) -> bool:
    return all(
        np.array_equal(x, y) if isinstance(x, np.ndarray) else x == y
        for x, y in zip(a, b, strict=True)
    )


def _run_kernel(
    dtheta: FloatArray, dv: FloatArray, runs: Sequence[NavigatorInputs], lanes: int
) -> list[NavigatorStates]:
    """Navigate ``lanes`` rows of ``dtheta``, ``dv``; the first ``len(runs)`` are the runs (the
    rest, if any, start from the first run's state and are dropped)."""
    padded = [*runs, *([runs[0]] * (lanes - len(runs)))]
    dt, spn, npo, code, ep, gains = runs[0].shared
    q, v, C, h = kernel("run_navigation")(
        dtheta,
        dv,
        dt,
        spn,
        npo,
        code,
        np.stack([r.q0 for r in padded]),
        np.stack([r.v0 for r in padded]),
        np.stack([r.C0 for r in padded]),
        np.array([r.alt0 for r in padded], dtype=np.float64),
        ep,
        gains,
        np.stack([r.h_ref for r in padded]),
    )
    return [NavigatorStates(q[i], v[i], C[i], h[i]) for i in range(len(runs))]


def navigate(
    runs: Sequence[NavigatorInputs], block: LaneBlock | None = None
) -> list[NavigatorStates]:
    """Navigate runs, :data:`NAV_LANES` at a time where they fill the lanes.

    Parameters
    ----------
    runs : sequence of NavigatorInputs
        Runs that share their ``shared`` settings; at most :data:`NAV_LANES` when ``block`` is
        given.
    block : LaneBlock, optional
        The block whose rows hold the runs' increments, in order (run ``r`` in row ``r``):
        they navigate as they are, without a copy. Otherwise each run navigates alone (one
        lane, the increments as given).

    Returns
    -------
    list of NavigatorStates
        One per run, in order; each the same bit for bit as the run navigated alone.

    Raises
    ------
    ValueError
        Runs with different shared settings, more runs than lanes, or a run that is not in its
        row of ``block``.
    """
    if not runs:
        return []
    for run in runs[1:]:
        if not _same_shared(run.shared, runs[0].shared):
            raise ValueError("navigate: the runs of a batch must share dt, rates, algorithm, earth")
    if block is None or len(runs) < _PAD_FROM or block.lanes < NAV_LANES:
        out = []
        for r, run in enumerate(runs):
            if block is not None and _in_row(run, block, r):
                dth, dv = block.dtheta[r : r + 1], block.dv[r : r + 1]
            else:
                dth, dv = run.dtheta[None], run.dv[None]
            out.extend(_run_kernel(dth, dv, [run], 1))
        return out
    if len(runs) > block.lanes:
        raise ValueError(f"navigate: {len(runs)} runs for a block of {block.lanes} lanes")
    for r, run in enumerate(runs):
        if not _in_row(run, block, r):
            raise ValueError(f"navigate: run {r}'s increments are not row {r} of the block")
    return _run_kernel(block.dtheta, block.dv, runs, NAV_LANES)
