"""Agreement metrics between a linear and a nonlinear response, and the noise-floor rule.

Metrics (per source and output, over the output instants of the profile):

* ``nrms``: normalized RMS difference ``rms(lin - nl) / rms(nl)`` (1);
* ``peak_diff``: ``max |lin - nl|`` (output unit);
* ``final_diff``: ``lin - nl`` at the final instant (output unit).

NaN samples (the Euler-angle errors where the truth ``|pitch|`` exceeds 89 deg, which both
models report as NaN) are skipped: every metric is taken over the instants where both histories
are finite (``final_diff`` at the last such instant; all zero when there is none).

Noise floor. An output is *scored* (held to the NRMS bar) only when the RMS of its nonlinear
response exceeds the floor of its class:

* attitude (roll, pitch, yaw and the NED attitude-error vector att_n, att_e, att_d): one gyro
  quantization pulse (1.57 arcsec = 7.6e-6 rad for the thesis's laser gyro);
* velocity (v_north, v_east, v_up): one accelerometer pulse (g0/32000 = 3.06e-4 m/s);
* position (lat, lon as ground distance, alt, horizontal_position): the Schuler-loop position
  amplitude of a one-pulse velocity error, ``pulse_a / ws`` (0.25 m on the thesis sphere).

Why: a real INS cannot resolve an error smaller than one pulse of its own sensors, so a response
below that level has no engineering meaning, and its NRMS is dominated by second-order products of
the source with the algorithm's computational error rather than by the linearization. The floors
are ~3e-4 of the thesis specification (0.25 m against 1 nmi/hr x 30 min = 926 m; 3.1e-4 m/s
against 3 ft/s), so no response that matters to the specification escapes scoring. A sensor set
without quantization uses the thesis's pulse weights.

Agreement within one pulse. A scored comparison passes its bar when ``nrms <= bar`` *or* when the
RMS difference itself is at most the output's floor, ``rms(lin - nl) <= floor``; the second
verdict is reported distinctly (``agreement = "within one pulse"``, not ``"nrms"``), so nobody
mistakes it for NRMS agreement. Why: the NRMS divides by the RMS of the *net* nonlinear
response. When that net response is a near cancellation of large parts, the denominator no
longer measures the size of what the linear model has to get right. The thesis-aligned case
``gyro.bias`` is the example: the gyrocompass heading error nearly cancels the east gyro bias's
Schuler error, so the group's latitude error is 2.4 m rms, left over from contributions of 147 m.
The linearization error scales with the contributions, not with the residue: an NRMS of 2 % of
2.4 m is 0.047 m, a fifth of the 0.25 m position floor, i.e. below what the INS can resolve.
Normalising by the rms of the contributions instead would depend on how the group is split into
parts; the absolute rule needs no such choice and is the allclose-style ``|a - b| <= atol or
<= rtol |b|`` with ``atol`` the instrument's resolution.

It still fails on a real model error: a relative error ``e`` in a response of RMS ``R`` leaves
``rms(lin - nl) ~ e R``, which passes the floor only when ``e R <= floor``. For the
``gyro.bias`` group (parts of 147 m) a 1 % error in one part is 1.5 m rms, six times the floor;
a response too small for that (``R < 25 m`` at 1 %) is within a hundred pulses of the floor
anyway. ``tests/validate/test_metrics.py`` injects such errors and checks both verdicts.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from linerr.errors import LinerrError
from linerr.outputs import OUTPUT_CLASS, OUTPUT_NAMES

__all__ = [
    "NRMS_BAR",
    "OUTPUT_CLASS",
    "THESIS_ACCEL_PULSE",
    "THESIS_GYRO_PULSE",
    "VALIDATION_OUTPUTS",
    "Comparison",
    "compare",
    "final_diff",
    "noise_floors",
    "nrms",
    "peak_diff",
]

FloatArray = NDArray[np.float64]

VALIDATION_OUTPUTS: tuple[str, ...] = OUTPUT_NAMES
"""Outputs compared. Inside the validation ``lat`` / ``lon`` are ground distances (m)."""

NRMS_BAR: Mapping[str, float] = {"attitude": 0.02, "velocity": 0.01, "position": 0.01}
"""The issue's bar on NRMS per output class (1)."""

THESIS_GYRO_PULSE = 1.57 / 3600.0 * np.pi / 180.0  # rad, Reynolds Table II SF_G
THESIS_ACCEL_PULSE = 9.80665 / 32000.0  # m/s, Reynolds Table I SF_A


def _arrays(lin: ArrayLike, nl: ArrayLike) -> tuple[FloatArray, FloatArray]:
    """The two histories at the instants where both are finite (NaN-aware metrics)."""
    a = np.asarray(lin, dtype=float)
    b = np.asarray(nl, dtype=float)
    if a.shape != b.shape or a.ndim != 1 or a.size == 0:
        raise LinerrError(
            f"linear and nonlinear histories must be 1-D of the same non-zero length, got "
            f"shapes {a.shape} and {b.shape}"
        )
    keep = np.isfinite(a) & np.isfinite(b)
    if not keep.all():
        a, b = a[keep], b[keep]
    return a, b


