"""One run of the nonlinear reference simulator: corrupt the exact increments, navigate, compare.

The navigator starts at truth (position, velocity, attitude; wander angle ``alpha(0)`` from the
trajectory, normally 0) and integrates the measured increments with the chosen algorithm
(:mod:`linerr.nav.mechanization`). Errors are navigation output minus truth at the output instants.
This module shares no code with the linear error model (``linerr.errormodel``,
``linerr.propagate``).
"""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from linerr._native import kernel
from linerr.attitude import (
    dcm_from_euler,
    euler_from_quat,
    quat_conjugate,
    quat_from_dcm,
    quat_multiply,
    rotvec_from_quat,
    wrap_angle,
)
from linerr.baro import BaroErrors, corrupted_reference
from linerr.earth import EarthModel
from linerr.errors import LinerrError
from linerr.frames import C_e_c as frames_C_e_c
from linerr.frames import C_n_c as frames_C_n_c
from linerr.frames import lat_lon_wander_from_C_e_c
from linerr.health import check_dcm, check_finite, check_unit_quaternion
from linerr.nav.lanes import NavigatorInputs, NavigatorStates, navigate
from linerr.nav.polesafe import ground_position_error_from_ecef
from linerr.nav.result import EULER_PITCH_LIMIT, OUTPUT_NAMES, SimulationResult
from linerr.nav.truth import TruthSamples, cached_truth_samples
from linerr.profile.trajectory import TrajectoryLike
from linerr.scratch import thread_buffer
from linerr.vertical import VerticalChannel

__all__ = [
    "ALGORITHMS",
    "DEFAULT_NAV_RATE",
    "DEFAULT_VERTICAL_TIME_CONSTANT",
    "EXACT_SENSOR_RATE",
    "INITIAL_ERROR_NAMES",
    "BaroErrors",
    "NavigatorStates",
    "PreparedRun",
    "TrajectoryLike",
    "apply_initial_errors",
    "default_vertical",
    "finish_run",
    "loop_steps",
    "prepare_draw",
    "prepare_run",
    "resolve_selection",
    "simulate",
]

FloatArray = NDArray[np.float64]

ALGORITHM_CODES: dict[str, int] = {"thesis": 0, "exact": 1, "thesis-literal": 2}


def pack_earth(earth: EarthModel) -> NDArray[np.float64]:
    """Pack an earth model for the kernels.

    Parameters
    ----------
    earth : EarthModel

    Returns
    -------
    ndarray, shape (8,)
        ``[a (m), e2, rate (rad/s), model (0 thesis, 1 somigliana), g0 (m/s^2), g_pole (m/s^2),
        gm (m^3/s^2), f]``.
    """
    model = 0.0 if earth.gravity_model == "thesis" else 1.0
    return np.array(
        [earth.a, earth.e2, earth.rate, model, earth.g0, earth.g_pole, earth.gm, earth.f],
        dtype=np.float64,
    )


ALGORITHMS: tuple[str, ...] = tuple(ALGORITHM_CODES)
"""Algorithm names accepted by :func:`simulate`."""

DEFAULT_NAV_RATE: Mapping[str, float | None] = {"thesis": 5.0, "exact": None, "thesis-literal": 5.0}
"""Low-speed loop rate per algorithm, Hz (``None``: every sensor sample)."""

EXACT_SENSOR_RATE = 50.0
"""Sensor rate (Hz) at which the ``exact`` algorithm meets its ideal-sensor accuracy targets."""

DEFAULT_VERTICAL_TIME_CONSTANT = 100.0
"""Default vertical-channel time constant (triple pole at -1/tau), s."""

_RATE_RTOL = 1e-9  # relative tolerance on integer rate ratios (1)

INITIAL_ERROR_NAMES: tuple[str, ...] = (
    "init.attitude.roll",
    "init.attitude.pitch",
    "init.attitude.yaw",
    "init.velocity.north",
    "init.velocity.east",
    "init.velocity.up",
    "init.position.north",
    "init.position.east",
    "init.position.alt",
)
"""Names :func:`simulate` accepts in ``initial`` (Euler rad, NED-up m/s, ground m)."""


