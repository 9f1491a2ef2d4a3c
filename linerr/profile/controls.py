"""Smooth control histories of a flight profile.

A profile is flown by four control channels, each an explicit function of time:

``V``      true airspeed (= ground speed, no wind), m/s
``gamma``  flight-path angle, rad (positive up)
``psi``    heading of the earth-relative velocity (track azimuth), rad from north toward east
``snap``   extra roll angle of the snap rolls, rad (0 outside snap rolls, multiples of 2 pi after)

Each channel is piecewise: on every piece its *rate* (``dV/dt``, ``dgamma/dt``, ``dpsi/dt``,
``dsnap/dt``) is either constant or a quintic smoothstep blend ``r0 + (r1 - r0) S(s)``,
``S(s) = 10 s^3 - 15 s^4 + 6 s^5``, ``s = (t - t0) / T``. ``S'`` and ``S''`` vanish at both ends, so
every rate is C2 and every channel C3: attitude rates, their derivatives and the accelerations are
continuous and the jerk bounded. Value and derivatives are closed-form polynomials, so the truth
built on them (``trajectory.py``) is analytic between breakpoints.

The bank angle is not a channel: it is the coordination bank that puts the flat-earth specific
force in the body x-z plane (zero angle of attack and sideslip)::

    tan(mu) = V cos(gamma) psi' / (V gamma' + g_ref cos(gamma))

with ``g_ref`` the gravity magnitude at the start point. In steady turns this is the classical
``psi' = g_ref tan(mu) / V``. The normal load factor is ``n = hypot(V cos(gamma) psi',
V gamma' + g_ref cos(gamma)) / g_ref``.

:func:`build_controls` turns the segment specs into channels, solving the few root finds (exact
altitude at the end of a climb, peak load factor of a pull-up) at build time.
"""

from __future__ import annotations

import bisect
import functools
import math
from collections import OrderedDict
from dataclasses import dataclass, field, replace
from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from linerr.profile.atmosphere import speed_from_mach
from linerr.profile.brent import find_root, maximize_bounded
from linerr.profile.segments import (
    DEFAULTS,
    LOAD_FACTOR_LIMIT,
    ProfileSpec,
    SegmentSpec,
)

__all__ = [
    "Channel",
    "ControlState",
    "Controls",
    "SegmentSpan",
    "build_controls",
    "coordination",
]

FloatArray = npt.NDArray[np.float64]
_TWO_PI = 2.0 * math.pi
_MIN_NORMAL_G = 0.05  # the normal load factor must stay above this while turning
_LATERAL_TOL = 1e-9  # lateral load (g) below which the flight counts as wings level (1)
_GL_X, _GL_W = np.polynomial.legendre.leggauss(10)
_GL4_X, _GL4_W = np.polynomial.legendre.leggauss(4)
_SORTED_MIN = 4096  # times from which Channel._piece counts an increasing array per piece


@dataclass(frozen=True)
class SegmentSpan:
    """Where a segment sits on the time axis.

    Attributes
    ----------
    index : int
        Segment index in the profile (0-based); -1 for the synthetic extension segment.
    kind : str
        Segment type.
    label : str
        Segment label.
    t_start, t_end : float
        Start and end time, s.
    """

    index: int
    kind: str
    label: str
    t_start: float
    t_end: float


def _S(s: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray]:
    """Smoothstep integral, value and first three derivatives with respect to s."""
    s2 = s * s
    s3 = s2 * s
    integ = s2 * s2 * (2.5 - 3.0 * s + s2)
    val = s3 * (10.0 - 15.0 * s + 6.0 * s2)
    d1 = 30.0 * s2 * (1.0 - s) ** 2
    d2 = 60.0 * s * (1.0 - 3.0 * s + 2.0 * s2)
    d3 = 60.0 - 360.0 * s + 360.0 * s2
    return integ, val, d1, d2, d3


