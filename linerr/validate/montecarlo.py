"""Monte Carlo (nonlinear simulator) against the linear covariance, time by time.

Test at each output time t. With N independent runs from a zero-mean Gaussian error of standard
deviation sigma, ``(N - 1) s^2 / sigma^2`` follows chi-square with N - 1 degrees of freedom
(``s`` the sample standard deviation, ddof = 1). The linear one-sigma ``sigma_lin`` passes at t
when ``sigma_lin / s`` lies inside the two-sided ``confidence`` interval

    sqrt((N-1) / chi2.ppf(1 - a/2, N-1)) <= sigma_lin / s <= sqrt((N-1) / chi2.ppf(a/2, N-1))

with ``a = 1 - confidence`` (99 %: about +-5.8 % at N = 1,000, +-13 % at N = 200). The sample
deviation is taken about the sample mean, so the algorithm's computational error (the same in
every run) does not enter.

Multiple comparisons. There are as many tests as output times (1,801 on the 30-min mission), and
they are far from independent: neighbouring samples of one error history are almost perfectly
correlated (the errors are slow Schuler / vertical-channel responses of the same draws). A
Bonferroni family-wise test would divide the 1 % level by ~1,800 as if the tests were
independent, widening the band to about +-9 % at N = 1,000 and hiding real model errors. The rule
used instead (the issue's): report the fraction of tested times inside the pointwise 99 % band and
require at least 95 %. Under the null hypothesis the expected fraction outside is 1 %; because of
the correlation, excursions come in runs, so a 5 % allowance accepts the chance excursion of the
sample sigma over part of the profile while a model error of more than the band's half-width over
more than 5 % of the profile fails. The rule is checked for several seeds.

Tested times: t > 0 with ``sigma_lin`` above the output's noise floor
(:func:`linerr.validate.metrics.noise_floors`) and a positive sample deviation; the others are
reported as not tested. ``horizontal_position`` is not Gaussian (a radial distance); its RMS ratio
is reported, not tested.

Paired (control-variate) test, :func:`compare_paired_monte_carlo`. The plain test above compares
the sample sigma of every source at once, so the constant terms' draws bring their own sampling
error: one set of N draws, the same at every time, so a sample whose constants happen to come out
at 1.06 x their sigma (seed 2 of ``thesis-aligned``) moves the sample sigma over the *whole*
profile at once. That is one random event, not a thousand pointwise ones, and the fraction rule
cannot absorb it; widening the band would hide real errors. Each run's constant draws are known
(replayed from the run's generator, :func:`constant_draws`) and so is their linear response, so

    residual_i(t) = nl_i(t) - sum_j w_ij y_j(t)

must have the covariance of the *other* sources alone (noise, Gauss-Markov, quantization and
their alignment parts), and its sample sigma is held to the same pointwise band and fraction rule.
This is sharper than the plain test: besides the noise models it checks every run's constant
response deterministically (a wrong scale ``e`` of one constant response leaves ``e w_ij y_j``
in the residual, inflating its sigma), and it is free of the constants' sampling error. It is
reported beside the plain test, which stays the verdict of :mod:`linerr.validate`: the residual
also holds each run's second-order (nonlinear) response to its own constants, which the compared
covariance leaves out, and on a short flight, where the noise is small, that part dominates (a
60-s flight fails the paired test on v_east while its constants pass the NRMS bar at 4e-4). The
paired test becomes the verdict once that part is bounded and added to its band.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy import stats

from linerr.errors import LinerrError

__all__ = [
    "MC_OUTPUTS",
    "MC_TESTED_OUTPUTS",
    "McOutput",
    "chi2_sigma_band",
    "compare_monte_carlo",
    "compare_paired_monte_carlo",
    "constant_draws",
    "mc_histories",
]

FloatArray = NDArray[np.float64]

MC_OUTPUTS: tuple[str, ...] = (
    "roll",
    "pitch",
    "yaw",
    "v_north",
    "v_east",
    "v_up",
    "lat",
    "lon",
    "alt",
)
"""Outputs with a chi-square test (lat / lon as ground distance, m)."""

MC_TESTED_OUTPUTS = MC_OUTPUTS


def chi2_sigma_band(n_runs: int, confidence: float = 0.99) -> tuple[float, float]:
    """Interval of ``sigma_lin / s`` consistent with the sample deviation ``s`` of N runs.

    Parameters
    ----------
    n_runs : int
        Number of runs N (>= 2).
    confidence : float
        Two-sided confidence level in (0, 1).

    Returns
    -------
    lo, hi : float
        ``sqrt((N-1)/chi2.ppf(1-a/2, N-1))`` and ``sqrt((N-1)/chi2.ppf(a/2, N-1))``,
        ``a = 1 - confidence``.
    """
    if isinstance(n_runs, bool) or not isinstance(n_runs, int | np.integer) or n_runs < 2:
        raise LinerrError(f"n_runs = {n_runs!r} is not allowed; the band needs an integer >= 2")
    if not 0.0 < confidence < 1.0:
        raise LinerrError(f"confidence = {confidence!r} is not allowed; it must be in (0, 1)")
    dof = int(n_runs) - 1
    a = 1.0 - confidence
    lo = float(np.sqrt(dof / stats.chi2.ppf(1.0 - a / 2.0, dof)))
    hi = float(np.sqrt(dof / stats.chi2.ppf(a / 2.0, dof)))
    return lo, hi


@dataclass(frozen=True)
class McOutput:
    """The chi-square comparison of one output for one seed.

    Attributes
    ----------
    output : str
    time : ndarray (K+1,)
        s.
    sample_sigma, linear_sigma : ndarray (K+1,)
        SI (lat / lon as ground distance, m).
    tested : ndarray of bool (K+1,)
        Times included in the test.
    inside : ndarray of bool (K+1,)
        Tested and inside the band.
    band : tuple of float
        (lo, hi) of ``sigma_lin / s``.
    fraction_inside : float
        Inside over tested (NaN when nothing is tested).
    n_tested : int
    """

    output: str
    time: FloatArray
    sample_sigma: FloatArray
    linear_sigma: FloatArray
    tested: NDArray[np.bool_]
    inside: NDArray[np.bool_]
    band: tuple[float, float]
    fraction_inside: float
    n_tested: int

    @property
    def ratio(self) -> FloatArray:
        """``sigma_lin / s`` (NaN where s = 0)."""
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(self.sample_sigma > 0, self.linear_sigma / self.sample_sigma, np.nan)

    def summary(self) -> dict[str, Any]:
        """JSON-ready summary (ratio statistics over the tested times)."""
        r = self.ratio[self.tested]
        return {
            "fraction_inside": None if self.n_tested == 0 else float(self.fraction_inside),
            "n_tested": int(self.n_tested),
            "n_times": int(self.time.size),
            "band": [float(self.band[0]), float(self.band[1])],
            "ratio_min": float(np.min(r)) if r.size else None,
            "ratio_median": float(np.median(r)) if r.size else None,
            "ratio_max": float(np.max(r)) if r.size else None,
        }


def mc_histories(mc: Any) -> dict[str, FloatArray]:
    """Monte Carlo run histories with lat / lon as ground distance.

    Parameters
    ----------
    mc : MonteCarloResult

    Returns
    -------
    dict of str to ndarray, shape (n_runs, n_time)
        Output -> histories, SI (lat / lon in m).
    """
    out = {o: np.asarray(mc.histories[o], dtype=float) for o in MC_OUTPUTS}
    R_N, R_E = mc.earth.radii(mc.truth_lat)
    out["lat"] = out["lat"] * (R_N + mc.truth_alt)
    out["lon"] = out["lon"] * (R_E + mc.truth_alt) * np.cos(mc.truth_lat)
    return out


def linear_sigmas(covariance: Any, n: int) -> dict[str, FloatArray]:
    """Linear one-sigma histories with lat / lon as ground distance (m).

    Every source except the lags: a lag time constant is a nominal parameter, the same in
    every Monte Carlo run (:func:`linerr.sensors.make_draw`, :meth:`linerr.baro.BaroErrors.random`),
    so its response is part of the runs' common mean, which the sample deviation removes.
    """
    table = getattr(getattr(covariance, "responses", None), "sources", None)
    keep = (
        []
        if table is None
        else [n for n, k in zip(table.names, table.kinds, strict=True) if k != "lag"]
    )
    whole = table is None or len(keep) == table.size
    sig = covariance.sigma() if whole else covariance.sigma(keep)
    out = {o: np.asarray(sig[o], dtype=float)[:n] for o in MC_OUTPUTS}
    out["lat"] = np.asarray(sig["north"], dtype=float)[:n]
    out["lon"] = np.asarray(sig["east"], dtype=float)[:n]
    out["horizontal_position"] = np.asarray(sig["horizontal_position"], dtype=float)[:n]
    return out


def _band_test(
    output: str,
    time: FloatArray,
    sample_sigma: FloatArray,
    linear_sigma: FloatArray,
    floor: float,
    band: tuple[float, float],
) -> McOutput:
    """The pointwise chi-square band test of one output (module docstring): tested at t > 0
    where the linear sigma is above the floor and the sample sigma positive."""
    s, sl = sample_sigma, linear_sigma
    tested = (time > 0) & (sl > floor) & (s > 0)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(s > 0, sl / np.where(s > 0, s, 1.0), np.nan)
    inside = tested & (ratio >= band[0]) & (ratio <= band[1])
    k = int(tested.sum())
    return McOutput(
        output=output,
        time=time,
        sample_sigma=s,
        linear_sigma=sl,
        tested=tested,
        inside=inside,
        band=band,
        fraction_inside=float(inside.sum() / k) if k else float("nan"),
        n_tested=k,
    )


def compare_monte_carlo(
    mc: Any,
    covariance: Any,
    floors: Mapping[str, float],
    *,
    confidence: float = 0.99,
) -> tuple[dict[str, McOutput], dict[str, float]]:
    """Chi-square comparison of a Monte Carlo result with the linear covariance.

    Parameters
    ----------
    mc : linerr.nav.MonteCarloResult
    covariance : linerr.propagate.Covariance
        Of the same trajectory and sensor set (every source).
    floors : mapping
        Noise floors per output (SI).
    confidence : float
        Pointwise two-sided confidence of the band.

    Returns
    -------
    per_output : dict of str to McOutput
    horizontal_rms_ratio : dict
        ``{"median": ..., "min": ..., "max": ...}`` of linear over sample radial RMS (t > 0).
    """
    hist = mc_histories(mc)
    n = int(mc.n_runs)
    band = chi2_sigma_band(n, confidence)
    nt = hist["roll"].shape[1]
    lin = linear_sigmas(covariance, nt)
    time = np.asarray(mc.time_s, dtype=float)
    out: dict[str, McOutput] = {}
    for o in MC_OUTPUTS:
        s = hist[o].std(axis=0, ddof=1)
        sl = lin[o]
        out[o] = _band_test(o, time, s, sl, floors[o], band)
    north = hist["lat"] - hist["lat"].mean(axis=0)
    east = hist["lon"] - hist["lon"].mean(axis=0)
    radial = np.sqrt(np.sum(north**2 + east**2, axis=0) / max(n - 1, 1))
    m = (time > 0) & (radial > 0)
    rr = lin["horizontal_position"][m] / radial[m]
    hp = {
        "median": float(np.median(rr)) if rr.size else float("nan"),
        "min": float(np.min(rr)) if rr.size else float("nan"),
        "max": float(np.max(rr)) if rr.size else float("nan"),
    }
    return out, hp


def constant_draws(
    sensor_set: Any,
    names: Any,
    seed: int,
    n_runs: int,
    *,
    only: Any = None,
    scale: Any = None,
    alignment: Any = None,
    baro: Any = None,
) -> FloatArray:
    """The constant terms' values of every run of a Monte Carlo, replayed.

    :mod:`linerr.nav.montecarlo` draws run ``i``'s terms first from
    ``default_rng(run_seed(seed, i))`` with :func:`linerr.sensors.make_draw` (``mode="random"``),
    then a ``given`` alignment's initial errors, then the baro bias and scale factor
    (:meth:`linerr.baro.BaroErrors.random`); the same calls give the same values.

    Parameters
    ----------
    sensor_set : SensorSet
    names : sequence of str
        Constant sources.
    seed : int
        The Monte Carlo seed.
    n_runs : int
    only, scale
        As given to the Monte Carlo (its ``only`` / ``scale``).
    alignment : Alignment, optional
        A ``given`` alignment's draw is stepped over (its values are not returned).
    baro : BaroErrors, optional
        The baro terms: ``baro.bias.alt`` and ``baro.scale_factor.alt`` may be in ``names``.

    Returns
    -------
    ndarray, shape (n_runs, len(names))
        SI values (0 for a source the draw leaves off).
    """
    from linerr.nav import run_seed
    from linerr.sensors import make_draw

    names = list(names)
    W = np.zeros((int(n_runs), len(names)))
    for i in range(int(n_runs)):
        rng = np.random.default_rng(run_seed(seed, i))
        draw = make_draw(sensor_set, mode="random", rng=rng, only=only, scale=scale)
        values = {n: draw.value(n) for n in names if n in draw.enabled}
        if alignment is not None and alignment.mode == "given":
            rng.standard_normal(len(alignment.init_tolerances()))
        if baro is not None:
            b = baro.random(rng)
            values["baro.bias.alt"] = float(b.bias)
            values["baro.scale_factor.alt"] = float(b.scale_factor)
        for j, n in enumerate(names):
            W[i, j] = values.get(n, 0.0)
    return W


_LINEAR_KEY = {"lat": "north", "lon": "east"}


def compare_paired_monte_carlo(
    mc: Any,
    responses: Any,
    covariance: Any,
    draws: FloatArray,
    names: Any,
    floors: Mapping[str, float],
    *,
    confidence: float = 0.99,
) -> dict[str, McOutput]:
    """Paired test: each run minus its constants' linear response, against the rest's covariance.

    Parameters
    ----------
    mc : linerr.nav.MonteCarloResult
    responses : Responses
        Per-unit linear responses of the same trajectory (:attr:`Responses.linear`).
    covariance : Covariance
        Of the same trajectory and sensor set.
    draws : ndarray, shape (n_runs, len(names))
        Every run's values of ``names`` (:func:`constant_draws`), SI.
    names : sequence of str
        The constant sources removed (in :attr:`Responses.names`).
    floors : mapping
        Noise floors per output (SI).
    confidence : float
        Pointwise two-sided confidence of the band.

    Returns
    -------
    dict of str to McOutput
        Against the sigma of every source except ``names`` and the lags (module docstring).

    Raises
    ------
    LinerrError
        Draws of the wrong shape or a name without a deterministic response.
    """
    from linerr.errormodel.layout import LINEAR_OUTPUTS

    names = list(names)
    W = np.asarray(draws, dtype=float)
    n = int(mc.n_runs)
    if W.shape != (n, len(names)):
        raise LinerrError(f"draws have shape {W.shape}; need ({n}, {len(names)})")
    missing = [x for x in names if x not in responses.names]
    if missing:
        raise LinerrError(f"no deterministic response for {', '.join(missing)}")
    cols = [list(responses.names).index(x) for x in names]
    hist = mc_histories(mc)
    nt = hist["roll"].shape[1]
    # the other sources, less the lags: a lag time constant is nominal, the same in every run,
    # so its response is part of the runs' common mean, which the sample deviation removes
    table = getattr(getattr(covariance, "responses", None), "sources", None)
    lags = (
        set()
        if table is None
        else {n for n, k in zip(table.names, table.kinds, strict=True) if k == "lag"}
    )
    rest = [x for x in covariance.names if x not in names and x not in lags]
    sig = covariance.sigma(rest)
    band = chi2_sigma_band(n, confidence)
    time = np.asarray(mc.time_s, dtype=float)
    out: dict[str, McOutput] = {}
    for o in MC_OUTPUTS:
        key = _LINEAR_KEY.get(o, o)
        y = np.asarray(responses.linear[:nt, LINEAR_OUTPUTS.index(key), :], dtype=float)[:, cols]
        resid = hist[o] - W @ y.T
        s = resid.std(axis=0, ddof=1)
        sl = np.asarray(sig[key], dtype=float)[:nt]
        out[o] = _band_test(o, time, s, sl, floors[o], band)
    return out