def apply_initial_errors(
    initial: Mapping[str, float],
    earth: EarthModel,
    q_nb: FloatArray,
    vel_n: FloatArray,
    lat: float,
    lon: float,
    alt: float,
) -> tuple[FloatArray, FloatArray, float, float, float]:
    """Navigator start state with initial errors added (see :func:`simulate`, ``initial``).

    Parameters
    ----------
    initial : mapping of str to float
        :data:`INITIAL_ERROR_NAMES` -> error, SI.
    earth : EarthModel
    q_nb : ndarray, shape (4,)
        True attitude quaternion.
    vel_n : ndarray, shape (3,)
        True NED velocity, m/s.
    lat, lon, alt : float
        True position, rad and m.

    Returns
    -------
    q_nb, vel_n, lat, lon, alt
        The navigator's initial state.

    Raises
    ------
    LinerrError
        An unknown name or a non-finite value.
    """
    e = dict.fromkeys(INITIAL_ERROR_NAMES, 0.0)
    for key, value in initial.items():
        if key not in e:
            raise LinerrError(f"initial[{key!r}] is not an initial error; allowed: {', '.join(e)}")
        v = float(value)
        if not math.isfinite(v):
            raise LinerrError(f"initial[{key!r}] = {value!r} is not allowed; it must be finite")
        e[key] = v
    d_eul = np.array([e["init.attitude.roll"], e["init.attitude.pitch"], e["init.attitude.yaw"]])
    if d_eul.any():
        eul = np.asarray(euler_from_quat(q_nb), dtype=float) + d_eul
        q_nb = np.asarray(quat_from_dcm(dcm_from_euler(eul)), dtype=float)
    vel = np.asarray(vel_n, dtype=float) + np.array(
        [e["init.velocity.north"], e["init.velocity.east"], -e["init.velocity.up"]]
    )
    R_N, R_E = earth.radii(lat)
    lat_new = lat + e["init.position.north"] / (float(R_N) + alt)
    lon_new = lon + e["init.position.east"] / ((float(R_E) + alt) * math.cos(lat))
    return q_nb, vel, lat_new, lon_new, alt + e["init.position.alt"]


@functools.lru_cache(maxsize=64)  # immutable in, immutable out; every run of an earth asks
def default_vertical(
    earth: EarthModel, tau: float = DEFAULT_VERTICAL_TIME_CONSTANT
) -> VerticalChannel:
    """Triple-pole vertical channel at ``-1/tau`` for the earth's equatorial Schuler frequency.

    Parameters
    ----------
    earth : EarthModel
    tau : float, optional
        Time constant, s (default :data:`DEFAULT_VERTICAL_TIME_CONSTANT`).

    Returns
    -------
    VerticalChannel
    """
    return VerticalChannel.from_time_constant(tau, float(earth.schuler_frequency(0.0, 0.0)))


def _check_algorithm(algorithm: str) -> int:
    if not isinstance(algorithm, str) or algorithm not in ALGORITHM_CODES:
        allowed = ", ".join(repr(a) for a in ALGORITHMS)
        raise LinerrError(f"algorithm = {algorithm!r} is not known; allowed: {allowed}")
    return ALGORITHM_CODES[algorithm]


def _ratio(high: float, low: float, what: str) -> int:
    if not (isinstance(low, int | float) and math.isfinite(low) and low > 0.0):
        raise LinerrError(f"{what} = {low!r} Hz is not allowed; it must be a positive number")
    r = high / low
    n = round(r)
    if n < 1 or abs(r - n) > _RATE_RTOL * max(r, 1.0):
        raise LinerrError(
            f"{what} = {low!r} Hz is not allowed; it must divide {high!r} Hz a whole number of "
            f"times (ratio {r:.6g})"
        )
    return int(n)


def loop_steps(
    sensor_rate: float, algorithm: str, nav_rate: float | None, output_rate: float
) -> tuple[int, int, float]:
    """Sensor samples per navigation cycle and navigation cycles per output.

    Parameters
    ----------
    sensor_rate : float
        Hz.
    algorithm : str
        One of :data:`ALGORITHMS` (its default navigation rate applies when ``nav_rate`` is None).
    nav_rate, output_rate : float
        Hz; each must divide the rate above it a whole number of times.

    Returns
    -------
    steps_per_nav, navs_per_output : int
    nav_rate : float
        The navigation rate used, Hz.

    Raises
    ------
    LinerrError
        A rate that is not positive or does not divide.
    """
    nr = DEFAULT_NAV_RATE[algorithm] if nav_rate is None else nav_rate
    nr = float(sensor_rate) if nr is None else float(nr)
    steps_per_nav = _ratio(float(sensor_rate), nr, "nav_rate")
    navs_per_output = _ratio(nr, output_rate, "output_rate")
    return steps_per_nav, navs_per_output, nr


def _source_names(sensor_set: Any) -> tuple[str, ...]:
    return tuple(str(s.name) for s in sensor_set.sources)


def _matches(selector: str, name: str) -> bool:
    from linerr.sensors import matches

    return selector in ("all", "*") or matches(name, selector)