@dataclass(frozen=True)
class Channel:
    """A piecewise control channel (see the module docstring).

    Attributes
    ----------
    t0, T : ndarray, shape (M,)
        Piece start times and lengths, s (contiguous, sorted).
    x0, r0, dr : ndarray, shape (M,)
        Value and rate at the piece start, and the rate change over the piece.
    """

    t0: FloatArray
    T: FloatArray
    x0: FloatArray
    r0: FloatArray
    dr: FloatArray

    @classmethod
    def from_pieces(cls, pieces: list[tuple[float, float, float, float, float]]) -> Channel:
        """Build from ``(t0, T, x0, r0, r1)`` tuples."""
        arr = np.array(pieces, dtype=float).reshape(-1, 5)
        cols = [arr[:, 0], arr[:, 1], arr[:, 2], arr[:, 3], arr[:, 4] - arr[:, 3]]
        for col in cols:  # built controls are shared (build_controls remembers them)
            col.flags.writeable = False
        return cls(t0=cols[0], T=cols[1], x0=cols[2], r0=cols[3], dr=cols[4])

    @property
    def breaks(self) -> FloatArray:
        """Piece boundaries, s, shape (M+1,)."""
        return np.append(self.t0, self.t0[-1] + self.T[-1])

    def evaluate(self, t: npt.ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """Value and first three time derivatives at ``t`` (held constant-rate past the ends).

        Parameters
        ----------
        t : array_like
            Times, s.

        Returns
        -------
        x, x1, x2, x3 : ndarray
            Shaped like ``t``.
        """
        tt = np.asarray(t, dtype=float)
        idx = self._piece(tt)
        tau = tt - self.t0[idx]
        r0 = self.r0[idx]
        x = self.x0[idx] + r0 * tau
        x1 = r0.copy()
        x2 = np.zeros_like(tau)
        x3 = np.zeros_like(tau)
        dr = self.dr[idx]
        m = dr != 0.0  # only blend pieces need the polynomial (most points sit on holds)
        if np.any(m):
            d = dr[m]
            T = self.T[idx[m]]
            tm = tau[m]
            s = tm / T
            integ, val, d1, d2, _ = _S(np.clip(s, 0.0, 1.0))
            inside = (s > 0.0) & (s < 1.0)
            # past the end of the last piece (s > 1) the channel continues at the final rate
            x[m] += d * T * integ + np.where(s > 1.0, d * (tm - T), 0.0)
            x1[m] += d * val
            x2[m] = np.where(inside, d * d1 / T, 0.0)
            x3[m] = np.where(inside, d * d2 / (T * T), 0.0)
        return x, x1, x2, x3

    def value_rate(self, t: npt.ArrayLike) -> tuple[FloatArray, FloatArray]:
        """Value and first derivative at ``t``: :meth:`evaluate`'s first two outputs, the same
        floats, without the higher derivatives (the control builder's checks need no more)."""
        tt = np.asarray(t, dtype=float)
        idx = self._piece(tt)
        tau = tt - self.t0[idx]
        x1 = self.r0[idx]  # a new array: the rate, plus the blends' change below
        x = self.x0[idx] + x1 * tau
        m = self._blends[idx]
        if np.any(m):
            im = idx[m]
            d = self.dr[im]
            T = self.T[im]
            tm = tau[m]
            s = tm / T
            sc = np.clip(s, 0.0, 1.0)
            s2 = sc * sc
            x[m] += d * T * (s2 * s2 * (2.5 - 3.0 * sc + s2)) + np.where(s > 1.0, d * (tm - T), 0.0)
            x1[m] += d * (s2 * sc * (10.0 - 15.0 * sc + 6.0 * s2))
        return x, x1

    def at(self, t: float) -> tuple[float, float]:
        """Value and first derivative at one time, in Python floats (the same operations as
        :meth:`evaluate`: for the single-point searches of the control builder)."""
        t0 = self._starts
        i = min(max(bisect.bisect_right(t0, t) - 1, 0), len(t0) - 1)
        tau = t - t0[i]
        r0 = float(self.r0[i])
        x = float(self.x0[i]) + r0 * tau
        x1 = r0
        d = float(self.dr[i])
        if d != 0.0:
            T = float(self.T[i])
            s = tau / T
            sc = min(max(s, 0.0), 1.0)
            s2 = sc * sc
            x += d * T * (s2 * s2 * (2.5 - 3.0 * sc + s2)) + (d * (tau - T) if s > 1.0 else 0.0)
            x1 += d * (s2 * sc * (10.0 - 15.0 * sc + 6.0 * s2))
        return x, x1

    @functools.cached_property
    def _starts(self) -> list[float]:
        return [float(v) for v in self.t0]

    @functools.cached_property
    def _blends(self) -> npt.NDArray[np.bool_]:
        """Which pieces blend the rate (``dr != 0``)."""
        return self.dr != 0.0

    def _piece(self, tt: FloatArray) -> npt.NDArray[np.intp]:
        """:meth:`evaluate`'s piece of every time: the last piece starting at or before it, the
        first for times before the first piece.

        Many times in increasing order (the control checks' grids, the position nodes) are
        counted per piece instead of searched one by one: the same indices, a tenth of the
        time."""
        if tt.size >= _SORTED_MIN:
            flat = tt.reshape(-1)
            if np.all(flat[1:] >= flat[:-1]):  # increasing (and no NaN)
                ends = np.searchsorted(flat, self.t0[1:], side="left")  # points before each
                counts = np.diff(ends, prepend=0, append=flat.size)
                return np.repeat(np.arange(len(self.t0)), counts).reshape(tt.shape)
        idx = np.searchsorted(self.t0, tt, side="right") - 1  # at most M - 1 already
        return np.maximum(idx, 0)


class _ChannelBuilder:
    """Appends rate pieces to a channel; its cursor is (t, x, r)."""

    def __init__(self, t: float, x: float, r: float = 0.0) -> None:
        self.pieces: list[tuple[float, float, float, float, float]] = []
        self.t, self.x, self.r = t, x, r

    def copy(self) -> _ChannelBuilder:
        out = _ChannelBuilder(self.t, self.x, self.r)
        out.pieces = list(self.pieces)
        return out

    def blend(self, T: float, r1: float) -> float:
        if T <= 0.0:
            return 0.0
        self.pieces.append((self.t, T, self.x, self.r, r1))
        self.x += 0.5 * T * (self.r + r1)
        self.t += T
        self.r = r1
        return T

    def hold(self, T: float) -> float:
        if T <= 1e-12:
            return 0.0
        self.pieces.append((self.t, T, self.x, self.r, self.r))
        self.x += T * self.r
        self.t += T
        return T

    def hold_until(self, t_end: float) -> None:
        self.hold(t_end - self.t)

    def pulse(self, delta: float, rate_max: float, ramp: float) -> float:
        """Change the value by ``delta`` with a rate pulse 0 -> +-rate_max -> 0 (rate starts at 0).

        Returns the pulse length, s. Short changes use a lower peak and no plateau.
        """
        if abs(delta) < 1e-15:
            return 0.0
        if abs(delta) <= rate_max * ramp:
            q, plateau = delta / ramp, 0.0
        else:
            q, plateau = math.copysign(rate_max, delta), abs(delta) / rate_max - ramp
        # area of the pulse: q (ramp + plateau) = delta exactly
        return self.blend(ramp, q) + self.hold(plateau) + self.blend(ramp, 0.0)

    def trapezoid(self, delta: float, total: float, ramp: float) -> None:
        """Change the value by ``delta`` over exactly ``total`` s (rate 0 at both ends)."""
        if abs(delta) < 1e-15 or total <= 0.0:
            self.hold(total)
            return
        ramp = min(ramp, 0.5 * total)
        q = delta / (total - ramp)
        self.blend(ramp, q)
        self.hold(total - 2.0 * ramp)
        self.blend(ramp, 0.0)


class ControlState(NamedTuple):
    """Controls and derived attitude quantities at a set of times (arrays shaped like t).

    Attributes
    ----------
    V, V_d
        Speed (m/s) and its rate (m/s^2).
    gamma, gamma_d, gamma_dd
        Flight-path angle (rad) and its rates.
    psi, psi_d, psi_dd
        Velocity heading (rad, not wrapped) and its rates.
    snap, snap_d
        Snap-roll angle (rad) and rate (rad/s).
    bank, bank_d
        Coordination bank (rad) and rate (rad/s).
    roll, roll_d
        Euler roll = bank + snap (rad, not wrapped) and its rate (rad/s).
    load_factor
        Normal load factor ``hypot(N, D) / g_ref``.
    normal
        ``(V gamma' + g_ref cos(gamma)) / g_ref``, the in-plane part (must stay > 0).
    """

    V: FloatArray
    V_d: FloatArray
    gamma: FloatArray
    gamma_d: FloatArray
    gamma_dd: FloatArray
    psi: FloatArray
    psi_d: FloatArray
    psi_dd: FloatArray
    snap: FloatArray
    snap_d: FloatArray
    bank: FloatArray
    bank_d: FloatArray
    roll: FloatArray
    roll_d: FloatArray
    load_factor: FloatArray
    normal: FloatArray


def coordination(
    V: FloatArray,
    V_d: FloatArray,
    gamma: FloatArray,
    gamma_d: FloatArray,
    gamma_dd: FloatArray,
    psi_d: FloatArray,
    psi_dd: FloatArray,
    g_ref: float,
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """Coordination bank, its rate, the load factor and the in-plane normal load factor.

    Parameters
    ----------
    V, V_d : ndarray
        Speed (m/s) and acceleration (m/s^2).
    gamma, gamma_d, gamma_dd : ndarray
        Flight-path angle (rad) and its first two rates.
    psi_d, psi_dd : ndarray
        Heading rate (rad/s) and its rate (rad/s^2).
    g_ref : float
        Gravity magnitude used by the coordination, m/s^2.

    Returns
    -------
    bank, bank_d, load_factor, normal : ndarray
        ``atan2(N, D)`` (rad), its time derivative (rad/s), ``hypot(N, D)/g_ref`` and
        ``D/g_ref`` with ``N = V cos(gamma) psi'``, ``D = V gamma' + g_ref cos(gamma)``.
    """
    cg, sg = np.cos(gamma), np.sin(gamma)
    N = V * cg * psi_d
    D = V * gamma_d + g_ref * cg
    N_d = V_d * cg * psi_d - V * sg * gamma_d * psi_d + V * cg * psi_dd
    D_d = V_d * gamma_d + V * gamma_dd - g_ref * sg * gamma_d
    r2 = N * N + D * D
    # signed coordination: with a negative in-plane load (a wings-level push to negative g, or
    # D = 0 in a vertical climb) the bank stays 0 and the load is negative, the aircraft does not
    # roll inverted; the profile checks forbid D < 0.05 g while turning (N != 0)
    s = np.where(D < 0.0, -1.0, 1.0)
    bank = np.arctan2(s * N, s * D)
    tiny = (1e-12 * g_ref) ** 2
    with np.errstate(divide="ignore", invalid="ignore"):
        bank_d = np.where(r2 > tiny, (N_d * D - N * D_d) / np.where(r2 > tiny, r2, 1.0), 0.0)
    return bank, bank_d, np.sqrt(r2) / g_ref, D / g_ref


@dataclass(frozen=True)
class Controls:
    """The built control channels of a profile.

    Attributes
    ----------
    V, gamma, psi, snap : Channel
        The four channels.
    g_ref : float
        Gravity magnitude of the coordination and load-factor definitions, m/s^2.
    t_end : float
        End of the profile, s.
    spans : tuple of SegmentSpan
        Segment time spans.
    start_alt : float
        Altitude at t = 0, m.
    """

    V: Channel
    gamma: Channel
    psi: Channel
    snap: Channel
    g_ref: float
    t_end: float
    spans: tuple[SegmentSpan, ...]
    start_alt: float
    _breaks: FloatArray = field(repr=False, default_factory=lambda: np.zeros(0))

    def path_breaks(self) -> FloatArray:
        """Breakpoints of the channels that move the aircraft (V, gamma, psi) in [0, t_end], s."""
        b = np.concatenate([self.V.breaks, self.gamma.breaks, self.psi.breaks, [0.0, self.t_end]])
        return _unique_sorted(b[(b >= 0.0) & (b <= self.t_end)])

    def all_breaks(self) -> FloatArray:
        """Breakpoints of every channel in [0, t_end], s (where the truth is only C2)."""
        b = np.concatenate([self.path_breaks(), self.snap.breaks])
        return _unique_sorted(b[(b >= 0.0) & (b <= self.t_end)])

    def evaluate(self, t: npt.ArrayLike) -> ControlState:
        """Evaluate every control and the coordination bank.

        Parameters
        ----------
        t : array_like
            Times, s.

        Returns
        -------
        ControlState
            Controls, their rates and the derived attitude quantities, arrays shaped like ``t``.
        """
        V, V_d, _, _ = self.V.evaluate(t)
        gamma, gamma_d, gamma_dd, _ = self.gamma.evaluate(t)
        psi, psi_d, psi_dd, _ = self.psi.evaluate(t)
        snap, snap_d, _, _ = self.snap.evaluate(t)
        bank, bank_d, n, normal = coordination(
            V, V_d, gamma, gamma_d, gamma_dd, psi_d, psi_dd, self.g_ref
        )
        return ControlState(
            V=V,
            V_d=V_d,
            gamma=gamma,
            gamma_d=gamma_d,
            gamma_dd=gamma_dd,
            psi=psi,
            psi_d=psi_d,
            psi_dd=psi_dd,
            snap=snap,
            snap_d=snap_d,
            bank=bank,
            bank_d=bank_d,
            roll=bank + snap,
            roll_d=bank_d + snap_d,
            load_factor=n,
            normal=normal,
        )

    def loads(self, t: npt.ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Load factor, in-plane normal load factor and lateral acceleration at ``t``.

        :meth:`evaluate`'s ``load_factor`` and ``normal`` (the same floats) and
        ``V cos(gamma) psi'`` (m/s^2), from the speed, flight-path and heading channels alone.
        """
        V, _ = self.V.value_rate(t)
        gamma, gamma_d = self.gamma.value_rate(t)
        _, psi_d = self.psi.value_rate(t)
        cg = np.cos(gamma)
        N = V * cg * psi_d
        D = V * gamma_d + self.g_ref * cg
        return np.sqrt(N * N + D * D) / self.g_ref, D / self.g_ref, N

    def load_factor_at(self, t: float) -> float:
        """:meth:`evaluate`'s ``load_factor`` at one time (Python floats)."""
        V, _ = self.V.at(t)
        gamma, gamma_d = self.gamma.at(t)
        _, psi_d = self.psi.at(t)
        cg = math.cos(gamma)
        N = V * cg * psi_d
        D = V * gamma_d + self.g_ref * cg
        return math.sqrt(N * N + D * D) / self.g_ref

    def truncated(self, t_end: float) -> Controls:
        """Return the same controls ending earlier, with the segment spans clipped.

        Parameters
        ----------
        t_end : float
            New end, s (at most the built end).

        Returns
        -------
        Controls
        """
        spans = tuple(
            replace(s, t_end=min(s.t_end, t_end)) for s in self.spans if s.t_start < t_end
        )
        return Controls(
            V=self.V,
            gamma=self.gamma,
            psi=self.psi,
            snap=self.snap,
            g_ref=self.g_ref,
            t_end=t_end,
            spans=spans,
            start_alt=self.start_alt,
        )


def _unique_sorted(b: FloatArray, tol: float = 1e-9) -> FloatArray:
    b = np.sort(b)
    keep = np.append(True, np.diff(b) > tol)
    return b[keep]


def altitude_gain(V: Channel, gamma: Channel, ta: float, tb: float) -> float:
    """Altitude gained between ``ta`` and ``tb``, ``integral of V sin(gamma)``, m.

    Gauss-Legendre (10 nodes) on every piece between breakpoints, pieces at most 4 s long.
    """
    if tb <= ta:
        return 0.0
    b = np.concatenate([V.breaks, gamma.breaks])
    b = _unique_sorted(np.concatenate([[ta, tb], b[(b > ta) & (b < tb)]]))
    edges = _subdivide(b, 4.0)
    a, c = edges[:-1], edges[1:]
    half = 0.5 * (c - a)
    tt = (0.5 * (a + c))[:, None] + half[:, None] * _GL_X[None, :]
    Vv = V.value_rate(tt)[0]
    gv = gamma.value_rate(tt)[0]
    return float(np.sum(half[:, None] * _GL_W[None, :] * Vv * np.sin(gv)))


def _subdivide(b: FloatArray, h_max: float) -> FloatArray:
    """Insert equally spaced points so that no interval exceeds ``h_max``."""
    lengths = np.diff(b)
    counts = np.maximum(1, np.ceil(lengths / h_max - 1e-12).astype(int))
    if np.all(counts == 1):
        return b
    owner = np.repeat(np.arange(len(lengths)), counts)
    first = np.cumsum(counts) - counts
    frac = (np.arange(counts.sum()) - first[owner]) / counts[owner]
    return np.append(b[:-1][owner] + frac * lengths[owner], b[-1])


class _Builder:
    """Builds the channels segment by segment."""

    def __init__(self, spec: ProfileSpec, g_ref: float) -> None:
        st = spec.start
        if st.speed is not None:
            V0 = st.speed
        else:
            V0 = float(speed_from_mach(st.mach if st.mach is not None else 0.0, st.alt))
        self.g = g_ref
        self.t = 0.0
        self.h = st.alt
        self.ch = {
            "V": _ChannelBuilder(0.0, V0),
            "gamma": _ChannelBuilder(0.0, 0.0),
            "psi": _ChannelBuilder(0.0, st.heading),
            "snap": _ChannelBuilder(0.0, 0.0),
        }
        self.spans: list[SegmentSpan] = []
        self._gains: dict[tuple[int, bytes], float] = {}

    # -- helpers ---------------------------------------------------------------------------
    @property
    def V(self) -> float:
        return self.ch["V"].x

    @property
    def gamma(self) -> float:
        return self.ch["gamma"].x

    @property
    def psi_d(self) -> float:
        return self.ch["psi"].r

    def finish(self, seg: SegmentSpec, chans: dict[str, _ChannelBuilder], t_end: float) -> None:
        for ch in chans.values():
            ch.hold_until(t_end)
        gain = self.gain(chans, self.t, t_end)
        self.spans.append(SegmentSpan(seg.index, seg.kind, seg.label, self.t, t_end))
        self.ch = chans
        self.t = t_end
        self.h += gain

    def copies(self) -> dict[str, _ChannelBuilder]:
        return {k: v.copy() for k, v in self.ch.items()}

    def q_max(self, seg: SegmentSpec, V: float, delta: float) -> float:
        """Peak flight-path rate of a transition by ``delta`` (pull: transition_g, push: push_g)."""
        key = "transition_g" if delta >= 0.0 else "push_g"
        # a stationary platform (V = 0, only level segments, delta = 0) has no transition
        return self.opt(seg, key) * self.g / max(V, 1e-3)

    def opt(self, seg: SegmentSpec, key: str, default_key: str | None = None) -> float:
        value = seg.get(key)
        return float(value) if value is not None else DEFAULTS[default_key or key]

    def turn_rate(self, bank: float, V: float) -> float:
        return self.g * math.tan(bank) / V

    def gain(self, chans: dict[str, _ChannelBuilder], ta: float, tb: float) -> float:
        """:func:`altitude_gain` of the speed and flight-path channels from ``ta`` to ``tb``.

        Remembered for the build, keyed by the exact bits of its inputs: a root find's last
        trial and the segment's finish integrate the same channels again.
        """
        V, gamma = _tail(chans["V"], ta), _tail(chans["gamma"], ta)
        key = (len(V), np.array([*V, *gamma, (ta, tb, 0.0, 0.0, 0.0)]).tobytes())
        out = self._gains.get(key)
        if out is None:
            out = altitude_gain(Channel.from_pieces(V), Channel.from_pieces(gamma), ta, tb)
            self._gains[key] = out
        return out

    # -- segments ----------------------------------------------------------------------------
    def level(self, seg: SegmentSpec) -> None:
        c = self.copies()
        if "until" in seg.values:
            dur = float(seg.values["until"]) - self.t
            key = "until"
        else:
            dur = float(seg.values["duration"])
            key = "duration"
        tg = c["gamma"].pulse(
            -self.gamma, self.q_max(seg, self.V, -self.gamma), self.opt(seg, "ramp")
        )
        tp = c["psi"].blend(self.opt(seg, "roll_time"), 0.0) if abs(self.psi_d) > 0 else 0.0
        need = max(tg, tp)
        if need > dur + 1e-9 or dur <= 0.0:
            raise seg.fail(
                key,
                f"the level flight ({dur:.6g} s from t = {self.t:.6g} s) is shorter than the "
                f"level-off / roll-out transition ({need:.3g} s) or not positive",
            )
        self.finish(seg, c, self.t + dur)

    def speed_change(self, seg: SegmentSpec) -> None:
        c = self.copies()
        V1 = self.target_speed(seg, self.h)
        if V1 is None or abs(V1 - self.V) < 1e-9:
            raise seg.fail(
                "to_speed" if "to_speed" in seg.values else "to_mach", "equals the current speed"
            )
        dur = c["V"].pulse(V1 - self.V, self.opt(seg, "accel"), self.opt(seg, "speed_ramp"))
        self.finish(seg, c, self.t + dur)

    def target_speed(self, seg: SegmentSpec, alt: float) -> float | None:
        if "to_speed" in seg.values:
            return float(seg.values["to_speed"])
        if "to_mach" in seg.values:
            return float(speed_from_mach(seg.values["to_mach"], alt))
        return None

    def snap_roll(self, seg: SegmentSpec) -> None:
        c = self.copies()
        rate = self.opt(seg, "peak_rate")
        ramp = self.opt(seg, "ramp", "snap_ramp")
        angle = float(seg.get("angle", _TWO_PI))  # type: ignore[arg-type]
        direction = float(seg.get("direction", 1.0))  # type: ignore[arg-type]
        plateau = angle / rate - ramp
        if plateau < 0.0:
            raise seg.fail(
                "peak_rate",
                f"{math.degrees(rate):g} deg/s with a {ramp:g} s ramp overshoots the "
                f"{math.degrees(angle):g} deg roll; lower peak_rate or ramp "
                f"(peak_rate <= {math.degrees(angle / ramp):.4g} deg/s)",
            )
        p = direction * rate
        dur = c["snap"].blend(ramp, p) + c["snap"].hold(plateau) + c["snap"].blend(ramp, 0.0)
        self.finish(seg, c, self.t + dur)

    def turn(self, seg: SegmentSpec) -> None:
        c = self.copies()
        direction = float(seg.get("direction", 1.0))  # type: ignore[arg-type]
        bank = float(seg.values["bank"])
        rt = direction * self.turn_rate(bank, self.V)
        r0 = self.psi_d
        T = self.opt(seg, "roll_time")
        total = _TWO_PI * float(seg.get("revolutions", 0.0))  # type: ignore[arg-type]
        total += float(seg.get("angle", 0.0))  # type: ignore[arg-type]
        if "to_heading" in seg.values:
            # heading at the end of the segment if it continued at the entry turn rate is not
            # needed: the entry heading is the cursor of the psi channel
            diff = direction * (float(seg.values["to_heading"]) - self.ch["psi"].x)
            # with revolutions: the nearest heading, (-pi, pi]; alone: onward, [0, 2 pi)
            revs = "revolutions" in seg.values
            total += math.remainder(diff, _TWO_PI) if revs else diff % _TWO_PI
        target = direction * total
        plateau = (target - 0.5 * (r0 + rt) * T - 0.5 * rt * T) / rt
        if plateau < -1e-9:
            raise seg.fail(
                "angle" if "angle" in seg.values else "to_heading",
                f"heading change {math.degrees(total):.4g} deg is too small for the roll-in and "
                f"roll-out ({T:g} s each); shorten roll_time or turn further",
            )
        c["psi"].blend(T, rt)
        c["psi"].hold(max(plateau, 0.0))
        c["psi"].blend(T, 0.0)
        self.finish(seg, c, c["psi"].t)

    def bank(self, seg: SegmentSpec) -> None:
        c = self.copies()
        T = self.opt(seg, "roll_time")
        dur = float(seg.values["duration"])
        if dur < T - 1e-9:
            raise seg.fail("duration", f"{dur:g} s is shorter than the roll_time {T:g} s")
        c["psi"].blend(T, self.turn_rate(float(seg.values["bank"]), self.V))
        self.finish(seg, c, self.t + dur)

    def flight_path(self, seg: SegmentSpec) -> None:
        c = self.copies()
        sign = -1.0 if seg.kind == "dive" else 1.0
        target = sign * float(seg.values["gamma"])
        dg = target - self.gamma
        t1 = c["gamma"].pulse(dg, self.q_max(seg, self.V, dg), self.opt(seg, "ramp"))
        tp = 0.0
        if "bank" in seg.values:
            tp = c["psi"].blend(
                self.opt(seg, "roll_time"), self.turn_rate(float(seg.values["bank"]), self.V)
            )
        if "duration" in seg.values:
            dur = float(seg.values["duration"])
            if dur < max(t1, tp) - 1e-9:
                raise seg.fail(
                    "duration", f"{dur:g} s is shorter than the transitions ({max(t1, tp):.3g} s)"
                )
        else:
            h1 = self.h + self.gain(c, self.t, self.t + t1)
            rest = float(seg.values["to_alt"]) - h1
            if sign * rest < 0.0:
                raise seg.fail(
                    "to_alt",
                    f"{seg.values['to_alt']:.6g} m is passed during the transition to "
                    f"{math.degrees(target):.4g} deg (altitude then {h1:.6g} m)",
                )
            dur = max(t1 + rest / (self.V * math.sin(target)), tp)
        self.finish(seg, c, self.t + dur)

    def pull_up(self, seg: SegmentSpec) -> None:
        n_req = float(seg.values["load_factor"])
        g1 = float(seg.get("to_gamma", 0.0))  # type: ignore[arg-type]
        g0 = self.gamma
        dg = g1 - g0
        if dg < math.radians(0.01):
            raise seg.fail(
                "to_gamma",
                f"{math.degrees(g1):.4g} deg must be above the entry flight-path angle "
                f"{math.degrees(g0):.4g} deg",
            )
        ramp = self.opt(seg, "ramp")

        def peak(q: float) -> tuple[float, dict[str, _ChannelBuilder]]:
            c = self.copies()
            c["gamma"].blend(ramp, q)
            c["gamma"].hold(dg / q - ramp)
            c["gamma"].blend(ramp, 0.0)
            t_end = c["gamma"].t
            for ch in c.values():
                ch.hold_until(t_end)
            ctl = _controls_of(c, self.g, t_end, self.t)
            tt = np.linspace(self.t, t_end, 801)
            n = ctl.loads(tt)[0]
            k = int(np.argmax(n))
            lo, hi = float(tt[max(k - 1, 0)]), float(tt[min(k + 1, len(tt) - 1)])
            _, n_peak = maximize_bounded(ctl.load_factor_at, lo, hi, xatol=1e-10)
            return max(float(n[k]), n_peak), c

        q_hi = dg / ramp
        n_hi = peak(q_hi)[0]
        if n_hi < n_req:
            raise seg.fail(
                "load_factor",
                f"{n_req:g} g is not reached turning the flight path by {math.degrees(dg):.4g} deg "
                f"with a {ramp:g} s ramp (at most {n_hi:.4g} g); use a shorter ramp",
            )
        q_lo = 1e-4 * q_hi
        n_lo = peak(q_lo)[0]
        if n_lo >= n_req:
            raise seg.fail("load_factor", f"{n_req:g} g is below the entry load factor")
        q = find_root(lambda x: peak(x)[0] - n_req, q_lo, q_hi, xtol=1e-14, rtol=1e-13)
        c = peak(q)[1]
        self.finish(seg, c, c["gamma"].t)

    def altitude_change(self, seg: SegmentSpec) -> None:
        h0, V0, gamma0 = self.h, self.V, self.gamma
        target_h = float(seg.values["to_alt"])
        dh = target_h - h0
        if abs(dh) < 0.01:
            raise seg.fail("to_alt", f"{target_h:.6g} m equals the current altitude")
        s = math.copysign(1.0, dh)
        V1 = self.target_speed(seg, target_h)
        V1 = V0 if V1 is None else V1
        if "gamma" in seg.values:
            gt = s * float(seg.values["gamma"])
        elif "rate" in seg.values:
            vm = 0.5 * (V0 + V1)
            rate = float(seg.values["rate"])
            if rate >= 0.9 * vm:
                raise seg.fail("rate", f"{rate:g} m/s is too steep for the speed {vm:.4g} m/s")
            gt = s * math.asin(rate / vm)
        else:
            if s * gamma0 < 1e-3:
                raise seg.fail(
                    "gamma",
                    "missing: the segment is entered with a flight-path angle of "
                    f"{math.degrees(gamma0):.3g} deg; give gamma or rate",
                )
            gt = gamma0
        ramp = self.opt(seg, "ramp")
        q1, q2 = self.q_max(seg, V0, gt - gamma0), self.q_max(seg, V1, -gt)
        roll_time = self.opt(seg, "roll_time")

        def trial(plateau: float) -> tuple[float, dict[str, _ChannelBuilder], float]:
            c = self.copies()
            c["gamma"].pulse(gt - gamma0, q1, ramp)
            c["gamma"].hold(plateau)
            c["gamma"].pulse(-gt, q2, ramp)
            total = c["gamma"].t - self.t
            c["V"].trapezoid(V1 - V0, total, self.opt(seg, "speed_ramp"))
            return h0 + self.gain(c, self.t, self.t + total) - target_h, c, total

        f0 = trial(0.0)[0]
        if s * f0 > 0.0:
            raise seg.fail(
                "to_alt",
                f"{target_h:.6g} m is overshot by the flight-path transitions alone "
                f"({f0 + target_h:.6g} m); raise transition_g or change the altitude more",
            )
        hi = abs(dh) / (max(V0, V1) * max(abs(math.sin(gt)), 1e-3)) + 10.0
        while s * trial(hi)[0] < 0.0:
            hi *= 2.0
        plateau = find_root(lambda x: trial(x)[0], 0.0, hi, xtol=1e-12, rtol=1e-14)
        _, c, total = trial(plateau)
        if "bank" in seg.values:
            # bank from the segment start; wings level again bank_duration later (default: at
            # the end of the segment)
            banked = float(seg.get("bank_duration", total))  # type: ignore[arg-type]
            key = "bank_duration" if "bank_duration" in seg.values else "bank"
            if banked > total + 1e-9 or banked < 2.0 * roll_time:
                raise seg.fail(
                    key,
                    f"the bank ({banked:.4g} s) must fit in the segment ({total:.4g} s) and "
                    f"allow rolling in and out ({2.0 * roll_time:g} s)",
                )
            c["psi"].blend(roll_time, self.turn_rate(float(seg.values["bank"]), V0))
            c["psi"].hold(banked - 2.0 * roll_time)
            c["psi"].blend(roll_time, 0.0)
        elif abs(self.psi_d) > 0.0:
            if total < roll_time:
                raise seg.fail("roll_time", f"longer than the segment ({total:.3g} s)")
            c["psi"].blend(roll_time, 0.0)
        self.finish(seg, c, self.t + total)

    def extend(self, t_end: float) -> None:
        """Fly straight and level (rolling out / levelling if needed) until ``t_end``."""
        spec = SegmentSpec(index=-1, kind="level", label="extension", values={"duration": 1.0})
        c = self.copies()
        q = (DEFAULTS["transition_g"] if self.gamma < 0 else DEFAULTS["push_g"]) * self.g / self.V
        c["gamma"].pulse(-self.gamma, q, DEFAULTS["ramp"])
        if abs(self.psi_d) > 0:
            c["psi"].blend(DEFAULTS["roll_time"], 0.0)
        self.finish(spec, c, max(t_end, max(ch.t for ch in c.values())))


def _tail(ch: _ChannelBuilder, ta: float) -> list[tuple[float, float, float, float, float]]:
    """Pieces from ``ta`` on (or a constant stand-in when there are none)."""
    out = [p for p in ch.pieces if p[0] + p[1] > ta - 1e-12]
    return out or [(ch.t, 1.0, ch.x, ch.r, ch.r)]


def _controls_of(
    c: dict[str, _ChannelBuilder], g: float, t_end: float, t_from: float = 0.0
) -> Controls:
    return Controls(
        V=Channel.from_pieces(_tail(c["V"], t_from)),
        gamma=Channel.from_pieces(_tail(c["gamma"], t_from)),
        psi=Channel.from_pieces(_tail(c["psi"], t_from)),
        snap=Channel.from_pieces(_tail(c["snap"], t_from)),
        g_ref=g,
        t_end=t_end,
        spans=(),
        start_alt=0.0,
    )


def _check_segments(ctl: Controls, spec: ProfileSpec) -> None:
    """Reject segments that exceed the load-factor limit, push to negative g or go underground."""
    h = ctl.start_alt
    by_index = {s.index: s for s in spec.segments}
    xg, wg = _GL4_X, _GL4_W
    # every span's samples (20 Hz) and their Gauss points, evaluated in one call each (the
    # values are pointwise, so the same as span by span); the altitude needs V and gamma only
    grids = []
    for span in ctl.spans:
        n_pts = max(64, math.ceil((span.t_end - span.t_start) * 20.0) + 1)
        grids.append(np.linspace(span.t_start, span.t_end, n_pts))
    t_all = np.concatenate(grids)
    load_all, normal_all, lateral_all = ctl.loads(t_all)
    a_all = np.concatenate([tt[:-1] for tt in grids])
    b_all = np.concatenate([tt[1:] for tt in grids])
    half_all = 0.5 * (b_all - a_all)
    tq_all = (0.5 * (a_all + b_all))[:, None] + half_all[:, None] * xg[None, :]
    V_all = ctl.V.value_rate(tq_all)[0]
    sin_all = np.sin(ctl.gamma.value_rate(tq_all)[0])
    i0 = j0 = 0
    for span, tt in zip(ctl.spans, grids, strict=True):
        seg = by_index.get(span.index)
        sl, slq = slice(i0, i0 + len(tt)), slice(j0, j0 + len(tt) - 1)
        i0, j0 = sl.stop, slq.stop
        load, normal, lateral_acc = load_all[sl], normal_all[sl], lateral_all[sl]
        # altitude along the segment: 4-point Gauss-Legendre between the samples
        half = half_all[slq]
        dh = np.sum(half[:, None] * wg[None, :] * V_all[slq] * sin_all[slq], axis=1)
        alts = h + np.concatenate([[0.0], np.cumsum(dh)])
        h = float(alts[-1])
        if seg is None:
            continue
        key: str | None
        if load.max() > LOAD_FACTOR_LIMIT + 1e-9:
            key = {"pull_up": "load_factor", "turn": "bank", "bank": "bank"}.get(
                seg.kind, "transition_g"
            )
            raise seg.fail(
                key,
                f"load factor reaches {load.max():.4g} g, above the limit {LOAD_FACTOR_LIMIT:g} g",
            )
        # below 0.05 g of in-plane load the coordination bank is only defined wings level
        lateral = np.abs(lateral_acc) > _LATERAL_TOL * ctl.g_ref
        low = (normal < _MIN_NORMAL_G) & lateral
        if low.any():
            key = "load_factor" if seg.kind == "pull_up" else "push_g"
            raise seg.fail(
                key,
                f"the push-over drops the normal load factor to {normal[low].min():.3g} g "
                f"while turning (must stay above {_MIN_NORMAL_G:g} g unless wings level); "
                "lower push_g or roll out first",
            )
        if alts.min() < 0.0:
            key = next(
                (k for k in ("to_alt", "duration", "gamma", "load_factor") if k in seg.values),
                None,
            )
            k_min = int(np.argmin(alts))
            raise seg.fail(
                key,
                f"the segment goes underground (altitude {alts[k_min]:.5g} m at "
                f"t = {tt[k_min]:.5g} s)",
            )


_BUILT: OrderedDict[str, Controls] = OrderedDict()
_BUILT_SIZE = 8  # profiles remembered (a command builds the same one two to four times)


def build_controls(spec: ProfileSpec, *, g_ref: float, duration: float | None = None) -> Controls:
    """Build the control channels of a profile.

    The result of the last few builds is remembered, keyed by the exact text of the profile
    (``repr``: every value to its last bit), ``g_ref`` and ``duration``: the parse checks a
    profile by building it, and the trajectory, the segment-cut note and the report build it
    again. The arrays of a :class:`Channel` are read-only, so a shared result cannot change.

    Parameters
    ----------
    spec : ProfileSpec
        Parsed profile.
    g_ref : float
        Gravity magnitude (m/s^2) of the coordination bank, turn rates and load factors.
    duration : float, optional
        Length of the flight, s. Longer than the profile: the final straight-and-level flight
        is extended (a level segment labelled ``extension`` is appended when the profile does
        not end with one). Shorter: the flight is truncated. ``None``: the profile's own length.

    Returns
    -------
    Controls

    Raises
    ------
    ScenarioError
        A segment that cannot be flown (naming the segment index and key).
    """
    key = f"{spec!r}|{g_ref!r}|{duration!r}"
    ctl = _BUILT.get(key)
    if ctl is None:
        ctl = _build_controls(spec, g_ref=g_ref, duration=duration)
        _BUILT[key] = ctl
        while len(_BUILT) > _BUILT_SIZE:
            _BUILT.popitem(last=False)
    else:
        _BUILT.move_to_end(key)
    return ctl


def _build_controls(spec: ProfileSpec, *, g_ref: float, duration: float | None) -> Controls:
    b = _Builder(spec, g_ref)
    handlers = {
        "level": b.level,
        "speed_change": b.speed_change,
        "altitude_change": b.altitude_change,
        "turn": b.turn,
        "bank": b.bank,
        "snap_roll": b.snap_roll,
        "dive": b.flight_path,
        "climb": b.flight_path,
        "pull_up": b.pull_up,
    }
    for seg in spec.segments:
        handlers[seg.kind](seg)
    if duration is not None and duration > b.t + 1e-9:
        last = spec.segments[-1]
        if last.kind == "level" and b.spans:
            # extend the final straight-and-level segment in place
            for ch in b.ch.values():
                ch.hold_until(duration)
            b.spans[-1] = replace(b.spans[-1], t_end=duration)
            b.t = duration
        else:
            b.extend(duration)
    ctl = Controls(
        V=Channel.from_pieces(b.ch["V"].pieces),
        gamma=Channel.from_pieces(b.ch["gamma"].pieces),
        psi=Channel.from_pieces(b.ch["psi"].pieces),
        snap=Channel.from_pieces(b.ch["snap"].pieces or [(0.0, b.t, 0.0, 0.0, 0.0)]),
        g_ref=g_ref,
        t_end=b.t,
        spans=tuple(b.spans),
        start_alt=spec.start.alt,
    )
    _check_segments(ctl, spec)
    if duration is not None and duration < ctl.t_end - 1e-9:
        if duration <= 0.0:
            raise ValueError(f"duration must be positive, got {duration!r} s")
        ctl = ctl.truncated(duration)
    return ctl


def segment_cut(spec: ProfileSpec, duration: float | None, *, g_ref: float = 9.80665) -> str | None:
    """Say where a flight length cuts a segment of the profile short, if it does.

    Parameters
    ----------
    spec : ProfileSpec
        Parsed profile.
    duration : float or None
        Flight length, s (None: the profile's own length, which cuts nothing).
    g_ref : float
        Gravity of the coordination bank, m/s^2 (only the segment times matter here).

    Returns
    -------
    str or None
        A sentence naming the segment, how far into it the flight ends and how long it is; None
        when the flight ends at a segment boundary (within 1 ms) or beyond the profile (then the
        final straight-and-level flight is extended).
    """
    if duration is None:
        return None
    ctl = build_controls(spec, g_ref=g_ref)
    for span in ctl.spans:
        if span.t_start + 1e-3 < duration < span.t_end - 1e-3:
            name = f"{span.kind} {span.label!r}" if span.label else span.kind
            return (
                f"the flight ends at {duration:g} s, {duration - span.t_start:.4g} s into "
                f"segment {span.index} ({name}, {span.t_start:g}-{span.t_end:g} s): that segment "
                "is cut short"
            )
    return None
