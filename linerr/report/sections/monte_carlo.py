"""Section: Monte Carlo (nonlinear runs with random draws) against the linear covariance, as
statistics: each sample sigma against the chi-square band of its covariance sigma."""

from __future__ import annotations

from typing import Any

import numpy as np

from linerr.report.context import OUT9, Context, linear_to_report, num_table, report_unit
from linerr.report.document import Figure, Section
from linerr.report.figures import Series, plot_error_grid
from linerr.report.sections.common import SIGMA, mc_hist, mc_report, unit_map

__all__ = ["chi2_band", "monte_carlo_section", "run_monte_carlo"]


def chi2_band(n: int, level: float = 0.95) -> tuple[float, float]:
    """Two-sided ``level`` band of ``s / sigma`` for the sample sigma of ``n`` Gaussian draws.

    The chi-square quantile with ``k`` degrees of freedom is ``2 * gammaincinv(k / 2, q)``
    (what ``scipy.stats.chi2.ppf`` evaluates, bit for bit), taken from :mod:`scipy.special`:
    importing :mod:`scipy.stats` costs about a second on the report's critical path.
    """
    from scipy.special import gammaincinv

    k = n - 1
    lo = float(np.sqrt(2.0 * gammaincinv(k / 2.0, (1 - level) / 2) / k))
    hi = float(np.sqrt(2.0 * gammaincinv(k / 2.0, (1 + level) / 2) / k))
    return lo, hi


def run_monte_carlo(ctx: Context) -> Any:
    """The report's Monte Carlo at the nominal set (cached: one run serves every section), on
    ``ctx.workers`` processes through :func:`linerr.nav.monte_carlo`."""
    if "mc" in ctx.cache:
        return ctx.cache["mc"]
    from linerr.nav import monte_carlo

    n = int(ctx.mc_runs)
    last = [0]

    def cb(done: int, total: int) -> None:
        if done - last[0] >= max(total // 4, 1) or done == total:
            last[0] = done
            ctx.say(f"monte carlo {done}/{total}")

    ctx.say(f"monte carlo: {n} runs on {ctx.workers} workers")
    mc = monte_carlo(
        ctx.trajectory,
        ctx.sensor_set,
        n,
        seed=ctx.seed,
        workers=ctx.workers,
        progress=cb,
        **ctx.scenario.simulator_options(),
    )
    ctx.cache["mc"] = mc
    return mc


def _rows(ctx: Context, mc: Any, n: int) -> tuple[list[tuple[Any, ...]], int, int]:
    std, mean = mc_report(mc, "std"), mc_report(mc, "mean")
    sig = linear_to_report(ctx.budget.covariance.sigma())
    lo, hi = chi2_band(n)
    rows, n_in, n_tested = [], 0, 0
    for o in (*OUT9, "horizontal_position"):
        s_cov = float(sig[o][-1])
        if o == "horizontal_position":
            s_mc = float(np.sqrt(np.mean(np.square(mc_hist(mc, o)[:, -1]))))
            verdict = "not tested (a radial RMS has no chi-square band)"
        else:
            s_mc = float(std[o][-1])
            verdict = "n/a (covariance sigma 0)"
        ratio = s_mc / s_cov if s_cov > 0 else None
        if ratio is not None and o != "horizontal_position":
            n_tested += 1
            inside = lo <= ratio <= hi
            n_in += int(inside)
            verdict = "inside the band" if inside else "outside the band"
        rows.append(
            (
                o,
                report_unit(o),
                s_cov,
                s_mc,
                ratio,
                float(mean[o][-1]) if o in mean else None,
                verdict,
            )
        )
    return rows, n_in, n_tested


def _figure(ctx: Context, mc: Any, n: int) -> Figure:
    t = np.asarray(ctx.budget.time)
    tmc = np.asarray(mc.time_s)
    series = [
        Series(
            "one sigma, linear covariance",
            linear_to_report(ctx.budget.covariance.sigma()),
            t,
            SIGMA,
            band=True,
        ),
        Series(
            f"Monte Carlo sample std ({n} runs)",
            mc_report(mc, "std"),
            tmc,
            {"color": "#1f4e79", "lw": 1.6},
        ),
        Series(
            "Monte Carlo sample mean",
            mc_report(mc, "mean"),
            tmc,
            {"color": "#2a9d8f", "lw": 1.1, "ls": "--"},
        ),
    ]
    png = ctx.render(
        plot_error_grid,
        "monte_carlo_vs_covariance",
        series,
        unit_map(),
        title=f"Monte Carlo ({n} nonlinear runs) versus linear covariance",
        segments=ctx.trajectory.segments,
    )
    ctx.keep("monte_carlo_vs_covariance", series)
    return Figure(
        png,
        "Monte Carlo sample standard deviation and mean against the covariance one-sigma envelope.",
        label="fig:mc",
    )


def monte_carlo_section(ctx: Context) -> Section:
    """Monte Carlo against covariance at the nominal set.

    Parameters
    ----------
    ctx : Context

    Returns
    -------
    Section
    """
    sec = Section("Validation: Monte Carlo against the covariance", "monte-carlo")
    n = int(ctx.mc_runs)
    if n < 2:
        sec.add("Monte Carlo was not run for this report (<code>--runs 0</code>).")
        return sec
    mc = run_monte_carlo(ctx)
    lo, hi = chi2_band(n)
    rows, n_in, n_tested = _rows(ctx, mc, n)
    a = ctx.scenario.analysis
    sec.add(
        f"{n} nonlinear runs with every constant term drawn N(0, tolerance^2) and the noise terms "
        f"on (seed {ctx.seed}; the full N = {a.monte_carlo_runs} is <code>linerr validate</code>). "
        f"Test: the sample standard deviation of {n} Gaussian draws lies within "
        f"[{lo:.3f}, {hi:.3f}] times the true sigma with 95 % probability, so each ratio below is "
        f"inside that band or not; <b>{n_in} of {n_tested}</b> are inside (about "
        f"{0.95 * n_tested:.1f} expected if the covariance is right). The mean includes the "
        "deterministic computational error, which the covariance does not model."
    )
    sec.add(
        num_table(
            "validation_monte_carlo",
            f"Monte Carlo ({n} runs) versus linear covariance at t = "
            f"{ctx.budget.time[-1] / 60:.0f} min",
            (
                "output",
                "unit",
                "covariance sigma",
                "Monte Carlo std",
                "ratio MC / cov",
                "MC mean",
                "95 % band test",
            ),
            rows,
            label="tab:mc",
        )
    )
    ctx.data.setdefault("validation", {})["monte_carlo"] = {
        "n_runs": n,
        "band_95": [lo, hi],
        "inside": n_in,
        "tested": n_tested,
    }
    sec.add(_figure(ctx, mc, n))
    return sec