def resolve_selection(
    sensor_set: Any,
    only: str | Sequence[str] | None = None,
    scale: float | Mapping[str, float] | None = None,
) -> tuple[tuple[str, ...], dict[str, float] | None]:
    """Check a source selection against a sensor set and expand it to full source names.

    Parameters
    ----------
    sensor_set : SensorSet
        Anything with ``.sources`` (each with a dotted ``.name``).
    only : str or sequence of str, optional
        Source names, dotted prefixes or wildcard patterns (``"gyro"``, ``"gyro.bias"``,
        ``"gyro.bias.x"``, ``"*.bias"``, ``"all"``) to switch on; default all.
    scale : float or mapping of str to float, optional
        A factor applied to every selected source (``0.5`` is "all at 50 %"), or prefix -> factor
        (longest matching prefix wins). Factors must be finite and >= 0.

    Returns
    -------
    names : tuple of str
        The selected full source names.
    scale : dict of str to float or None
        Full source name -> factor for the selected sources (None when no scaling).

    Raises
    ------
    LinerrError
        For a selector that names no source, or a negative / non-finite factor.
    """
    names = _source_names(sensor_set)
    if only is None:
        selectors: list[str] = ["all"]
    elif isinstance(only, str):
        selectors = [only]
    else:
        selectors = [str(s) for s in only]
    for sel in selectors:
        if not any(_matches(sel, n) for n in names):
            shown = ", ".join(names[:12]) + (", ..." if len(names) > 12 else "")
            raise LinerrError(
                f"sensor source {sel!r} does not exist in this sensor set; use a source name or "
                f"a dotted prefix of one (known: {shown})"
            )
    chosen = tuple(n for n in names if any(_matches(s, n) for s in selectors))
    if scale is None:
        return chosen, None
    if isinstance(scale, int | float):
        factors: dict[str, float] = {"all": float(scale)}
    else:
        factors = {str(k): float(v) for k, v in scale.items()}
    for key, f in factors.items():
        if not math.isfinite(f) or f < 0.0:
            raise LinerrError(
                f"scale[{key!r}] = {f!r} is not allowed; a scale factor must be finite and >= 0"
            )
        if not any(_matches(key, n) for n in names):
            raise LinerrError(
                f"scale key {key!r} names no sensor source; use a source name or a dotted prefix"
            )
    out: dict[str, float] = {}
    for n in chosen:
        best: tuple[int, float] | None = None
        for key, f in factors.items():
            if _matches(key, n):
                rank = -1 if key in ("all", "*") else len(key)
                if best is None or rank > best[0]:
                    best = (rank, f)
        out[n] = 1.0 if best is None else best[1]
    return chosen, out


def _is_ideal(sensor_set: Any) -> bool:
    if sensor_set is None:
        return True
    if isinstance(sensor_set, str):
        return sensor_set.strip().lower() == "ideal"
    if isinstance(sensor_set, Mapping):
        sensor_set = _load_sensor_set(dict(sensor_set))
    sources = getattr(sensor_set, "sources", None)
    if sources is None:
        raise LinerrError(
            f"sensor_set = {sensor_set!r} is not allowed; give a SensorSet, a set name or a "
            "[sensors] table"
        )
    return len(sources) == 0


def _load_sensor_set(sensor_set: Any) -> Any:
    if isinstance(sensor_set, str | Mapping):
        from linerr.sensors import load_sensor_set

        return load_sensor_set(sensor_set)
    return sensor_set


def _as_rng(rng: np.random.Generator | int | None) -> np.random.Generator | None:
    if rng is None or isinstance(rng, np.random.Generator):
        return rng
    if isinstance(rng, int | np.integer):
        return np.random.default_rng(int(rng))
    raise LinerrError(f"rng = {rng!r} is not allowed; give a numpy Generator or an integer seed")


def prepare_draw(
    sensor_set: Any,
    *,
    mode: str = "deterministic",
    rng: np.random.Generator | None = None,
    only: str | Sequence[str] | None = None,
    scale: float | Mapping[str, float] | None = None,
) -> tuple[Any, tuple[str, ...]]:
    """Validate a selection and make the sensors' draw for it.

    Returns
    -------
    draw : Draw
        From ``linerr.sensors.make_draw``.
    names : tuple of str
        The selected source names.
    """
    from linerr.sensors import make_draw

    if mode not in ("deterministic", "random"):
        raise LinerrError(f"mode = {mode!r} is not allowed; use 'deterministic' or 'random'")
    names, factors = resolve_selection(sensor_set, only, scale)
    # every source selected: the draw needs no pattern matching (the same values)
    chosen = None if names == _source_names(sensor_set) else list(names)
    draw = make_draw(sensor_set, mode=mode, rng=rng, only=chosen, scale=factors)
    return draw, names


