"""Section: the error budget (per-group one-sigma tables, shares, envelopes, CEP)."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from linerr.report.context import Context, linear_to_report, num_table, report_unit, sim_to_report
from linerr.report.document import Figure, Section
from linerr.report.figures import Series, plot_budget_bars, plot_cep, plot_error_grid
from linerr.report.sections.common import (
    BUDGET_OUTPUTS,
    LIN,
    NONLIN,
    SIGMA,
    chosen_times,
    deterministic_selection,
    term_groups,
    unit_map,
)

__all__ = ["budget_section", "group_variances", "horizontal_bound"]

FloatArray = NDArray[np.float64]

_SHARE_OUTPUTS = ("roll", "yaw", "v_north", "v_east", "horizontal_position", "alt")


def group_variances(budget: Any, k: int) -> dict[str, FloatArray]:
    """Term group -> (11,) variance contributions (SI^2) at output index ``k`` (groups from the
    sources' dotted names, so any new term appears)."""
    cov = budget.covariance
    v = cov.variance_at(k)
    out: dict[str, FloatArray] = {}
    for s, name in enumerate(cov.names):
        g = ".".join(name.split(".")[:2])
        out[g] = out.get(g, np.zeros(v.shape[0])) + v[:, s]
    return {g: x for g, x in out.items() if np.any(x > 0)}


def _row_values(var: FloatArray) -> dict[str, float]:
    """Report-unit one-sigma values of the budget outputs from an (11,) variance vector."""
    from linerr.errormodel.layout import LINEAR_OUTPUTS

    idx = {n: i for i, n in enumerate(LINEAR_OUTPUTS)}
    sd = {o: np.sqrt(max(var[idx[o]], 0.0)) for o in LINEAR_OUTPUTS}
    sd["horizontal_position"] = float(np.sqrt(max(var[idx["north"]] + var[idx["east"]], 0.0)))
    rep = linear_to_report({k: np.array([v]) for k, v in sd.items()})
    return {o: float(rep[o][0]) for o in BUDGET_OUTPUTS}


def _share(var: FloatArray, total: FloatArray, output: str) -> float:
    from linerr.errormodel.layout import LINEAR_OUTPUTS

    idx = {n: i for i, n in enumerate(LINEAR_OUTPUTS)}
    if output == "horizontal_position":
        num = var[idx["north"]] + var[idx["east"]]
        den = total[idx["north"]] + total[idx["east"]]
    else:
        num, den = var[idx[output]], total[idx[output]]
    return float(100.0 * num / den) if den > 0 else 0.0


def _budget_tables(
    ctx: Context, sec: Section, times: list[float]
) -> dict[str, dict[str, list[float]]]:
    b = ctx.budget
    t = np.asarray(b.time)
    shares: dict[str, dict[str, list[float]]] = {o: {} for o in _SHARE_OUTPUTS}
    for tt in times:
        k = int(np.argmin(np.abs(t - tt)))
        gv = group_variances(b, k)
        total: FloatArray = np.sum(np.array(list(gv.values())), axis=0)
        rows: list[tuple[Any, ...]] = []
        for g, var in gv.items():
            vals = _row_values(var)
            rows.append((g, *[vals[o] for o in BUDGET_OUTPUTS]))
        tv = _row_values(total)
        rows.append(("total (RSS)", *[tv[o] for o in BUDGET_OUTPUTS]))
        sec.add(
            num_table(
                f"budget_{round(tt / 60)}min",
                f"One-sigma error budget at t = {tt / 60:.0f} min",
                ("term group", *[f"{o} [{report_unit(o)}]" for o in BUDGET_OUTPUTS]),
                rows,
            )
        )
        for o in shares:
            for g, var in gv.items():
                shares[o].setdefault(g, []).append(_share(var, total, o))
    return shares


def _deterministic_table(ctx: Context) -> Any:
    b = ctx.budget
    last = {}
    for g, kind in term_groups(ctx.sensor_set):
        if kind in ("constant", "lag"):
            h = linear_to_report(b.responses.combine(g))
            last[g] = {o: float(h[o][-1]) for o in BUDGET_OUTPUTS}
    h = linear_to_report(b.responses.combine("all"))
    last["all (deterministic)"] = {o: float(h[o][-1]) for o in BUDGET_OUTPUTS}
    return num_table(
        "deterministic_final",
        f"Deterministic error at t = {b.time[-1] / 60:.0f} min of each term alone (all axes at "
        "sign x tolerance, linear model; signed values)",
        ("term group", *[f"{o} [{report_unit(o)}]" for o in BUDGET_OUTPUTS]),
        [(g, *[v[o] for o in BUDGET_OUTPUTS]) for g, v in last.items()],
    )


def _envelopes(ctx: Context) -> Figure:
    b = ctx.budget
    t = np.asarray(b.time)
    sig = linear_to_report(b.covariance.sigma())
    det = linear_to_report(b.responses.combine("all"))
    allr = ctx.simulate("det:all", only=deterministic_selection(ctx.sensor_set))
    series = [
        Series("one-sigma envelope (covariance, all sources)", sig, t, SIGMA, band=True),
        Series(
            "three sigma (covariance)",
            {o: 3 * v for o, v in sig.items()},
            t,
            {"color": "#219ebc", "lw": 0.9, "ls": "-."},
            mirror=True,
        ),
        Series(
            "all constant terms at tolerance, nonlinear",
            sim_to_report(allr),
            np.asarray(allr.time_s),
            NONLIN,
        ),
        Series("all constant terms at tolerance, linear", det, t, LIN),
    ]
    png = ctx.render(
        plot_error_grid,
        "covariance_envelopes",
        series,
        unit_map(),
        title="Covariance envelopes with the deterministic responses overlaid",
        segments=ctx.trajectory.segments,
    )
    ctx.keep("covariance_envelopes", series)
    return Figure(
        png,
        "Covariance envelopes: one sigma (band) and three sigma (dash-dot) of every error, with "
        "the deterministic 'all errors at tolerance' run (linear dashed, nonlinear solid). The "
        "deterministic run puts every term at its signed tolerance; it need not stay inside one "
        "sigma.",
        label="fig:envelopes",
    )


def horizontal_bound(limits: Any, time_s: FloatArray) -> tuple[FloatArray | None, float | None]:
    """The tightest horizontal-position limit (nmi) over ``time_s`` and its rate (nmi/hr)."""
    from linerr.units import to_unit

    bound = rate = None
    for lim in limits:
        if lim.output == "horizontal_position":
            hb = np.asarray(to_unit(np.array([lim.bound(float(x)) for x in time_s]), "nmi"))
            bound = hb if bound is None else np.fmin(bound, hb)
            if lim.rate is not None:
                rate = float(to_unit(lim.rate * 3600.0, "nmi"))
    return bound, rate


def _cep(ctx: Context, sec: Section, times: list[float]) -> None:
    from linerr.units import to_unit

    b = ctx.budget
    t = np.asarray(b.time)
    cov = b.covariance
    cep = np.asarray(to_unit(cov.cep(), "nmi"))
    rate = np.asarray(to_unit(cov.cep_rate() * 3600.0, "nmi"))
    circ = np.asarray(to_unit(cov.cep_circular(), "nmi"))
    sig = linear_to_report(cov.sigma())
    det = linear_to_report(b.responses.combine("all"))
    hor_bound, rate_lim = horizontal_bound(ctx.scenario.limits, t)
    png = ctx.render(
        plot_cep,
        "cep",
        t,
        cep,
        rate,
        deterministic_nmi=det["horizontal_position"],
        bound_nmi=hor_bound,
        rate_limit_nmi_hr=rate_lim,
        segments=ctx.trajectory.segments,
    )
    sec.add(
        Figure(
            png,
            "CEP (radius holding the horizontal error with probability 0.5, exact for the "
            "elliptical Gaussian) and CEP rate, with the horizontal spec.",
            label="fig:cep",
        )
    )
    rows = []
    for tt in times:
        k = int(np.argmin(np.abs(t - tt)))
        rows.append(
            (
                float(t[k] / 60.0),
                float(cep[k]),
                float(circ[k]),
                float(rate[k]),
                float(sig["horizontal_position"][k]),
                float(det["horizontal_position"][k]),
                None if hor_bound is None else float(hor_bound[k]),
            )
        )
    sec.add(
        num_table(
            "cep",
            "CEP, CEP rate and horizontal error (nmi, nmi/hr)",
            (
                "time [min]",
                "CEP [nmi]",
                "CEP, circular approx. [nmi]",
                "CEP rate [nmi/hr]",
                "radial RMS (1 sigma) [nmi]",
                "deterministic, all [nmi]",
                "spec [nmi]",
            ),
            rows,
            label="tab:cep",
        )
    )
    ctx.data["cep"] = {
        "time_min": [r[0] for r in rows],
        "cep_nmi": [r[1] for r in rows],
        "cep_rate_nmi_hr": [r[3] for r in rows],
    }


def budget_section(ctx: Context) -> Section:
    """Error budget: per-group contributions at chosen times (tables, stacked chart),
    deterministic responses, covariance envelopes, CEP and CEP rate.

    Parameters
    ----------
    ctx : Context

    Returns
    -------
    Section
    """
    sec = Section("Error budget", "budget")
    t = np.asarray(ctx.budget.time)
    times = [tt for tt in chosen_times(float(t[-1])) if tt <= t[-1] + 1e-9]
    sec.add(
        "One-sigma contribution of each term group (all axes of the term, sources independent, "
        "constant terms drawn with their tolerance as one sigma, noise terms at their densities) "
        "to each navigation error, from the linear covariance. The total is the root-sum-square "
        "of the column. Units: deg, ft/s, nmi (latitude / longitude as north / east ground "
        "distance), ft."
    )
    shares = _budget_tables(ctx, sec, times)
    ctx.data["budget_shares_percent"] = {"times_s": times, "shares": shares}
    ctx.say("budget: stacked chart")
    png = ctx.render(
        plot_budget_bars,
        "budget_shares",
        shares,
        times,
        title="Share of each term group in the error variance",
        colors=48,
    )
    sec.add(
        Figure(
            png,
            "Stacked share of each term group in the variance of six errors at the chosen times "
            "(groups below 2 % everywhere merged as 'other').",
            label="fig:shares",
        )
    )
    sec.add(_deterministic_table(ctx))
    ctx.say("budget: covariance envelopes")
    sec.add(_envelopes(ctx))
    _cep(ctx, sec, times)
    return sec
