"""Analytic cases: closed-form stationary responses run through the linear model and the simulator.

All cases use a vehicle at rest, level, heading north, at latitude 0 on a non-rotating copy of
the thesis sphere (R0 = 20,860,000 ft, g0 = 32.1725 ft/s^2), where the textbook formulas hold
exactly to first order (``ws = sqrt(g/R)``):

* ``accel_bias_level``: north accelerometer bias b (50 ug): north error ``(b/ws^2)(1 - cos ws t)``
  and north velocity error ``(b/ws) sin ws t``;
* ``schuler_period``: the period of that oscillation from the zero crossings of the velocity
  error, against ``2 pi / ws`` (84.3 min);
* ``gyro_bias_level``: north gyro bias eps (0.01 deg/hr): east error ``R eps (t - sin(ws t)/ws)``;
* ``random_walk``: vertical gyro random walk N (0.005 deg/sqrt(hr)): yaw one-sigma ``N sqrt(t)``;
  the linear covariance against the formula, and a Monte Carlo of the simulator against it with
  the chi-square band of :mod:`linerr.validate.montecarlo`.

The scored figure of a deterministic case is ``max |y - y_formula| / max |y_formula|`` over two
Schuler periods, for the linear model (tolerance 1e-6: its constant-input integration is exact)
and for the simulator (tolerance 1e-3: the thesis algorithm's 5 Hz position loop); nonlinear
responses are run minus ideal run, as elsewhere.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from linerr.validate.montecarlo import simultaneous_critical, variance_statistic

__all__ = [
    "AnalyticResult",
    "StationaryTrajectory",
    "run_analytic_cases",
    "stationary_trajectory",
]

FloatArray = NDArray[np.float64]

LINEAR_TOL = 1e-6  # relative to the peak of the formula (1)
NONLINEAR_TOL = 1e-3  # relative to the peak of the formula (1)
MC_SIMULTANEOUS = 1.0  # max |z| over the 99 % simultaneous critical value (1)
DEG_HR = np.pi / 180.0 / 3600.0  # rad/s per deg/hr


@dataclass(frozen=True)
class StationaryTrajectory:
    """A vehicle at rest (the fields of ``linerr.profile.Trajectory`` the analyses read)."""

    earth: Any
    sensor_rate: float
    time: FloatArray
    lat: FloatArray
    lon: FloatArray
    alt: FloatArray
    wander: FloatArray
    vel_n: FloatArray
    quat_nb: FloatArray
    euler: FloatArray
    omega_ib_b: FloatArray
    f_b: FloatArray
    delta_theta: FloatArray
    delta_v: FloatArray

    @property
    def dt(self) -> float:
        """Sensor interval, s."""
        return 1.0 / self.sensor_rate


def stationary_trajectory(
    earth: Any, *, duration: float, sensor_rate: float = 50.0, lat: float = 0.0
) -> StationaryTrajectory:
    """Level vehicle at rest heading north: ``w_ib^b = w_ie^n``, ``f^b = -g^n``.

    Parameters
    ----------
    earth : EarthModel
    duration : float
        s.
    sensor_rate : float
        Hz.
    lat : float
        rad.

    Returns
    -------
    StationaryTrajectory
    """
    from linerr.attitude import quat_from_euler

    n = round(duration * sensor_rate)
    dt = 1.0 / sensor_rate
    t = np.arange(n + 1, dtype=np.float64) * dt
    w = earth.rate * np.array([np.cos(lat), 0.0, -np.sin(lat)])
    f = -np.asarray(earth.gravity_n(lat, 0.0), dtype=float)
    ones = np.ones(n + 1)
    e0 = np.zeros(3)
    return StationaryTrajectory(
        earth=earth,
        sensor_rate=float(sensor_rate),
        time=t,
        lat=lat * ones,
        lon=0.0 * ones,
        alt=0.0 * ones,
        wander=0.0 * ones,
        vel_n=np.zeros((n + 1, 3)),
        quat_nb=np.tile(np.asarray(quat_from_euler(e0)), (n + 1, 1)),
        euler=np.zeros((n + 1, 3)),
        omega_ib_b=np.tile(w, (n + 1, 1)),
        f_b=np.tile(f, (n + 1, 1)),
        delta_theta=np.tile(w * dt, (n, 1)),
        delta_v=np.tile(f * dt, (n, 1)),
    )


@dataclass(frozen=True)
class AnalyticResult:
    """One analytic case.

    Attributes
    ----------
    name, description, formula : str
    output : str
        The compared output (lat / lon as ground distance, m).
    linear_error, nonlinear_error : float
        Relative error against the formula (for ``random_walk`` the nonlinear figure is the
        Monte Carlo's ``max |z|`` over its 99 % simultaneous critical value,
        :mod:`linerr.validate.montecarlo`; for ``schuler_period`` the relative period errors).
    linear_tol, nonlinear_tol : float
        Their tolerances (for ``random_walk`` the nonlinear one is 1).
    expected : float
        A headline number of the formula (peak, period in s, sigma at the end).
    passed : bool
    time, formula_values, linear_values, nonlinear_values : ndarray
        Histories for the figure (SI).
    """

    name: str
    description: str
    formula: str
    output: str
    linear_error: float
    nonlinear_error: float
    linear_tol: float
    nonlinear_tol: float
    expected: float
    passed: bool
    time: FloatArray
    formula_values: FloatArray
    linear_values: FloatArray
    nonlinear_values: FloatArray

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary (no histories)."""
        return {
            "name": self.name,
            "description": self.description,
            "formula": self.formula,
            "output": self.output,
            "expected": self.expected,
            "linear_error": self.linear_error,
            "nonlinear_error": self.nonlinear_error,
            "linear_tol": self.linear_tol,
            "nonlinear_tol": self.nonlinear_tol,
            "passed": self.passed,
        }