def simulate(
    trajectory: TrajectoryLike,
    sensor_set: Any = None,
    draw: Any = None,
    *,
    algorithm: str = "thesis",
    rng: np.random.Generator | int | None = None,
    output_rate: float = 1.0,
    nav_rate: float | None = None,
    vertical: VerticalChannel | None = None,
    only: str | Sequence[str] | None = None,
    scale: float | Mapping[str, float] | None = None,
    mode: str = "deterministic",
    baro: BaroErrors | None = None,
    structure: Any = None,
    alignment: Any = None,
    initial: Mapping[str, float] | None = None,
    gravity: Any = None,
    truth: TruthSamples | None = None,
) -> SimulationResult:
    """Run the nonlinear strapdown navigator along a trajectory.

    Parameters
    ----------
    trajectory : Trajectory
        Truth and exact increments (``linerr.profile.generate_trajectory``).
    sensor_set : SensorSet, str, dict or None
        Sensor errors; ``None`` or ``"ideal"`` gives ideal sensors (exact increments).
    draw : Draw, optional
        Values of the constant terms and the noise switches (``linerr.sensors.make_draw``); made
        from ``mode``, ``rng``, ``only`` and ``scale`` when omitted.
    algorithm : {"thesis", "exact", "thesis-literal"}
        ``"thesis"``: Reynolds's 50 Hz third-order quaternion / 5 Hz LVWA mechanization (with a
        two-sample coning term); ``"thesis-literal"``: the same without coning term;
        ``"exact"``: high-order coning / sculling (cubic fit, one-sample look-ahead) and exact
        quaternion, navigation loop at every sample.
    rng : numpy.random.Generator or int, optional
        Random source for random draws and noise terms (an int is a seed).
    output_rate : float
        Output rate, Hz; must divide the navigation rate.
    nav_rate : float, optional
        Low-speed loop rate, Hz; default 5 Hz for ``thesis``, the sensor rate for ``exact``.
        Must divide the sensor rate.
    vertical : VerticalChannel, optional
        Vertical-channel gains; default :func:`default_vertical` (tau = 100 s).
    only : str or sequence of str, optional
        Source names or prefixes to switch on (default all).
    scale : float or mapping, optional
        Factor on every selected source, or prefix -> factor (``0.5`` = "all at 50 %").
    mode : {"deterministic", "random"}
        Constant terms at their tolerance (deterministic) or drawn (random).
    baro : BaroErrors, optional
        Errors of the reference altitude (:mod:`linerr.baro`: bias, scale factor with altitude,
        first-order lag, white noise); default none (the reference is the true altitude).
    structure : StructuralModel or SensorIncrements, optional
        Structural bending sensed by the instruments (``linerr.structure``): anything with
        ``sensed_increments(trajectory) -> (delta_theta, delta_v)``. The bending is added to the
        exact increments before the sensor models; truth stays the rigid body. Default None
        (rigid instruments; results unchanged).
    alignment : linerr.alignment.Alignment, optional
        A ``stationary`` alignment runs first: the vehicle at rest at the start point, its
        increments (:func:`linerr.nav.align.stationary_phase_increments`) and the flight's go
        through the sensor models as one stream (one draw; quantizer remainders, lags, noise and
        bias instabilities continuous), and the navigator starts from the attitude estimated on
        the stationary part (:func:`linerr.nav.align.attitude_from_alignment`).
        ``truth`` and ``given`` change nothing here (a ``given`` alignment's errors are passed
        as ``initial``). Default None: start at truth.
    initial : mapping of str to float, optional
        Initial navigation errors (SI) by ``init.*`` source name (``init.attitude.roll`` /
        ``pitch`` / ``yaw``: Euler-angle errors, rad; ``init.velocity.north`` / ``east`` /
        ``up``: m/s; ``init.position.north`` / ``east``: ground distance, m;
        ``init.position.alt``: m), on top of any alignment.
    gravity : GravityDisturbance, optional
        Gravity anomaly and deflection of the vertical (:mod:`linerr.gravity`): one random draw
        along the ground track (needs ``rng``; (N, 3) standard normals drawn after the sensors'
        draw), in the truth: the accelerometers sense it, the navigator's normal-gravity model
        misses it. Default None (results unchanged).
    truth : TruthSamples, optional
        The trajectory's truth at the navigator's epochs (:func:`linerr.nav.truth.truth_samples`
        of this trajectory and these rates), for many runs along one trajectory; default taken
        here. The results are the same either way.

    Returns
    -------
    SimulationResult
        Errors (navigation minus truth) at ``time = k / output_rate``.

    Raises
    ------
    LinerrError
        Unknown algorithm, source or mode; negative scale factor; rates that do not divide.

    Notes
    -----
    The accelerometer models run on a second thread beside the gyros' (the numbers do not
    change: every random number is drawn first). A Monte Carlo's runs do not
    (:func:`prepare_run`): its processes already fill the cores.
    """
    run = prepare_run(
        trajectory,
        sensor_set,
        draw,
        algorithm=algorithm,
        rng=rng,
        output_rate=output_rate,
        nav_rate=nav_rate,
        vertical=vertical,
        only=only,
        scale=scale,
        mode=mode,
        baro=baro,
        structure=structure,
        alignment=alignment,
        initial=initial,
        gravity=gravity,
        truth=truth,
        out=None if _is_ideal(sensor_set) else _scratch_rows(trajectory),
        parallel=True,
    )
    return finish_run(run, navigate([run.nav])[0])


