"""Compiled truth evaluation (numba): body rate and specific force, and the exact increments.

The same formulas as :meth:`linerr.profile.trajectory.TruthModel.evaluate` (numpy), point by
point in one pass: the control channels (``Channel.evaluate``), the coordination bank
(``coordination``), the position, the latitude fold, the earth's rate, transport rate and
gravity (``linerr.earth`` / ``linerr.frames``) and the attitude (``dcm_from_euler``). The
operations are those of the numpy code in the same order, except two: the latitude and altitude
series are summed by Horner's rule in the power basis (the numpy code sums the Legendre basis;
latitude and altitude then differ by a few units in the last place of the change over a 5 s
piece, which moves gravity and the transport rate by ~1e-16 relative), and numpy's vectorised
``arctan2`` and ``tan`` may round differently from the C library. The results agree with the
numpy evaluation to a few units in the last place; ``tests/profile/test_kernels.py`` checks
that for both earth models, including a pole crossing.

Packed inputs (see ``linerr.profile.trajectory._pack``):

``ch`` : (4, 5, M) float
    Channels V, gamma, psi, snap; rows t0, T, x0, r0, dr; ``t0`` padded with +inf.
``nch`` : (4,) int
    Pieces of each channel.
``pos`` : (P, 2 + 2 (m + 2)) float
    Position pieces: mid, half, then the start value and the ``m + 1`` power-series
    coefficients (in the piece's local ``y`` in [-1, 1]) of latitude and altitude;
    ``edges`` (P + 1,) separately.
``earth`` : (10,) float
    gravity model (0 thesis, 1 Somigliana), a, e2, f, b, rate, g0, g_pole, gm, then the
    controls' ``g_ref``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray

from linerr.profile._truth_calls import INCREMENTS, SAMPLES

__all__ = ["sample_fields", "truth_points"]

Array = NDArray[np.float64]
IntArray = NDArray[np.intp]

_PI = math.pi
_TWO_PI = 2.0 * math.pi


@njit(cache=True, nogil=True, error_model="numpy")
def _find(starts: Array, n: int, t: float, i: int) -> int:
    """Index of the last ``starts[i] <= t`` (0 if none), searched from the hint ``i``: a few
    steps for ordered queries, bisection otherwise (the searchsorted-right-minus-one rule)."""
    if i < 0 or i >= n:
        i = 0
    for _ in range(4):
        if i + 1 < n and starts[i + 1] <= t:
            i += 1
        elif i > 0 and starts[i] > t:
            i -= 1
        else:
            return i
    lo, hi = 0, n  # bisection: first index with starts > t
    while lo < hi:
        mid = (lo + hi) // 2
        if starts[mid] <= t:
            lo = mid + 1
        else:
            hi = mid
    return max(lo - 1, 0)


@njit(cache=True, nogil=True, error_model="numpy")
def _channel(
    t0: float, T: float, x0: float, r0: float, d: float, t: float
) -> tuple[float, float, float]:
    """Value and first two derivatives at ``t`` of a channel piece (start ``t0``, blend length
    ``T``, start value ``x0``, start rate ``r0``, rate change ``d``): scalars, so one compiled
    function serves every channel (the caller reads the piece's row)."""
    tau = t - t0
    x = x0 + r0 * tau
    x1 = r0
    x2 = 0.0
    if d != 0.0:
        s = tau / T
        sc = min(max(s, 0.0), 1.0)
        s2 = sc * sc
        s3 = s2 * sc
        integ = s2 * s2 * (2.5 - 3.0 * sc + s2)
        val = s3 * (10.0 - 15.0 * sc + 6.0 * s2)
        d1 = 30.0 * s2 * (1.0 - sc) ** 2
        extra = d * (tau - T) if s > 1.0 else 0.0
        x = x + (d * T * integ + extra)
        x1 = x1 + d * val
        x2 = d * d1 / T if (s > 0.0 and s < 1.0) else 0.0
    return x, x1, x2


@njit(cache=True, nogil=True, error_model="numpy")
def _wrap(a: float) -> float:
    """``linerr.attitude.wrap_angle`` of one angle: into (-pi, pi]."""
    if a > -_PI and a <= _PI:
        return a
    w = _PI - (_PI - a) % _TWO_PI
    if w <= -_PI:
        w += _TWO_PI
    return w


@njit(cache=True, nogil=True, error_model="numpy")
def _fold_latitude(lat_u: float) -> tuple[float, bool]:
    """Unwrapped latitude (rad) folded into [-pi/2, pi/2], and whether it went over a pole
    (longitude then turns by pi and heading by pi)."""
    w = _wrap(lat_u)
    if w > 0.5 * _PI:
        return _PI - w, True
    if w < -0.5 * _PI:
        return -_PI - w, True
    return w, False


@njit(cache=True, nogil=True, inline="always", error_model="numpy")
def _state(
    t: float,
    ch: Array,
    nch: IntArray,
    idx: IntArray,
    edges: Array,
    pos: Array,
    m: int,
    earth: Array,
    full: bool,
    out: Array,
    memo: Array,
) -> None:
    """Truth at ``t`` into ``out``: omega_ib_b (0:3), f_b (3:6); with ``full`` also vel_n
    (6:9), roll (9), pitch (10) and heading (11, flipped over a pole, not wrapped). ``idx``
    holds the piece hints (4 channels, position); ``memo`` (6,) the last heading and roll
    angles given to the cosine and sine, and their values (NaN angles at first): the heading
    holds through straight flight and the roll through all but the rolls, so a repeated angle
    reuses the values (the same float gives the same value; a zero angle, whose sign the
    comparison cannot tell, is recomputed: cheap)."""
    for c in range(4):
        idx[c] = _find(ch[c, 0], nch[c], t, idx[c])
    i = idx[0]
    V, V_d, _ = _channel(ch[0, 0, i], ch[0, 1, i], ch[0, 2, i], ch[0, 3, i], ch[0, 4, i], t)
    i = idx[1]
    gamma, gamma_d, gamma_dd = _channel(
        ch[1, 0, i], ch[1, 1, i], ch[1, 2, i], ch[1, 3, i], ch[1, 4, i], t
    )
    i = idx[2]
    psi, psi_d, psi_dd = _channel(
        ch[2, 0, i], ch[2, 1, i], ch[2, 2, i], ch[2, 3, i], ch[2, 4, i], t
    )
    i = idx[3]
    snap, snap_d, _ = _channel(ch[3, 0, i], ch[3, 1, i], ch[3, 2, i], ch[3, 3, i], ch[3, 4, i], t)
    g_ref = earth[9]
    # coordination bank (controls.coordination)
    cg = math.cos(gamma)
    sg = math.sin(gamma)
    N = V * cg * psi_d
    D = V * gamma_d + g_ref * cg
    N_d = V_d * cg * psi_d - V * sg * gamma_d * psi_d + V * cg * psi_dd
    D_d = V_d * gamma_d + V * gamma_dd - g_ref * sg * gamma_d
    r2 = N * N + D * D
    sgn = -1.0 if D < 0.0 else 1.0
    bank = math.atan2(sgn * N, sgn * D)
    tiny = (1e-12 * g_ref) ** 2
    bank_d = (N_d * D - N * D_d) / r2 if r2 > tiny else 0.0
    roll = bank + snap
    roll_d = bank_d + snap_d
    # position (TruthModel.position) and the latitude fold
    n_pos = edges.shape[0] - 1
    p = _find(edges, n_pos, t, idx[4])
    idx[4] = p
    y = (t - pos[p, 0]) / pos[p, 1]
    # latitude and altitude: start value plus the power series in y (Horner)
    c_alt = 2 + (m + 2)
    s_lat = pos[p, 3 + m]
    s_alt = pos[p, c_alt + 1 + m]
    for j in range(m - 1, -1, -1):
        s_lat = s_lat * y + pos[p, 3 + j]
        s_alt = s_alt * y + pos[p, c_alt + 1 + j]
    lat_u = pos[p, 2] + s_lat
    alt = pos[p, c_alt] + s_alt
    lat, flip = _fold_latitude(lat_u)
    if flip:
        psi = psi + _PI
    if psi == memo[0] and psi != 0.0:  # the last heading (not a zero: its sign may differ)
        cp = memo[1]
        sp = memo[2]
    else:
        cp = math.cos(psi)
        sp = math.sin(psi)
        memo[0] = psi
        memo[1] = cp
        memo[2] = sp
    # velocity and its derivative in NED
    u0 = cg * cp
    u1 = cg * sp
    u2 = -sg
    v0 = V * u0
    v1 = V * u1
    v2 = V * u2
    vg = V * gamma_d
    vp = V * psi_d
    a0 = V_d * u0 + vg * (-sg * cp) + vp * (-cg * sp)
    a1 = V_d * u1 + vg * (-sg * sp) + vp * (cg * cp)
    a2 = V_d * u2 + vg * (-cg) + vp * 0.0
    # earth rate, transport rate and gravity (frames.earth_rate_n, transport_rate_n,
    # EarthModel.radii, gravity_n)
    sL = math.sin(lat)
    cL = math.cos(lat)
    rate = earth[5]
    wie0 = rate * cL
    wie2 = -rate * sL
    a_e, e2 = earth[1], earth[2]
    wr = math.sqrt(1.0 - e2 * sL**2)
    R_E = a_e / wr
    R_N = a_e * (1.0 - e2) / wr**3
    inv_e = v1 / (R_E + alt)
    wen0 = inv_e
    wen1 = -v0 / (R_N + alt)
    wen2 = -inv_e * math.tan(lat)
    if earth[0] == 0.0:
        ratio = alt / a_e
        w2r = rate**2 * a_e * (1.0 + ratio)
        g2 = earth[6] * (1.0 - 2.0 * ratio + 3.0 * ratio**2) - w2r * cL**2
        g0 = -w2r * sL * cL
    else:
        b_e, f_e = earth[4], earth[3]
        s2 = sL**2
        k = b_e * earth[7] / (a_e * earth[6]) - 1.0
        gamma0 = earth[6] * (1.0 + k * s2) / math.sqrt(1.0 - e2 * s2)
        mm = rate**2 * a_e**2 * b_e / earth[8]
        corr = 1.0 - 2.0 / a_e * (1.0 + f_e + mm - 2.0 * f_e * s2) * alt + 3.0 / a_e**2 * alt**2
        g2 = gamma0 * corr
        g0 = 0.0
    # f_n = accel_n + (2 w_ie + w_en) x v_n - g_n
    c0 = 2.0 * wie0 + wen0
    c1 = 2.0 * 0.0 + wen1
    c2 = 2.0 * wie2 + wen2
    f0 = a0 + (c1 * v2 - c2 * v1) - g0
    f1 = a1 + (c2 * v0 - c0 * v2) - 0.0
    f2 = a2 + (c0 * v1 - c1 * v0) - g2
    # attitude (dcm_from_euler of roll, gamma, psi) and the body-axis outputs
    if roll == memo[3] and roll != 0.0:
        sr = memo[4]
        cr = memo[5]
    else:
        sr = math.sin(roll)
        cr = math.cos(roll)
        memo[3] = roll
        memo[4] = sr
        memo[5] = cr
    C00 = cg * cp
    C01 = sr * sg * cp - cr * sp
    C02 = cr * sg * cp + sr * sp
    C10 = cg * sp
    C11 = sr * sg * sp + cr * cp
    C12 = cr * sg * sp - sr * cp
    C20 = -sg
    C21 = sr * cg
    C22 = cr * cg
    out[3] = C00 * f0 + C10 * f1 + C20 * f2
    out[4] = C01 * f0 + C11 * f1 + C21 * f2
    out[5] = C02 * f0 + C12 * f1 + C22 * f2
    e0 = wie0 + wen0
    e1 = 0.0 + wen1
    e2n = wie2 + wen2
    out[0] = (roll_d - psi_d * sg) + (C00 * e0 + C10 * e1 + C20 * e2n)
    out[1] = (gamma_d * cr + psi_d * sr * cg) + (C01 * e0 + C11 * e1 + C21 * e2n)
    out[2] = (-gamma_d * sr + psi_d * cr * cg) + (C02 * e0 + C12 * e1 + C22 * e2n)
    if full:
        out[6] = v0
        out[7] = v1
        out[8] = v2
        out[9] = roll
        out[10] = gamma
        out[11] = psi


@njit(cache=True, nogil=True, error_model="numpy")
def truth_points(
    mode: int,
    t: Array,
    brk: Array,
    xs: Array,
    ws: Array,
    bounds: Array,
    nodes: int,
    adaptive: bool,
    ch: Array,
    nch: IntArray,
    edges: Array,
    pos: Array,
    m: int,
    earth: Array,
    out_a: Array,
    out_b: Array,
) -> None:
    """The truth at the times ``t`` (any order), or its integrals over the intervals between
    them: the one kernel that evaluates the truth (:func:`_state`, inlined once), so numba
    compiles that code once.

    Modes:

    ``RATES``
        ``out_a`` (n, 6): omega_ib_b and f_b at ``t``.
    ``SAMPLES``
        ``out_a`` (n, >= 12): :func:`_state`'s 12 columns at ``t`` (``full``).
    ``INCREMENTS``
        ``out_a``, ``out_b`` (n - 1, 3): Gauss-Legendre integrals of omega_ib_b and f_b over
        ``[t[k], t[k+1]]`` (``t`` increasing), split at the breakpoints ``brk`` (increasing,
        strictly inside ``(t[0], t[-1])``, none at a sample instant), so that each
        sub-interval lies inside one piece of every channel. ``xs[n, :n]``, ``ws[n, :n]`` are
        the n-point nodes and weights on [-1, 1]; each sub-interval takes ``nodes`` points, or
        with ``adaptive`` the fewest that reach rounding (:func:`_calm_nodes`). A sub-interval
        sums its points' ``rate * half * w`` in order, an interval its sub-intervals in order.

    Other modes' arguments are ignored (``brk``, ``xs``, ``ws``, ``bounds``, ``out_b`` may be
    any arrays of their types). Nothing is stored per point but the outputs.
    """
    idx = np.zeros(5, dtype=np.intp)
    state = np.empty(12)
    memo = np.empty(6)  # _state's last heading and roll, their cosines and sines
    for j in range(6):  # (np.full would compile one more numba implementation)
        memo[j] = np.nan
    full = mode == SAMPLES
    width = 12 if full else 6
    g_ref = earth[9]
    n_t = t.shape[0]
    n_int = n_t - 1
    n_brk = brk.shape[0]
    i = 0  # RATES / SAMPLES: the point
    # INCREMENTS: sensor interval k, next breakpoint jb, sub-interval [lo, hi] with n_q points
    # (q the next), whether it ends interval k, whether it is the first of interval k
    k = 0
    jb = 0
    lo = t[0] if n_t > 0 else 0.0
    hi = lo
    mid = half = wt = 0.0
    q = n_q = 0
    last = False
    head = True
    s0 = s1 = s2 = s3 = s4 = s5 = 0.0
    while True:
        if mode == INCREMENTS:
            if q == n_q:
                if n_q > 0:  # close the sub-interval [lo, hi] into interval k
                    if head:
                        out_a[k, 0] = s0
                        out_a[k, 1] = s1
                        out_a[k, 2] = s2
                        out_b[k, 0] = s3
                        out_b[k, 1] = s4
                        out_b[k, 2] = s5
                    else:
                        out_a[k, 0] += s0
                        out_a[k, 1] += s1
                        out_a[k, 2] += s2
                        out_b[k, 0] += s3
                        out_b[k, 1] += s4
                        out_b[k, 2] += s5
                    head = False
                    lo = hi
                    if last:
                        k += 1
                        head = True
                if k >= n_int:
                    break
                if jb < n_brk and brk[jb] < t[k + 1]:
                    hi = brk[jb]
                    jb += 1
                    last = False
                else:
                    hi = t[k + 1]
                    last = True
                half = 0.5 * (hi - lo)
                mid = 0.5 * (lo + hi)
                n_q = nodes
                if adaptive:
                    for c in range(4):
                        idx[c] = _find(ch[c, 0], nch[c], mid, idx[c])
                    n_q = _calm_nodes(ch, idx, mid, hi - lo, nodes, bounds, g_ref)
                q = 0
            tt = mid + half * xs[n_q, q]
            wt = half * ws[n_q, q]
        else:
            if i >= n_t:
                break
            tt = t[i]
        _state(tt, ch, nch, idx, edges, pos, m, earth, full, state, memo)
        if mode == INCREMENTS:
            if q == 0:
                s0 = state[0] * wt
                s1 = state[1] * wt
                s2 = state[2] * wt
                s3 = state[3] * wt
                s4 = state[4] * wt
                s5 = state[5] * wt
            else:
                s0 += state[0] * wt
                s1 += state[1] * wt
                s2 += state[2] * wt
                s3 += state[3] * wt
                s4 += state[4] * wt
                s5 += state[5] * wt
            q += 1
        else:
            for j in range(width):
                out_a[i, j] = state[j]
            i += 1


_BLOCK = 64  # points whose position series sample_fields evaluates side by side


@njit(cache=True, nogil=True, error_model="numpy")
def sample_fields(t: Array, out: Array, edges: Array, pos: Array, m: int, leg: Array) -> None:
    """A trajectory's sample fields at ``t`` into ``out`` (n, 20), whose columns 0:12 hold
    :func:`truth_points`' ``SAMPLES`` output (the attitude columns are converted in place):
    omega_ib_b (0:3), f_b (3:6), vel_n (6:9), Euler angles roll, pitch, yaw (9:12, wrapped),
    quat_nb (12:16, w >= 0), lat, lon, alt (16:19) and wander (19). ``leg`` (P, 4 (m + 2)):
    start values and Legendre coefficients of lat, lon, alt and wander
    (``TruthModel.position``'s series, summed the same way; the quaternion is
    ``attitude.quat_from_euler``'s formula).

    The points go in blocks of ``_BLOCK``: the Legendre recurrence runs across a block (its
    steps are independent between points, so they overlap instead of waiting on each other),
    with every point's operations unchanged. The sine and cosine of a half angle equal to the
    last one computed are reused (as in :func:`_state`)."""
    n = t.shape[0]
    basis = np.empty((m + 1, _BLOCK))
    ys = np.empty(_BLOCK)
    piece = np.empty(_BLOCK, dtype=np.intp)
    memo = np.empty(9)  # the last half roll, pitch and yaw angles, their sines and cosines
    for j in range(9):
        memo[j] = np.nan
    stride = m + 2
    n_pos = edges.shape[0] - 1
    p = int(np.intp(0))  # not a literal 0: that would compile a second _find
    for k0 in range(0, n, _BLOCK):
        nb = min(_BLOCK, n - k0)
        for b in range(nb):
            k = k0 + b
            roll = _wrap(out[k, 9])
            pitch = out[k, 10]
            yaw = _wrap(out[k, 11])
            hr, hp, hy = 0.5 * roll, 0.5 * pitch, 0.5 * yaw
            if hr == memo[0] and hr != 0.0:  # not a zero: its sign may differ
                sr, cr = memo[1], memo[2]
            else:
                sr, cr = math.sin(hr), math.cos(hr)
                memo[0], memo[1], memo[2] = hr, sr, cr
            if hp == memo[3] and hp != 0.0:
                sp, cp = memo[4], memo[5]
            else:
                sp, cp = math.sin(hp), math.cos(hp)
                memo[3], memo[4], memo[5] = hp, sp, cp
            if hy == memo[6] and hy != 0.0:
                sy, cy = memo[7], memo[8]
            else:
                sy, cy = math.sin(hy), math.cos(hy)
                memo[6], memo[7], memo[8] = hy, sy, cy
            out[k, 9] = roll
            out[k, 10] = pitch
            out[k, 11] = yaw
            qw = cr * cp * cy + sr * sp * sy
            qx = sr * cp * cy - cr * sp * sy
            qy = cr * sp * cy + sr * cp * sy
            qz = cr * cp * sy - sr * sp * cy
            first = qx if qx != 0.0 else (qy if qy != 0.0 else qz)
            if qw < 0.0 or (qw == 0.0 and first < 0.0):
                qw, qx, qy, qz = -qw, -qx, -qy, -qz
            out[k, 12] = abs(qw)
            out[k, 13] = qx
            out[k, 14] = qy
            out[k, 15] = qz
            p = _find(edges, n_pos, t[k], p)
            piece[b] = p
            y = (t[k] - pos[p, 0]) / pos[p, 1]
            ys[b] = y
            basis[0, b] = 1.0
            if m > 0:
                basis[1, b] = y
        for i in range(2, m + 1):
            up, down = 2 * i - 1, i - 1  # Bonnet's recurrence, the integers as before
            for b in range(nb):
                basis[i, b] = (basis[i - 1, b] * ys[b] * up - basis[i - 2, b] * down) / i
        for b in range(nb):
            k = k0 + b
            p = piece[b]
            # the four Legendre series (start value plus the sum in ascending order, as
            # TruthModel.position), summed side by side
            s_lat = s_lon = s_alt = s_wan = 0.0
            for j in range(m + 1):
                bj = basis[j, b]
                s_lat += bj * leg[p, 1 + j]
                s_lon += bj * leg[p, stride + 1 + j]
                s_alt += bj * leg[p, 2 * stride + 1 + j]
                s_wan += bj * leg[p, 3 * stride + 1 + j]
            lat_u = leg[p, 0] + s_lat
            lon = leg[p, stride] + s_lon
            alt = leg[p, 2 * stride] + s_alt
            wander = leg[p, 3 * stride] + s_wan
            lat, flip = _fold_latitude(lat_u)
            out[k, 16] = lat
            out[k, 17] = lon + _PI if flip else lon
            out[k, 18] = alt
            out[k, 19] = wander + _PI if flip else wander


@njit(cache=True, nogil=True, error_model="numpy")
def _calm_nodes(
    ch: Array, idx: IntArray, t: float, length: float, nodes: int, bounds: Array, g_ref: float
) -> int:
    """Fewest Gauss-Legendre points (at most ``nodes``) that integrate the truth rates over a
    sub-interval of ``length`` s centred on ``t`` to rounding, or ``nodes``.

    On a sub-interval where every channel holds (constant rates), the integrand is made of sines
    and cosines of angles that turn at most at ``Omega = |gamma'| + |psi'| + |snap'| + |bank'|``
    (bank' from the coordination; at least 1e-3 rad/s, far above the earth-rate and transport
    terms), times slowly varying magnitudes: its 2n-th derivative is bounded by ``Omega^2n``
    times its scale, so the n-point rule's relative error is at most
    ``c_n (length Omega)^2n``, ``c_n = (n!)^4 / ((2n + 1) ((2n)!)^3)``; ``bounds[n]`` is the
    largest ``length * Omega`` with ``c_n (length Omega)^2n <= 1e-17`` (a tenth of a unit in the
    last place). A blend (a rate changing) anywhere takes ``nodes`` points.
    """
    for c in range(4):
        if ch[c, 4, idx[c]] != 0.0:
            return nodes
    V = ch[0, 2, idx[0]] + ch[0, 3, idx[0]] * (t - ch[0, 0, idx[0]])
    V_d = ch[0, 3, idx[0]]
    gamma = ch[1, 2, idx[1]] + ch[1, 3, idx[1]] * (t - ch[1, 0, idx[1]])
    gamma_d = ch[1, 3, idx[1]]
    psi_d = ch[2, 3, idx[2]]
    snap_d = ch[3, 3, idx[3]]
    cg = math.cos(gamma)
    sg = math.sin(gamma)
    N = V * cg * psi_d
    D = V * gamma_d + g_ref * cg
    N_d = V_d * cg * psi_d - V * sg * gamma_d * psi_d
    D_d = V_d * gamma_d - g_ref * sg * gamma_d
    r2 = N * N + D * D
    bank_d = abs((N_d * D - N * D_d) / r2) if r2 > 0.0 else 0.0
    omega = max(abs(gamma_d) + abs(psi_d) + abs(snap_d) + bank_d, 1e-3)
    x = length * omega
    for n in range(1, nodes):
        if x <= bounds[n]:
            return n
    return nodes
