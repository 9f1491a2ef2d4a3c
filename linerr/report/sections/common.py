"""Helpers every report section shares: line styles, term groups and their titles, report
instants, spec bounds, peak / NRMS metrics, Monte Carlo histories in report units, verdict words.

Nothing here names a particular sensor term: groups come from the sensor set's sources, so a new
term (a Gauss-Markov bias, a gravity term) appears in every section without a change here.
"""

from __future__ import annotations

import html
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from linerr.report.context import OUT9, report_unit

__all__ = [
    "ALL",
    "BUDGET_OUTPUTS",
    "IDEAL",
    "LIN",
    "NONLIN",
    "SCHULER_PERIOD_S",
    "SIGMA",
    "chosen_times",
    "deterministic_selection",
    "esc",
    "group_title",
    "limit_bounds",
    "margin_words",
    "mc_hist",
    "mc_report",
    "nrms",
    "peak",
    "sensor_title",
    "term_groups",
    "unit_map",
]

FloatArray = NDArray[np.float64]

SCHULER_PERIOD_S = 84.0 * 60.0
"""The thesis's one-Schuler-period run length, s."""

NONLIN = {"color": "#1f4e79", "lw": 1.6}
LIN = {"color": "#e76f51", "lw": 1.4, "ls": "--"}
ALL = {"color": "#7f7f7f", "lw": 1.3}
IDEAL = {"color": "black", "lw": 1.0, "ls": ":"}
SIGMA = {"color": "#8ecae6", "alpha": 0.45}

BUDGET_OUTPUTS: tuple[str, ...] = (*OUT9, "horizontal_position")
"""The thesis's nine outputs and the horizontal radial error: the columns of the budget tables."""

_SENSOR_TITLES = {"gyro": "gyro", "accel": "accelerometer", "baro": "barometer"}
_WORD_TITLES = {"scale_factor": "scale-factor error", "cross_coupling": "cross-coupling"}


def esc(text: Any) -> str:
    """HTML-escaped ``str(text)``."""
    return html.escape(str(text))


def unit_map() -> dict[str, str]:
    """Output -> report unit of the budget outputs."""
    return {o: report_unit(o) for o in BUDGET_OUTPUTS}


def term_groups(sensor_set: Any) -> list[tuple[str, str]]:
    """``(group, kind)`` of every error term of a sensor set (``gyro.bias``, ...), in order;
    output limits (``accel.limit``) are not error terms and are left out.

    Parameters
    ----------
    sensor_set : SensorSet

    Returns
    -------
    list of (str, str)
        ``(group, kind)`` pairs.
    """
    out: list[tuple[str, str]] = []
    for s in sensor_set.sources:
        g = f"{s.sensor}.{s.term}"
        if s.kind == "limit" or any(g == o for o, _ in out):
            continue
        out.append((g, s.kind))
    return out


def deterministic_selection(sensor_set: Any, sensor: str | None = None) -> list[str]:
    """The constant (and lag) term groups of a sensor set, optionally of one sensor: the
    terms with a deterministic response ("all errors at tolerance" without the random terms).

    Parameters
    ----------
    sensor_set : SensorSet
    sensor : str, optional
        Only this sensor's terms (``"gyro"``, ``"accel"``, ...).

    Returns
    -------
    list of str
        Term group names (``gyro.bias``, ...).
    """
    return [
        g
        for g, k in term_groups(sensor_set)
        if k in ("constant", "lag") and (sensor is None or g.startswith(sensor + "."))
    ]


def sensor_title(sensor: str) -> str:
    """Human name of a sensor prefix (``accel`` -> ``accelerometer``)."""
    return _SENSOR_TITLES.get(sensor, sensor)


def group_title(group: str) -> str:
    """Human name of a term group (``gyro.scale_factor`` -> ``gyro scale-factor error``)."""
    sensor, _, term = group.partition(".")
    return f"{sensor_title(sensor)} {_WORD_TITLES.get(term, term.replace('_', ' '))}".strip()