def _scratch_rows(trajectory: TrajectoryLike) -> tuple[FloatArray, FloatArray]:
    """This thread's scratch arrays for one run's measured increments (they live only until
    :func:`simulate` returns: the result keeps the errors, not the increments)."""
    shape = (int(np.shape(trajectory.delta_theta)[0]), 3)
    return thread_buffer("measured delta_theta", shape), thread_buffer("measured delta_v", shape)


@dataclass(frozen=True)
class PreparedRun:
    """One run ready to navigate: its navigator inputs and what its result reports.

    Attributes
    ----------
    nav : NavigatorInputs
        Increments, initial state, reference altitude and the shared settings
        (:func:`linerr.nav.lanes.navigate`).
    truth : TruthSamples
        The trajectory's truth at the navigator's epochs.
    earth : EarthModel
    algorithm : str
    sensor_rate, nav_rate, output_rate : float
        Hz.
    sources : tuple of str
        The sources that are on.
    vertical : VerticalChannel
    """

    nav: NavigatorInputs
    truth: TruthSamples
    earth: EarthModel
    algorithm: str
    sensor_rate: float
    nav_rate: float
    output_rate: float
    sources: tuple[str, ...]
    vertical: VerticalChannel


def prepare_run(
    trajectory: TrajectoryLike,
    sensor_set: Any = None,
    draw: Any = None,
    *,
    algorithm: str = "thesis",
    rng: np.random.Generator | int | None = None,
    output_rate: float = 1.0,
    nav_rate: float | None = None,
    vertical: VerticalChannel | None = None,
    only: str | Sequence[str] | None = None,
    scale: float | Mapping[str, float] | None = None,
    mode: str = "deterministic",
    baro: BaroErrors | None = None,
    structure: Any = None,
    alignment: Any = None,
    initial: Mapping[str, float] | None = None,
    gravity: Any = None,
    truth: TruthSamples | None = None,
    out: tuple[FloatArray, FloatArray] | None = None,
    parallel: bool = False,
) -> PreparedRun:
    """Everything of :func:`simulate` before the navigator: draw, corrupt, initial state.

    Parameters
    ----------
    trajectory, sensor_set, draw, algorithm, rng, output_rate, nav_rate
        As in :func:`simulate`; the random numbers are drawn in the same order.
    vertical, only, scale, mode, baro, structure, alignment, initial, gravity, truth
        As in :func:`simulate`.
    out : (ndarray, ndarray), optional
        Writable C-contiguous (N, 3) arrays for the run's measured increments, e.g. a row of
        a :class:`linerr.nav.lanes.LaneBlock` (:meth:`~linerr.nav.lanes.LaneBlock.row`): the
        sensor models write into them, and the run can navigate with the block's other runs.
    parallel : bool
        The accelerometer models on a second thread beside the gyros'
        (:func:`linerr.sensors.corrupt_increments`); :func:`simulate` does, a Monte Carlo does
        not (its processes fill the cores). The numbers are the same.

    Returns
    -------
    PreparedRun
        :func:`finish_run` of it and its :func:`linerr.nav.lanes.navigate` states is the
        :func:`simulate` result.

    Raises
    ------
    LinerrError
        As :func:`simulate`.
    """
    code = _check_algorithm(algorithm)
    gen = _as_rng(rng)
    dt = 1.0 / float(trajectory.sensor_rate)
    sensor_rate = float(trajectory.sensor_rate)
    steps_per_nav, navs_per_output, nr = loop_steps(sensor_rate, algorithm, nav_rate, output_rate)
    if truth is None:
        truth = cached_truth_samples(trajectory, steps_per_nav, navs_per_output)
    truth.check_matches(int(np.shape(trajectory.delta_theta)[0]), steps_per_nav, navs_per_output)

    dtheta = np.ascontiguousarray(trajectory.delta_theta, dtype=float)
    dv = np.ascontiguousarray(trajectory.delta_v, dtype=float)
    if structure is not None:
        dtheta, dv = structure.sensed_increments(trajectory)
        dtheta = np.ascontiguousarray(dtheta, dtype=float)
        dv = np.ascontiguousarray(dv, dtype=float)
    names: tuple[str, ...] = ()
    sset = None
    ideal = _is_ideal(sensor_set)
    if not ideal:
        sset = _load_sensor_set(sensor_set)
        if draw is None:
            draw, names = prepare_draw(sset, mode=mode, rng=gen, only=only, scale=scale)
        else:
            names = tuple(n for n in _source_names(sset) if n in draw.enabled)
    dg_n = None
    if gravity is not None and gravity.active_sources:
        from linerr.gravity import disturbed_increments, sample_disturbance

        if gen is None:
            raise LinerrError("gravity= needs rng= (a numpy Generator or a seed)")
        dg_n = sample_disturbance(trajectory, gravity, gen)
        dv = np.ascontiguousarray(disturbed_increments(trajectory, dv, dg_n), dtype=float)
        names = (*names, *gravity.active_sources)
    aligning = alignment is not None and alignment.mode == "stationary"
    dth_align = dv_align = None
    if aligning:
        # the INS runs through its alignment into the flight: one sensor stream, so the
        # quantizer remainders, the lags and the bias instabilities carry over
        from linerr.nav.align import stationary_phase_increments

        dth_align, dv_align = stationary_phase_increments(
            trajectory, alignment, None if dg_n is None else dg_n[0]
        )
    if not ideal:
        from linerr.sensors import corrupt_increments

        assert sset is not None
        if dth_align is not None and dv_align is not None:
            n_align = len(dth_align)
            th_all, v_all = corrupt_increments(
                np.concatenate([dth_align, dtheta]),
                np.concatenate([dv_align, dv]),
                dt,
                sset,
                draw,
                gen,
                parallel=parallel,
            )
            dth_align, dv_align = th_all[:n_align], v_all[:n_align]
            dtheta, dv = th_all[n_align:], v_all[n_align:]
        else:
            dtheta, dv = corrupt_increments(
                dtheta, dv, dt, sset, draw, gen, out=out, parallel=parallel
            )
        dtheta = np.ascontiguousarray(dtheta, dtype=float)
        dv = np.ascontiguousarray(dv, dtype=float)
    elif only is not None or scale is not None:
        raise LinerrError("only= / scale= need a sensor set; ideal sensors have no error sources")

    earth = trajectory.earth
    vc = default_vertical(earth) if vertical is None else vertical
    h_ref = _reference_altitude(trajectory, truth, baro, steps_per_nav * dt, gen)
    aligned = None
    if dth_align is not None and dv_align is not None:
        from linerr.nav.align import attitude_from_alignment

        aligned = attitude_from_alignment(trajectory, alignment, dth_align, dv_align)
    q0, v0, C0, alt0 = _initial_state(trajectory, aligned, initial)

    nav = NavigatorInputs(
        dtheta=_into(dtheta, None if out is None else out[0]),
        dv=_into(dv, None if out is None else out[1]),
        q0=q0,
        v0=v0,
        C0=C0,
        alt0=alt0,
        h_ref=h_ref,
        shared=(
            dt,
            steps_per_nav,
            navs_per_output,
            code,
            pack_earth(earth),
            np.array([vc.k1, vc.k2, vc.k3]),
        ),
    )
    return PreparedRun(
        nav=nav,
        truth=truth,
        earth=earth,
        algorithm=algorithm,
        sensor_rate=sensor_rate,
        nav_rate=nr,
        output_rate=float(output_rate),
        sources=names,
        vertical=vc,
    )