def nrms(lin: ArrayLike, nl: ArrayLike) -> float:
    """Normalized RMS difference ``rms(lin - nl) / rms(nl)``.

    Parameters
    ----------
    lin, nl : array_like, shape (n,)
        Linear and nonlinear histories (same unit).

    Returns
    -------
    float
        Dimensionless; ``inf`` when the nonlinear response is identically zero and the linear is
        not, 0 when both are zero.
    """
    a, b = _arrays(lin, nl)
    if a.size == 0:
        return 0.0
    num = float(np.sqrt(np.mean((a - b) ** 2)))
    den = float(np.sqrt(np.mean(b**2)))
    if den == 0.0:
        return 0.0 if num == 0.0 else float("inf")
    return num / den


def peak_diff(lin: ArrayLike, nl: ArrayLike) -> float:
    """``max abs(lin - nl)`` over the finite instants of both histories.

    Parameters
    ----------
    lin, nl : array_like
        Linear and nonlinear histories, same unit.

    Returns
    -------
    float
        In the histories' unit.
    """
    a, b = _arrays(lin, nl)
    return float(np.max(np.abs(a - b))) if a.size else 0.0


def final_diff(lin: ArrayLike, nl: ArrayLike) -> float:
    """``lin - nl`` at the final instant where both are finite.

    Parameters
    ----------
    lin, nl : array_like
        Linear and nonlinear histories, same unit.

    Returns
    -------
    float
        Signed, in the histories' unit.
    """
    a, b = _arrays(lin, nl)
    return float(a[-1] - b[-1]) if a.size else 0.0


@dataclass(frozen=True)
class Comparison:
    """Metrics of one linear-versus-nonlinear comparison.

    Attributes
    ----------
    nrms, peak_diff, final_diff : float
        See the module docstring (SI for the differences).
    rms_nonlinear, peak_nonlinear : float
        RMS and peak magnitude of the nonlinear response (SI).
    floor : float
        Noise floor of the output (SI).
    scored : bool
        ``rms_nonlinear > floor``.
    rms_diff : float
        ``rms(lin - nl)`` (SI).
    within_floor : bool
        ``rms_diff <= floor``: the two agree within one pulse (module docstring).
    """

    nrms: float
    peak_diff: float
    final_diff: float
    rms_nonlinear: float
    peak_nonlinear: float
    floor: float
    scored: bool
    rms_diff: float = 0.0
    within_floor: bool = False

    def verdict(self, bar: float | None) -> tuple[bool | None, str]:
        """Pass / fail against an NRMS bar and how it was reached.

        Parameters
        ----------
        bar : float or None
            NRMS bar of the output class; None: no bar applies.

        Returns
        -------
        passed : bool or None
            None when not scored or no bar applies.
        agreement : str
            ``"nrms"`` (``nrms <= bar``), ``"within one pulse"`` (``nrms > bar`` but
            ``rms_diff <= floor``), ``"fails"``, ``"not scored"`` or ``"no bar"``.
        """
        if not self.scored:
            return None, "not scored"
        if bar is None:
            return None, "no bar"
        if self.nrms <= bar:
            return True, "nrms"
        if self.within_floor:
            return True, "within one pulse"
        return False, "fails"


def compare(lin: ArrayLike, nl: ArrayLike, floor: float = 0.0) -> Comparison:
    """All metrics of one comparison and whether it is scored.

    Parameters
    ----------
    lin, nl : array_like, shape (n,)
        Linear and nonlinear responses.
    floor : float
        Noise floor (same unit); scored when ``rms(nl) > floor``.

    Returns
    -------
    Comparison
    """
    a, b = _arrays(lin, nl)
    if a.size == 0:  # nothing finite to compare (an all-vertical flight's Euler errors)
        return Comparison(0.0, 0.0, 0.0, 0.0, 0.0, float(floor), False, 0.0, True)
    rms_nl = float(np.sqrt(np.mean(b**2)))
    rms_d = float(np.sqrt(np.mean((a - b) ** 2)))
    return Comparison(
        nrms=nrms(a, b),
        peak_diff=peak_diff(a, b),
        final_diff=final_diff(a, b),
        rms_nonlinear=rms_nl,
        peak_nonlinear=float(np.max(np.abs(b))),
        floor=float(floor),
        scored=bool(rms_nl > floor),
        rms_diff=rms_d,
        within_floor=bool(rms_d <= floor),
    )


def _pulse(sensor_set: Any, prefix: str, default: float) -> float:
    vals = [
        float(s.tolerance)
        for s in getattr(sensor_set, "sources", ())
        if s.kind == "quantization" and str(s.name).startswith(prefix)
    ]
    return max(vals) if vals and max(vals) > 0.0 else default


def noise_floors(sensor_set: Any, earth: Any) -> dict[str, float]:
    """Noise floor of every :data:`VALIDATION_OUTPUTS` entry (SI; lat / lon as metres).

    Parameters
    ----------
    sensor_set : SensorSet or None
        Its largest gyro / accelerometer quantization pulse sets the floors (the thesis's
        pulses when it has none).
    earth : EarthModel
        For the Schuler frequency of the position floor.

    Returns
    -------
    dict of str to float
        Output -> floor: rad for attitude, m/s for velocity, m for position.
    """
    wg = _pulse(sensor_set, "gyro.", THESIS_GYRO_PULSE)
    wa = _pulse(sensor_set, "accel.", THESIS_ACCEL_PULSE)
    ws = float(earth.schuler_frequency(0.0, 0.0))
    by_class = {"attitude": wg, "velocity": wa, "position": wa / ws}
    return {o: by_class[OUTPUT_CLASS[o]] for o in VALIDATION_OUTPUTS}