def chosen_times(duration_s: float) -> list[float]:
    """Instants of the budget tables: 10, 20, 30 min for the thesis's 30-min flight, else thirds
    of the flight (s).

    Parameters
    ----------
    duration_s : float
        Flight length, s.

    Returns
    -------
    list of float
        The instants, s.
    """
    if abs(duration_s - 1800.0) < 1.0:
        return [600.0, 1200.0, 1800.0]
    return [round(duration_s / 3.0), round(2.0 * duration_s / 3.0), float(duration_s)]


def limit_bounds(
    limits: Sequence[Any], time_s: FloatArray
) -> dict[str, tuple[FloatArray, FloatArray]]:
    """Spec bounds in report units per output the limits name (NaN outside each window).

    Parameters
    ----------
    limits : sequence of Limit
        The scenario's limits.
    time_s : ndarray, shape (n,)
        Instants, s.

    Returns
    -------
    dict of str to (ndarray, ndarray)
        Output -> (time_s, bound in report units).
    """
    from linerr.units import to_unit

    out: dict[str, tuple[FloatArray, FloatArray]] = {}
    for lim in limits:
        b = np.array([lim.bound(float(t)) for t in time_s])
        b[(time_s < lim.start) | (time_s > lim.end)] = np.nan
        unit = report_unit("horizontal_position" if lim.output == "cep" else lim.output)
        b = np.asarray(to_unit(b, unit), dtype=float)
        if lim.output in out:
            b = np.fmin(out[lim.output][1], b)
        out[lim.output] = (time_s, b)
    return out


def peak(values: Any) -> float | None:
    """Peak magnitude over the finite samples (Euler errors are NaN near pitch 90 deg)."""
    v = np.abs(np.asarray(values, dtype=float))
    v = v[np.isfinite(v)]
    return float(v.max()) if v.size else None


def nrms(a: FloatArray, b: FloatArray) -> float | None:
    """``100 rms(a - b) / rms(a)`` over the samples finite in both (None when ``a`` is 0)."""
    keep = np.isfinite(a) & np.isfinite(b)  # NaN Euler errors near pitch 90 deg are skipped
    a, b = a[keep], b[keep]
    if a.size == 0:
        return None
    den = float(np.sqrt(np.mean(np.square(a))))
    if den == 0.0:
        return None
    return float(100.0 * np.sqrt(np.mean(np.square(a - b))) / den)


def mc_hist(mc: Any, output: str) -> FloatArray:
    """Monte Carlo histories (n_runs, n_time) of one output in report units (lat / lon as
    north / east ground distance)."""
    from linerr.units import to_unit

    h = np.asarray(mc.histories[output])
    if output in ("lat", "lon"):
        R_N, R_E = mc.earth.radii(np.asarray(mc.truth_lat))
        alt = np.asarray(mc.truth_alt)
        h = h * ((R_N + alt) if output == "lat" else (R_E + alt) * np.cos(mc.truth_lat))
    return np.asarray(to_unit(h, report_unit(output)), dtype=float)


def mc_report(mc: Any, stat: str) -> dict[str, FloatArray]:
    """Sample ``"std"`` (ddof 1) or ``"mean"`` of every thesis output of a Monte Carlo, report
    units."""
    out: dict[str, FloatArray] = {}
    for o in OUT9:
        h = mc_hist(mc, o)
        out[o] = h.std(axis=0, ddof=1) if stat == "std" else h.mean(axis=0)
    return out


def margin_words(margin: float, *, tolerance: float = 0.0) -> str:
    """``"within by 12 %"`` or ``"exceeds by 3.4 %"`` for a relative margin
    ``(limit - value) / limit``; never a negative excess. A margin in ``[-tolerance, 0)`` is
    within the stated tolerance of the limit and reads ``"at the limit (within the tolerance)"``.

    Parameters
    ----------
    margin : float
        Relative margin (positive: inside the limit).
    tolerance : float
        Relative tolerance of the check (0: exact).

    Returns
    -------
    str
    """
    pct = 100.0 * abs(margin)
    digits = 2 if pct < 1.0 else 1 if pct < 10.0 else 0
    if margin >= 0.0:
        return f"within by {pct:.{digits}f} %"
    if -margin <= tolerance:
        return (
            f"at the limit ({pct:.{digits}f} % over, inside the {100 * tolerance:.2g} % tolerance)"
        )
    return f"exceeds by {pct:.{digits}f} %"