def _reference_altitude(
    trajectory: TrajectoryLike,
    truth: TruthSamples,
    baro: BaroErrors | None,
    period: float,
    gen: np.random.Generator | None,
) -> FloatArray:
    """The vertical channel's reference altitude at every navigation epoch (m): the truth's, or
    the baro's with its errors (its white noise drawn from ``gen``); ``period`` the navigation
    cycle, s."""
    h_ref = np.array(truth.alt_nav)  # a writable copy: one array type for the kernel
    if baro is None:
        return h_ref
    climb0 = -float(np.asarray(trajectory.vel_n, dtype=float)[0, 2])
    h_ref = corrupted_reference(h_ref, climb0, period, baro)
    if baro.noise > 0.0:
        if gen is None:
            raise LinerrError("baro.noise > 0 needs rng= (a numpy Generator or a seed)")
        h_ref = h_ref + baro.noise * gen.standard_normal(h_ref.shape)
    return h_ref


def _initial_state(
    trajectory: TrajectoryLike, aligned: Any, initial: Mapping[str, float] | None
) -> tuple[FloatArray, FloatArray, FloatArray, float]:
    """The navigator's initial ``q_cb``, c-frame velocity (m/s), ``C_e_c`` and altitude (m):
    the truth at the start, with the attitude a stationary alignment estimated (``aligned``,
    its ``C_n_b``, or None) and the ``initial`` errors on top."""
    alpha0 = float(trajectory.wander[0])
    lat0 = float(trajectory.lat[0])
    lon0 = float(trajectory.lon[0])
    q_cn = np.array([math.cos(0.5 * alpha0), 0.0, 0.0, -math.sin(0.5 * alpha0)])
    q_nb0 = np.asarray(trajectory.quat_nb[0], dtype=float)
    if aligned is not None:
        q_nb0 = np.asarray(quat_from_dcm(aligned), dtype=float)
    vel0 = np.asarray(trajectory.vel_n[0], dtype=float)
    alt0 = float(trajectory.alt[0])
    if initial:
        q_nb0, vel0, lat0, lon0, alt0 = apply_initial_errors(
            initial, trajectory.earth, q_nb0, vel0, lat0, lon0, alt0
        )
    q0 = np.asarray(quat_multiply(q_cn, q_nb0))
    q0 = q0 / np.linalg.norm(q0)
    v0 = np.ascontiguousarray(np.asarray(frames_C_n_c(alpha0)).T @ vel0)
    C0 = np.ascontiguousarray(frames_C_e_c(lat0, lon0, alpha0), dtype=float)
    return q0, v0, C0, alt0