def _rel(y: FloatArray, ref: FloatArray) -> float:
    return float(np.max(np.abs(y - ref)) / np.max(np.abs(ref)))


def _period(t: FloatArray, x: FloatArray) -> float:
    s = np.sign(x[1:])
    idx = np.nonzero(s[1:] * s[:-1] < 0)[0] + 1
    tc = t[idx] - x[idx] * (t[idx + 1] - t[idx]) / (x[idx + 1] - x[idx])
    return float(2.0 * np.mean(np.diff(tc)))


def run_analytic_cases(
    *,
    n_runs: int = 200,
    seed: int | None = 1,
    workers: int = 2,
    sensor_rate: float = 50.0,
    progress: Callable[[str], None] | None = None,
) -> list[AnalyticResult]:
    """Run the analytic cases.

    Parameters
    ----------
    n_runs : int
        Monte Carlo runs of the random-walk case (>= 2).
    seed : int or None
        Its root seed.
    workers : int
        Processes of the Monte Carlo.
    sensor_rate : float
        Hz.
    progress : callable, optional
        Called with the case name before each case.

    Returns
    -------
    list of AnalyticResult
    """
    from linerr.earth import THESIS_EARTH
    from linerr.nav import monte_carlo, simulate
    from linerr.propagate import error_budget
    from linerr.sensors import load_sensor_set
    from linerr.validate.cases import difference, nonlinear_outputs

    def note(name: str) -> None:
        if progress is not None:
            progress(name)

    E0 = dataclasses.replace(THESIS_EARTH, name="thesis-nonrotating", rate=0.0)
    ws = float(E0.schuler_frequency(0.0, 0.0))
    R = float(E0.a)
    T = 2.0 * np.pi / ws
    tr = stationary_trajectory(E0, duration=2.0 * T, sensor_rate=sensor_rate)
    ideal = nonlinear_outputs(simulate(tr, None))
    out: list[AnalyticResult] = []

    def linear_and_nonlinear(raw: dict[str, Any]) -> tuple[Any, dict, dict, FloatArray]:
        ss = load_sensor_set(raw)
        bud = error_budget(tr, ss)
        res = simulate(tr, ss)
        nl = difference(nonlinear_outputs(res), ideal)
        n = len(res.time_s)
        lin = bud.responses.combine()
        lin_o = {k: np.asarray(v)[:n] for k, v in lin.items()}
        return bud, lin_o, nl, np.asarray(res.time_s)

    note("accel_bias_level")
    b = 50e-6 * 9.80665  # m/s^2
    _, lin, nl, t = linear_and_nonlinear({"name": "analytic", "accel": {"bias": {"x": "50 ug"}}})
    pred = b / ws**2 * (1.0 - np.cos(ws * t))
    el, en = _rel(lin["north"], pred), _rel(nl["lat"], pred)
    out.append(
        AnalyticResult(
            "accel_bias_level",
            "north accelerometer bias 50 ug, at rest, no earth rate: north position error",
            "(b/ws^2)(1 - cos ws t)",
            "lat",
            el,
            en,
            LINEAR_TOL,
            NONLINEAR_TOL,
            float(2.0 * b / ws**2),
            el <= LINEAR_TOL and en <= NONLINEAR_TOL,
            t,
            pred,
            lin["north"],
            nl["lat"],
        )
    )
    note("schuler_period")
    vpred = b / ws * np.sin(ws * t)
    pl, pn = _period(t, lin["v_north"]), _period(t, nl["v_north"])
    el, en = abs(pl / T - 1.0), abs(pn / T - 1.0)
    out.append(
        AnalyticResult(
            "schuler_period",
            "period of the north-velocity oscillation from its zero crossings",
            "2 pi / ws = 2 pi sqrt(R/g)",
            "v_north",
            el,
            en,
            NONLINEAR_TOL,
            NONLINEAR_TOL,
            float(T),
            el <= NONLINEAR_TOL and en <= NONLINEAR_TOL,
            t,
            vpred,
            lin["v_north"],
            nl["v_north"],
        )
    )
    note("gyro_bias_level")
    eps = 0.01 * DEG_HR
    _, lin, nl, t = linear_and_nonlinear(
        {"name": "analytic", "gyro": {"bias": {"x": "0.01 deg/hr"}}}
    )
    pred = R * eps * (t - np.sin(ws * t) / ws)
    el, en = _rel(lin["east"], pred), _rel(nl["lon"], pred)
    out.append(
        AnalyticResult(
            "gyro_bias_level",
            "north gyro bias 0.01 deg/hr, at rest, no earth rate: east position error",
            "R eps (t - sin(ws t)/ws)",
            "lon",
            el,
            en,
            LINEAR_TOL,
            NONLINEAR_TOL,
            float(np.max(np.abs(pred))),
            el <= LINEAR_TOL and en <= NONLINEAR_TOL,
            t,
            pred,
            lin["east"],
            nl["lon"],
        )
    )
    note("random_walk")
    arw = 0.005 * np.pi / 180.0 / 60.0  # rad/sqrt(s)
    tr_rw = stationary_trajectory(E0, duration=900.0, sensor_rate=sensor_rate)
    ss = load_sensor_set({"name": "analytic", "gyro": {"random_walk": {"z": "0.005 deg/sqrt(hr)"}}})
    bud = error_budget(tr_rw, ss)
    mc = monte_carlo(tr_rw, ss, int(n_runs), seed=seed, workers=workers)
    t = np.asarray(mc.time_s)
    pred = arw * np.sqrt(t)
    sl = np.asarray(bud.covariance.sigma()["yaw"])[: t.size]
    s = mc.std["yaw"]
    m = t >= 10.0
    el = float(np.max(np.abs(sl[m] / pred[m] - 1.0)))
    z, _, cols = variance_statistic(np.asarray(mc.histories["yaw"], dtype=float), pred, m)
    frac = float(np.nanmax(np.abs(z[m]))) / simultaneous_critical([cols], 0.99)
    out.append(
        AnalyticResult(
            "random_walk",
            f"vertical gyro random walk 0.005 deg/sqrt(hr), at rest: yaw one-sigma; linear "
            f"covariance and a {n_runs}-run simulator Monte Carlo (max |z| of the sample "
            "variance over the formula's, t >= 10 s, over the 99 % simultaneous critical value: "
            "linerr.validate.montecarlo)",
            "N sqrt(t)",
            "yaw",
            el,
            frac,
            LINEAR_TOL,
            MC_SIMULTANEOUS,
            float(pred[-1]),
            el <= LINEAR_TOL and frac <= MC_SIMULTANEOUS,
            t,
            pred,
            sl,
            s,
        )
    )
    return out
