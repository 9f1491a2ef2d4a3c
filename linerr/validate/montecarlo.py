"""Monte Carlo (nonlinear simulator) against the linear covariance, over the whole profile.

**Pointwise.** With N independent runs from a zero-mean Gaussian error of standard deviation
sigma, ``(N - 1) s^2 / sigma^2`` follows chi-square with N - 1 degrees of freedom (``s`` the
sample standard deviation about the sample mean, so the algorithm's computational error, the same
in every run, does not enter). At one time the linear ``sigma_lin`` is consistent with ``s`` when
``sigma_lin / s`` lies inside :func:`chi2_sigma_band` (99 %: about +-5.8 % at N = 1,000). The
fraction of tested times inside that band is reported per output (``fraction_inside``).

**The verdict is simultaneous.** There are as many pointwise tests as output times (1,801 on the
30-min mission), and how far from independent they are depends on the error: a slow error (a
Schuler response of a few random constants, a 1-hour Gauss-Markov bias, a gravity disturbance
correlated over 20 nmi) moves the sample sigma over a large part of the profile at once, by its
relative sampling error ``~ 1/sqrt(2N)``; a fast one decorrelates in seconds. No fixed rule on the
fraction of times inside a pointwise band has a known false-alarm rate over that range: the
rule once used here (at least 95 % of times inside) failed the gravity disturbance alone, a model
that matches, on two seeds of two (``python validation/fraction_rule.py``: seed 1 v_north 94.6 %,
lat 87.2 %; seed 2 pitch 88.4 %, v_up 90.5 %). The verdict is instead a simultaneous band over
every time and every output of a family (:data:`MC_BAR_OUTPUTS`, position and velocity; the
attitude outputs form their own, reported), at ``confidence`` for the whole family:

* at each tested time the studentized log-variance ratio
  ``z(t) = (log s^2 - log sigma_lin^2) / (se(t) / s^2)``, with ``se(t)`` the standard error of the
  sample variance estimated from the runs themselves (the sample deviation of the squared
  deviations over sqrt(N); no Gaussian assumption: a uniform quantization error or a product of
  draws gets its own kurtosis);
* the critical value ``c`` is the ``confidence`` quantile of ``max |z*|`` over the family, ``z*``
  drawn by the Gaussian multiplier bootstrap of the same squared deviations (Chernozhukov,
  Chetverikov and Kato 2013, *Ann. Statist.* 41(6): the maximum of many correlated sums is
  approximated by the maximum of a Gaussian vector with their covariance, which the multiplier
  bootstrap reproduces from the data). ``c`` is thus the pointwise 2.58 for a family that moves as
  one random event and grows to about 4 for one that decorrelates over the profile;
* the family passes when ``max |z| <= c`` over its tested times.

Its false-alarm rate is ``1 - confidence`` per seed whatever the correlation (tested by
simulation in ``tests/validate/test_montecarlo.py``). What it can detect: a model error that makes
``sigma_lin`` off by more than about ``c / sqrt(2N)`` anywhere (5.8-9 % at N = 1,000). For an
output driven by a few random constants nothing sharper is possible from N runs, since the N
draws alone move the sample sigma by ``1/sqrt(2N)`` everywhere at once; the paired test below
removes exactly that part.

Tested times: t > 0 with ``sigma_lin`` above the output's noise floor
(:func:`linerr.validate.metrics.noise_floors`) and a positive sample deviation; the others are
reported as not tested. ``horizontal_position`` is not Gaussian (a radial distance); its RMS ratio
is reported, not tested.

**Paired (control-variate) test**, :func:`compare_paired_monte_carlo`. Each run's constant draws
are known (replayed from the run's generator, :func:`constant_draws`) and so is their linear
response, so

    residual_i(t) = nl_i(t) - sum_j w_ij y_j(t)

must have the covariance of the *other* sources alone (noise, Gauss-Markov, quantization and
their alignment parts); it is held to the same simultaneous test. This is sharper than the plain
test: besides the noise models it checks every run's constant response deterministically (a wrong
scale ``e`` of one constant response leaves ``e w_ij y_j`` in the residual, inflating its sigma),
and it is free of the constants' sampling error. It is reported beside the plain test, which stays
the verdict of :mod:`linerr.validate`: the residual also holds each run's second-order (nonlinear)
response to its own constants, which the compared covariance leaves out, and on a short flight,
where the noise is small, that part dominates (a 60-s flight fails the paired test on v_east while
its constants pass the NRMS bar at 4e-4).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy import stats

from linerr.errors import LinerrError

__all__ = [
    "BOOTSTRAP_DRAWS",
    "MC_BAR_OUTPUTS",
    "MC_FAMILIES",
    "MC_OUTPUTS",
    "MC_TESTED_OUTPUTS",
    "MIN_BOOTSTRAP_RUNS",
    "McOutput",
    "chi2_score",
    "chi2_sigma_band",
    "compare_monte_carlo",
    "compare_paired_monte_carlo",
    "constant_draws",
    "mc_histories",
    "simultaneous_critical",
    "variance_statistic",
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


MC_BAR_OUTPUTS: tuple[str, ...] = ("v_north", "v_east", "v_up", "lat", "lon", "alt")
"""Outputs held to the Monte Carlo bar (position and velocity): one simultaneous family."""

MC_FAMILIES: Mapping[str, tuple[str, ...]] = {
    "position and velocity": MC_BAR_OUTPUTS,
    "attitude": ("roll", "pitch", "yaw"),
}
"""The families of the simultaneous test: every output in exactly one."""

BOOTSTRAP_DRAWS = 2000
"""Multiplier-bootstrap draws for a critical value: the 99 % quantile then has a standard error
of about 0.02 in ``c`` (``sqrt(0.01 * 0.99 / 2000)`` in probability, over the density of the
maximum there)."""

MIN_BOOTSTRAP_RUNS = 30
"""Runs below which the variance's standard error cannot be estimated from the runs (at N = 2
the two squared deviations are equal): the family is then tested with the exact pointwise
chi-square score and a Bonferroni critical value over its tested times (valid for any
correlation, conservative)."""

BOOTSTRAP_SEED = 20131101
"""Seed of the bootstrap multipliers: a validation is reproducible to the bit."""


@dataclass(frozen=True)
class McOutput:
    """The comparison of one output for one seed (module docstring).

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
        Tested and inside the pointwise band.
    band : tuple of float
        (lo, hi) of ``sigma_lin / s``, pointwise.
    fraction_inside : float
        Inside the pointwise band over tested (NaN when nothing is tested); reported.
    n_tested : int
    statistic : ndarray (K+1,)
        ``z(t)``: the studentized log-variance ratio ``log(s^2 / sigma_lin^2) / (se / s^2)``, or
        with fewer than :data:`MIN_BOOTSTRAP_RUNS` runs the exact chi-square score (positive:
        the runs spread more than the model; NaN where not tested).
    band_lo, band_hi : ndarray (K+1,)
        The simultaneous band of ``sigma_lin / s`` at each tested time (NaN elsewhere): inside
        it exactly when ``|z| <= c``.
    critical : float
        Simultaneous critical value ``c`` of the output's family.
    family : str
        Key of :data:`MC_FAMILIES`.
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
    statistic: FloatArray
    band_lo: FloatArray
    band_hi: FloatArray
    critical: float
    family: str

    @property
    def ratio(self) -> FloatArray:
        """``sigma_lin / s`` (NaN where s = 0)."""
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(self.sample_sigma > 0, self.linear_sigma / self.sample_sigma, np.nan)

    @property
    def max_statistic(self) -> float:
        """``max |z|`` over the tested times (NaN when nothing is tested)."""
        z = np.abs(self.statistic[self.tested])
        return float(z.max()) if z.size else float("nan")

    @property
    def passed(self) -> bool:
        """Tested, and ``max |z| <= c``."""
        return self.n_tested > 0 and self.max_statistic <= self.critical

    def simultaneous_band(self) -> tuple[FloatArray, FloatArray]:
        """The simultaneous band of ``sigma_lin / s`` at each tested time (NaN elsewhere); a
        ratio inside it at every tested time passes."""
        return self.band_lo, self.band_hi

    def summary(self) -> dict[str, Any]:
        """JSON-ready summary (ratio statistics over the tested times)."""
        r = self.ratio[self.tested]
        return {
            "passed": bool(self.passed),
            "max_statistic": _finite_or_none(self.max_statistic),
            "critical": _finite_or_none(self.critical),
            "family": self.family,
            "fraction_inside": None if self.n_tested == 0 else float(self.fraction_inside),
            "n_tested": int(self.n_tested),
            "n_times": int(self.time.size),
            "band": [float(self.band[0]), float(self.band[1])],
            "ratio_min": float(np.min(r)) if r.size else None,
            "ratio_median": float(np.median(r)) if r.size else None,
            "ratio_max": float(np.max(r)) if r.size else None,
        }