def _into(x: FloatArray, row: FloatArray | None) -> FloatArray:
    """``x`` in ``row`` (copied unless the sensor models wrote it there), or ``x``."""
    if row is None:
        return x
    if x.ctypes.data != row.ctypes.data:
        if row.shape != x.shape:
            raise LinerrError(f"out: rows of shape {row.shape} for increments of shape {x.shape}")
        row[...] = x
    return row


def finish_run(run: PreparedRun, states: NavigatorStates) -> SimulationResult:
    """The result of a prepared run from its navigator states (:func:`navigate`).

    Parameters
    ----------
    run : PreparedRun
        From :func:`prepare_run`.
    states : NavigatorStates
        Its navigator states at the output epochs.

    Returns
    -------
    SimulationResult
        As :func:`simulate` returns it.

    Raises
    ------
    LinerrError
        A navigator state that fails a health check (:mod:`linerr.health`).
    """
    truth, earth = run.truth, run.earth
    time_s = np.asarray(truth.index * run.nav.shared[0], dtype=np.float64)
    errors, nav = navigation_errors(truth, earth, states, time_s)
    return SimulationResult(
        time_s=time_s,
        errors=errors,
        algorithm=run.algorithm,
        sensor_rate=run.sensor_rate,
        nav_rate=run.nav_rate,
        output_rate=run.output_rate,
        sources=run.sources,
        vertical=run.vertical,
        truth_lat=truth.lat,
        truth_alt=truth.alt,
        earth=earth,
        nav=nav,
    )


def navigation_errors(
    truth: TruthSamples, earth: EarthModel, states: NavigatorStates, time_s: FloatArray
) -> tuple[dict[str, FloatArray], dict[str, FloatArray]]:
    """Navigation minus truth, epoch by epoch (every operation is per epoch).

    Parameters
    ----------
    truth : TruthSamples
        The truth at the same epochs.
    earth : EarthModel
    states : NavigatorStates
        The navigator at those epochs.
    time_s : ndarray, shape (n,)
        Their times, s (named in a health-check error).

    Returns
    -------
    errors : dict of str to ndarray
        The :data:`linerr.nav.result.OUTPUT_NAMES` errors (SI: rad, m/s, m).
    nav : dict of str to ndarray
        The navigator's ``lat``, ``lon``, ``alt``, ``wander``, ``vel_n``, ``euler``.

    Raises
    ------
    LinerrError
        A navigator state that is not finite, or a quaternion / DCM that is not unit /
        orthonormal (:mod:`linerr.health`).
    """
    q_out, v_out, C_out, h_out = states.q_cb, states.v_c, states.C_e_c, states.alt
    err, nav_rows, special = kernel("compare_kernel")(
        q_out,
        v_out,
        C_out,
        h_out,
        truth.lat,
        truth.lon,
        truth.alt,
        truth.vel_n,
        truth.euler,
        truth.quat_nb,
        truth.r_ecef,
        truth.C_e_n,
        float(earth.a),
        float(earth.e2),
    )
    if special:
        # a state the health checks must look at (they raise), or a pole, gimbal lock or a
        # 180-deg attitude error: the general composition
        _check_states(states, time_s)
        return _navigation_errors_numpy(truth, earth, states)
    # the kernel screened q, v and h; the position DCM's check is a compiled pass of its own
    check_dcm(C_out, "navigator position DCM C_e_c", time_s)
    errors = {name: err[i] for i, name in enumerate(OUTPUT_NAMES)}
    nav = {
        "lat": nav_rows[0],
        "lon": nav_rows[1],
        "alt": h_out,
        "wander": nav_rows[2],
        "vel_n": nav_rows[3:6].T,
        "euler": nav_rows[6:9].T,
    }
    return errors, nav


def _check_states(states: NavigatorStates, time_s: FloatArray) -> None:
    """The health checks of the navigator's state (:mod:`linerr.health`), in order."""
    check_unit_quaternion(states.q_cb, "navigator quaternion q_cb", time_s)
    check_dcm(states.C_e_c, "navigator position DCM C_e_c", time_s)
    check_finite(states.v_c, "navigator velocity v_c", time_s)
    check_finite(states.alt, "navigator altitude", time_s)


def _navigation_errors_numpy(
    truth: TruthSamples, earth: EarthModel, states: NavigatorStates
) -> tuple[dict[str, FloatArray], dict[str, FloatArray]]:
    """:func:`navigation_errors` composed from the numpy functions of linerr.frames,
    linerr.attitude and linerr.earth (every case; the reference of the compiled comparison)."""
    q_out, v_out, C_out, h_out = states.q_cb, states.v_c, states.C_e_c, states.alt
    lat, lon, alpha = lat_lon_wander_from_C_e_c(C_out)
    # the navigator's body-to-NED attitude relative to its own computed local-level frame
    # (computed position and wander angle): q_nb(nav) = q_nc(alpha) (x) q_cb, the rotation
    # C_n_c(alpha) C_c_b without a stack of 3x3 matrix products
    half = 0.5 * np.asarray(alpha, dtype=float)
    q_nc = np.stack([np.cos(half), np.zeros_like(half), np.zeros_like(half), np.sin(half)], -1)
    q_nav = np.asarray(quat_multiply(q_nc, q_out))
    euler = np.asarray(euler_from_quat(q_nav))
    vel_n = np.einsum("nij,nj->ni", np.asarray(frames_C_n_c(alpha)), v_out)

    t_lat, t_lon, t_alt = truth.lat, truth.lon, truth.alt
    t_vel, t_eul = truth.vel_n, truth.euler

    d_eul = np.asarray(wrap_angle(euler - t_eul))
    # Euler errors are singular at pitch 90 deg: NaN where the truth |pitch| is above the limit
    d_eul[np.abs(t_eul[:, 1]) > EULER_PITCH_LIMIT, :] = np.nan
    # attitude-error vector in NED, C_n_b(nav) = (I - [phi x]) C_n_b(true): phi is the rotation
    # vector of C_n_b(true) C_n_b(nav)^T, as its Euler outputs relative to the computed frame
    # (by quaternions: q_err = q_nb(true) (x) conj(q_nb(nav)); the same rotation as
    # C_n_b(true) C_n_b(nav)^T without a matrix-to-quaternion conversion)
    q_true = truth.quat_nb
    att = np.asarray(rotvec_from_quat(quat_multiply(q_true, quat_conjugate(q_nav))))
    d_vel = vel_n - t_vel
    d_lat = lat - t_lat
    d_lon = np.asarray(wrap_angle(lon - t_lon))
    d_alt = h_out - t_alt
    # pole-safe ground-distance position error (linerr.nav.polesafe); equals
    # ((R_N + h) d_lat, (R_E + h) cos(lat) d_lon) to first order away from the poles
    north_m, east_m = ground_position_error_from_ecef(
        earth, lat, lon, h_out, truth.r_ecef, truth.C_e_n
    )
    errors = {
        "roll": d_eul[:, 0],
        "pitch": d_eul[:, 1],
        "yaw": d_eul[:, 2],
        "v_north": d_vel[:, 0],
        "v_east": d_vel[:, 1],
        "v_up": -d_vel[:, 2],
        "lat": d_lat,
        "lon": d_lon,
        "alt": d_alt,
        "horizontal_position": np.hypot(north_m, east_m),
        "att_n": att[:, 0],
        "att_e": att[:, 1],
        "att_d": att[:, 2],
    }
    nav = {
        "lat": lat,
        "lon": lon,
        "alt": h_out,
        "wander": alpha,
        "vel_n": vel_n,
        "euler": euler,
    }
    return errors, nav