def _finite_or_none(x: float) -> float | None:
    return float(x) if np.isfinite(x) else None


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


def variance_statistic(
    deviations: FloatArray, model_sigma: FloatArray, tested: NDArray[np.bool_]
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The studentized log-variance ratio of one output and its bootstrap columns.

    Parameters
    ----------
    deviations : ndarray, shape (N, K)
        Each run's error (SI); centred here about the sample mean.
    model_sigma : ndarray, shape (K,)
        The model's one-sigma at each time (SI).
    tested : ndarray of bool, shape (K,)
        Times to test (``model_sigma > 0`` and a positive sample spread needed there).

    Returns
    -------
    z : ndarray, shape (K,)
        ``log(s^2 / sigma^2) / (se / s^2)`` at the tested times, NaN elsewhere.
    relative_error : ndarray, shape (K,)
        ``se / s^2`` (NaN where not tested).
    columns : ndarray, shape (N, k)
        The tested times' centred squared deviations over ``sqrt(N - 1)`` times their sample
        deviation: ``sum_i e_i columns[i]`` with ``e_i`` standard normal has unit variance at
        each time and the sample's correlation across times (:func:`simultaneous_critical`).
    """
    d = np.asarray(deviations, dtype=float)
    n = d.shape[0]
    if n < MIN_BOOTSTRAP_RUNS:
        raise LinerrError(
            f"variance_statistic: {n} runs; the standard error of a variance needs at least "
            f"{MIN_BOOTSTRAP_RUNS} (fewer: chi2_score)"
        )
    y = (d - d.mean(axis=0)) ** 2
    var = y.sum(axis=0) / (n - 1)
    spread = y.std(axis=0, ddof=1)
    ok = np.asarray(tested, dtype=bool) & (var > 0) & (spread > 0)
    z = np.full(var.shape, np.nan)
    rel = np.full(var.shape, np.nan)
    rel[ok] = spread[ok] / np.sqrt(n) / var[ok]
    z[ok] = np.log(var[ok] / np.asarray(model_sigma, dtype=float)[ok] ** 2) / rel[ok]
    yk = y[:, ok]
    columns = (yk - yk.mean(axis=0)) / (spread[ok] * np.sqrt(n - 1))
    return z, rel, columns


def chi2_score(
    deviations: FloatArray, model_sigma: FloatArray, tested: NDArray[np.bool_]
) -> FloatArray:
    """The exact pointwise chi-square score of the sample variance, as a standard normal score.

    Parameters
    ----------
    deviations : ndarray, shape (N, K)
        Each run's error (SI), N >= 2; centred here.
    model_sigma : ndarray, shape (K,)
        The model's one-sigma (SI).
    tested : ndarray of bool, shape (K,)

    Returns
    -------
    ndarray, shape (K,)
        ``Phi^-1(F((N - 1) s^2 / sigma^2))`` with ``F`` the chi-square distribution of N - 1
        degrees of freedom: standard normal at every time for Gaussian errors and the right
        sigma, whatever N (NaN where not tested).
    """
    d = np.asarray(deviations, dtype=float)
    dof = d.shape[0] - 1
    u = d.var(axis=0, ddof=1) * dof / np.where(tested, np.asarray(model_sigma) ** 2, 1.0)
    upper = u > dof
    z = np.where(
        upper, stats.norm.isf(stats.chi2.sf(u, dof)), stats.norm.ppf(stats.chi2.cdf(u, dof))
    )
    return np.where(tested, z, np.nan)


def simultaneous_critical(
    columns: Any,
    confidence: float = 0.99,
    *,
    draws: int = BOOTSTRAP_DRAWS,
    seed: int = BOOTSTRAP_SEED,
) -> float:
    """Critical value of ``max |z|`` over a family, by the Gaussian multiplier bootstrap.

    Parameters
    ----------
    columns : sequence of ndarray, each shape (N, k_j)
        :func:`variance_statistic` columns of every output of the family (same runs).
    confidence : float
        Family-wise two-sided confidence in (0, 1).
    draws : int
        Bootstrap draws.
    seed : int
        Seed of the multipliers.

    Returns
    -------
    float
        The ``confidence`` quantile of ``max |sum_i e_i columns[i]|`` over ``e ~ N(0, I)``;
        NaN when nothing is tested.
    """
    if not 0.0 < confidence < 1.0:
        raise LinerrError(f"confidence = {confidence!r} is not allowed; it must be in (0, 1)")
    cols = [np.asarray(c, dtype=np.float32) for c in columns if np.asarray(c).shape[1]]
    if not cols:
        return float("nan")
    Z = np.concatenate(cols, axis=1)
    rng = np.random.default_rng(seed)
    peak = np.empty(int(draws))
    chunk = max(1, min(int(draws), 2**24 // max(Z.shape[1], 1)))
    for k in range(0, int(draws), chunk):
        e = rng.standard_normal((min(chunk, int(draws) - k), Z.shape[0]), dtype=np.float32)
        peak[k : k + e.shape[0]] = np.abs(e @ Z).max(axis=1)
    return float(np.quantile(peak, confidence))


def _compare(
    time: FloatArray,
    deviations: Mapping[str, FloatArray],
    model_sigma: Mapping[str, FloatArray],
    floors: Mapping[str, float],
    confidence: float,
) -> dict[str, McOutput]:
    """Pointwise band and simultaneous test of every output (module docstring), tested at t > 0
    where the model sigma is above the floor and the sample sigma positive."""
    n = next(iter(deviations.values())).shape[0]
    band = chi2_sigma_band(n, confidence)
    small = n < MIN_BOOTSTRAP_RUNS
    parts: dict[str, tuple[Any, ...]] = {}
    for o in MC_OUTPUTS:
        d, sl = deviations[o], np.asarray(model_sigma[o], dtype=float)
        s = d.std(axis=0, ddof=1)
        tested = (time > 0) & (sl > floors[o]) & (s > 0)
        if small:
            z, rel, cols = chi2_score(d, sl, tested), None, None
        else:
            z, rel, cols = variance_statistic(d, sl, tested)
        tested = tested & np.isfinite(z)
        parts[o] = (s, sl, tested, z, rel, cols)
    out: dict[str, McOutput] = {}
    for family, members in MC_FAMILIES.items():
        if small:  # Bonferroni over the family's tested times
            k_all = sum(int(parts[o][2].sum()) for o in members)
            c = float(stats.norm.isf((1.0 - confidence) / (2 * k_all))) if k_all else math.nan
        else:
            c = simultaneous_critical([parts[o][5] for o in members], confidence)
        for o in members:
            s, sl, tested, z, rel, _ = parts[o]
            with np.errstate(divide="ignore", invalid="ignore"):
                ratio = np.where(s > 0, sl / np.where(s > 0, s, 1.0), np.nan)
            inside = tested & (ratio >= band[0]) & (ratio <= band[1])
            k = int(tested.sum())
            lo, hi = _simultaneous_band(tested, c, n, rel)
            out[o] = McOutput(
                output=o,
                time=time,
                sample_sigma=s,
                linear_sigma=sl,
                tested=tested,
                inside=inside,
                band=band,
                fraction_inside=float(inside.sum() / k) if k else float("nan"),
                n_tested=k,
                statistic=z,
                band_lo=lo,
                band_hi=hi,
                critical=c,
                family=family,
            )
    return out


def _simultaneous_band(
    tested: NDArray[np.bool_], c: float, n: int, rel: FloatArray | None
) -> tuple[FloatArray, FloatArray]:
    """``sigma_lin / s`` at ``z = -+c``: ``exp(-+c rel / 2)`` (studentized), or from the
    chi-square quantiles at ``Phi(+-c)`` (fewer than :data:`MIN_BOOTSTRAP_RUNS` runs)."""
    nan = np.full(tested.shape, np.nan)
    if not np.isfinite(c):
        return nan, nan.copy()
    if rel is not None:
        half = np.where(tested, 0.5 * c * rel, np.nan)
        return np.exp(-half), np.exp(half)
    dof = n - 1
    lo = math.sqrt(dof / stats.chi2.isf(stats.norm.sf(c), dof))
    hi = math.sqrt(dof / stats.chi2.ppf(stats.norm.sf(c), dof))
    return np.where(tested, lo, np.nan), np.where(tested, hi, np.nan)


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
        Two-sided confidence of the pointwise band and, family-wise, of the simultaneous test.

    Returns
    -------
    per_output : dict of str to McOutput
    horizontal_rms_ratio : dict
        ``{"median": ..., "min": ..., "max": ...}`` of linear over sample radial RMS (t > 0).
    """
    hist = mc_histories(mc)
    n = int(mc.n_runs)
    nt = hist["roll"].shape[1]
    lin = linear_sigmas(covariance, nt)
    time = np.asarray(mc.time_s, dtype=float)
    out = _compare(time, hist, lin, floors, confidence)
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
    ``run_generator(seed, i)`` with :func:`linerr.sensors.make_draw` (``mode="random"``),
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
    from linerr.nav import run_generator
    from linerr.sensors import make_draw

    names = list(names)
    W = np.zeros((int(n_runs), len(names)))
    for i in range(int(n_runs)):
        rng = run_generator(seed, i)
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
        Two-sided confidence of the pointwise band and, family-wise, of the simultaneous test.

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
    time = np.asarray(mc.time_s, dtype=float)
    resid: dict[str, FloatArray] = {}
    model: dict[str, FloatArray] = {}
    for o in MC_OUTPUTS:
        key = _LINEAR_KEY.get(o, o)
        y = np.asarray(responses.linear[:nt, LINEAR_OUTPUTS.index(key), :], dtype=float)[:, cols]
        resid[o] = hist[o] - W @ y.T
        model[o] = np.asarray(sig[key], dtype=float)[:nt]
    return _compare(time, resid, model, floors, confidence)
