"""The validation report: Markdown with PNG figures and the JSON, written atomically."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from linerr.fileio import output_folder, save_figure, write_json, write_text
from linerr.nav.montecarlo import DEFAULT_WORKERS
from linerr.validate.metrics import NRMS_BAR, VALIDATION_OUTPUTS
from linerr.validate.montecarlo import MC_OUTPUTS
from linerr.validate.thesis import THESIS_DIFFERENCE_NOTE

__all__ = ["write_validation_report"]

OVERLAY_OUTPUTS = ("yaw", "v_north", "v_east", "lat", "lon", "alt")


def _save(fig: Any, path: Path) -> None:
    save_figure(fig, path, dpi=110, bbox_inches="tight")


def _fig_overlays(result: Any, out: Path) -> list[Path]:
    from matplotlib.figure import Figure

    paths = []
    for dur in result.durations:
        keys = [k for k in result.overlays if k[0] == dur]
        if not keys:
            continue
        fig = Figure(figsize=(3.2 * len(OVERLAY_OUTPUTS), 2.4 * len(keys)))
        axes = fig.subplots(len(keys), len(OVERLAY_OUTPUTS))
        axes = np.atleast_2d(axes)
        for i, key in enumerate(keys):
            t, hist = result.overlays[key]
            for j, o in enumerate(OVERLAY_OUTPUTS):
                ax = axes[i, j]
                lin, nl = hist[o]
                ax.plot(t / 60, nl, "k-", lw=1.6, label="nonlinear - ideal")
                ax.plot(t / 60, lin, "r--", lw=1.0, label="linear")
                ax.set_title(f"{key[1]}: {o}", fontsize=8)
                ax.tick_params(labelsize=7)
        axes[0, 0].legend(fontsize=7)
        for ax in axes[-1]:
            ax.set_xlabel("time, min", fontsize=8)
        fig.suptitle(f"Linear vs nonlinear, groups at tolerance, {dur / 60:g} min (SI)")
        p = out / "figures" / f"overlay_{dur:g}s.png"
        _save(fig, p)
        paths.append(p)
    return paths


def _fig_heatmap(result: Any, out: Path) -> list[Path]:
    from matplotlib.figure import Figure

    paths = []
    for dur in result.durations:
        rows = [c for c in result.cases if c.duration == dur and c.case.kind in ("source", "group")]
        labels = list(dict.fromkeys(c.case.label for c in rows))
        M = np.full((len(labels), len(VALIDATION_OUTPUTS)), np.nan)
        for c in rows:
            if c.scored and np.isfinite(c.nrms) and c.nrms > 0:
                M[labels.index(c.case.label), VALIDATION_OUTPUTS.index(c.output)] = np.log10(c.nrms)
        fig = Figure(figsize=(8, 0.22 * len(labels) + 1.5))
        ax = fig.subplots()
        im = ax.imshow(M, aspect="auto", cmap="viridis", vmin=-7, vmax=-1)
        ax.set_yticks(range(len(labels)), labels, fontsize=6)
        ax.set_xticks(range(len(VALIDATION_OUTPUTS)), VALIDATION_OUTPUTS, rotation=45, fontsize=7)
        fig.colorbar(im, ax=ax, label="log10 NRMS (blank: below the noise floor)")
        ax.set_title(f"NRMS per source and output, {dur / 60:g} min (bar: -2 pos/vel, -1.7 att)")
        p = out / "figures" / f"nrms_{dur:g}s.png"
        _save(fig, p)
        paths.append(p)
    return paths


def _fig_mc(result: Any, out: Path) -> list[Path]:
    from matplotlib.figure import Figure

    if not result.monte_carlo:
        return []
    fig = Figure(figsize=(12, 9.5))
    axes = fig.subplots(3, 3, sharex=True)
    for ax, o in zip(axes.ravel(), MC_OUTPUTS, strict=True):
        edges: list[float] = []
        for s in result.monte_carlo:
            m = s.outputs[o]
            r = np.where(m.tested, m.ratio, np.nan)
            (line,) = ax.plot(m.time / 60, r, lw=0.8, label=f"seed {s.seed}")
            lo_t, hi_t = m.simultaneous_band()
            if m.n_tested:  # the band's extent, less its widest 2 % (the first seconds)
                edges += [float(np.nanquantile(lo_t, 0.02)), float(np.nanquantile(hi_t, 0.98))]
            ax.plot(m.time / 60, lo_t, color=line.get_color(), lw=0.6, ls="--")
            ax.plot(m.time / 60, hi_t, color=line.get_color(), lw=0.6, ls="--")
        lo, hi = result.monte_carlo[0].outputs[o].band
        ax.axhline(lo, color="k", ls=":", lw=1)
        ax.axhline(hi, color="k", ls=":", lw=1)
        ax.axhline(1.0, color="0.6", lw=0.6)
        worst = max(
            (s.outputs[o].max_statistic / s.outputs[o].critical for s in result.monte_carlo),
            default=float("nan"),
        )
        ax.set_title(
            f"{o}: max |z| / c = {worst:.2f} (worst seed)\n"
            f"{100 * result.mc_fraction(o):.1f} % of times in the pointwise band",
            fontsize=9,
        )
        ax.set_ylim(min([0.8, lo - 0.03, *edges]) - 0.02, max([1.2, hi + 0.03, *edges]) + 0.02)
    handles, labels = axes[0, 0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=len(labels), fontsize=8)
    for ax in axes[-1]:
        ax.set_xlabel("time, min")
    fig.suptitle(
        f"Linear sigma / Monte Carlo sample sigma, N = {result.mc_n_runs}\ndashed: each seed's "
        f"{100 * result.mc_confidence:g} % simultaneous band (the verdict); dotted: the "
        "pointwise chi-square band"
    )
    fig.subplots_adjust(top=0.88, bottom=0.1, hspace=0.45, wspace=0.25)
    p = out / "figures" / "monte_carlo.png"
    _save(fig, p)
    return [p]


def _fig_analytic(result: Any, out: Path) -> list[Path]:
    from matplotlib.figure import Figure

    if not result.analytic:
        return []
    fig = Figure(figsize=(4 * len(result.analytic), 3))
    axes = fig.subplots(1, len(result.analytic))
    for ax, a in zip(np.atleast_1d(axes), result.analytic, strict=True):
        ax.plot(a.time / 60, a.formula_values, "k-", lw=2, label="formula")
        ax.plot(a.time / 60, a.linear_values, "r--", lw=1, label="linear")
        ax.plot(a.time / 60, a.nonlinear_values, "b:", lw=1, label="nonlinear")
        ax.set_title(f"{a.name}: {a.formula}", fontsize=8)
        ax.set_xlabel("time, min")
    np.atleast_1d(axes)[0].legend(fontsize=7)
    p = out / "figures" / "analytic.png"
    _save(fig, p)
    return [p]


def _g(x: Any, fmt: str = ".3g") -> str:
    return "-" if x is None else format(x, fmt)


def _markdown(result: Any, d: dict[str, Any], figs: dict[str, list[Path]], out: Path) -> str:
    u = d["units"]
    s = d["summary"]
    L: list[str] = []
    sc = d["scenario"]
    L.append(f"# linerr validation report: {sc['name']}\n")
    L.append(
        f"Scenario `{sc['source']}` (sha256 {sc['sha256'][:12]}), sensor set "
        f"`{sc['sensor_set']}`, algorithm `{sc['algorithm']}`, alignment "
        f"`{sc.get('alignment', {}).get('mode', 'truth')}`. Overall: "
        f"**{'PASS' if s['passed'] else 'FAIL'}**.\n"
    )
    L.append("## Summary\n")
    L.append("| class | bar | worst NRMS | case | output | duration |")
    L.append("|---|---|---|---|---|---|")
    for cls, w in s["worst_nrms"].items():
        L.append(
            f"| {cls} | {w['bar']:.0%} | {w['nrms']:.2e} | {w['case']} | {w['output']} | "
            f"{w['duration_s'] / 60:g} min |"
        )
    if s["failures"]:
        L.append("\n**Cases over the bar (route to the linear model):**\n")
        for f in s["failures"]:
            L.append(
                f"- {f['case']} / {f['output']} at {f['duration_s'] / 60:g} min: NRMS "
                f"{f['nrms']:.3e} > {f['bar']:.0%}"
            )
    else:
        L.append("\nEvery scored output of every source, group and group at 50 % meets the bar.")
    if s["worst_nrms_10x"]:
        L.append("\nAt 10 x tolerance (where linearity starts to fail; not held to the bar):\n")
        L.append("| class | worst NRMS | case | output |")
        L.append("|---|---|---|---|")
        for cls, w in s["worst_nrms_10x"].items():
            L.append(f"| {cls} | {w['nrms']:.2e} | {w['case']} | {w['output']} |")
    else:
        L.append("\nThe 10 x tolerance cases were not run.")
    L.append("\n## Method\n")
    L.append(
        "Each case switches on the named deterministic sensor terms (at tolerance, 50 % or "
        "10 x) in the nonlinear simulator; its error is the run minus the ideal-sensor run of "
        "the same algorithm, so the algorithm's computational error is not charged to the linear "
        "model. NRMS = rms(linear - nonlinear) / rms(nonlinear) over the profile; peak and final "
        "differences are in the units below. An output is scored only when the RMS of its "
        "nonlinear response exceeds its noise floor: one gyro pulse (attitude), one accelerometer "
        "pulse (velocity), and the Schuler position amplitude pulse/ws of that pulse (position). "
        "Random walk and quantization are stochastic and validated by the Monte Carlo.\n"
    )
    L.append("| output | floor | unit |")
    L.append("|---|---|---|")
    for o, v in d["floors"].items():
        L.append(f"| {o} | {v:.3g} | {u[o]} |")
    L.append("\n## Computational error (ideal sensors, peak over the profile)\n")
    L.append(
        "| output | "
        + " | ".join(f"{k} s" for k in d["computational_error_by_duration"])
        + " | unit |"
    )
    L.append("|---|" + "---|" * (len(d["computational_error_by_duration"]) + 1))
    for o in VALIDATION_OUTPUTS:
        vals = [e[o] for e in d["computational_error_by_duration"].values()]
        L.append(f"| {o} | " + " | ".join(f"{v:.3g}" for v in vals) + f" | {u[o]} |")
    L.append("\n## Linear versus nonlinear\n")
    for p in figs["overlay"] + figs["heatmap"]:
        L.append(f"![{p.stem}]({p.relative_to(out).as_posix()})\n")
    for dur in result.durations:
        L.append(f"\n### Cases, {dur / 60:g} min (NRMS; `-` = below the noise floor)\n")
        L.append("| case | " + " | ".join(VALIDATION_OUTPUTS) + " |")
        L.append("|---|" + "---|" * len(VALIDATION_OUTPUTS))
        rows: dict[str, dict[str, Any]] = {}
        for c in result.cases:
            if c.duration == dur:
                rows.setdefault(c.case.label, {})[c.output] = c
        for label, cs in rows.items():
            cells = []
            for o in VALIDATION_OUTPUTS:
                c = cs[o]
                cell = f"{c.nrms:.1e}" if c.scored else "-"
                if c.agreement == "within one pulse":
                    cell += " (p)"
                if c.passed is False:
                    cell = f"**{cell}**"
                cells.append(cell)
            L.append(f"| {label} | " + " | ".join(cells) + " |")
    L.append("\nBars: NRMS <= " + ", ".join(f"{k} {v:.0%}" for k, v in NRMS_BAR.items()) + ".")
    L.append(
        "(p): above the NRMS bar but agrees within one pulse, rms(lin - nl) <= the output's "
        "noise floor (a near-cancelling net response; linerr.validate.metrics)."
    )
    L.append(
        "Peak and final differences of every case are in the JSON (`cases`), in "
        + ", ".join(sorted(set(u.values())))
        + ".\n"
    )
    mc = d["monte_carlo"]
    L.append("## Monte Carlo versus covariance\n")
    if mc.get("per_seed"):
        L.append(
            f"N = {mc['n_runs']} nonlinear runs per seed (every term drawn, random walk and "
            f"quantization on), {mc['duration_s'] / 60:g} min, against the linear one-sigma of "
            f"every source. Pointwise band of linear sigma / sample sigma at "
            f"{100 * mc['confidence']:g} %: [{mc['band'][0]:.4f}, {mc['band'][1]:.4f}]. "
            f"Rule: {mc['multiple_comparison_rule']}. "
            f"Result: **{'PASS' if mc['passed'] else 'FAIL'}**.\n"
        )
        L.append(
            "Each cell: max |z| over the tested times / the family's simultaneous critical value "
            "c (pass: max |z| <= c), then the fraction of tested times inside the pointwise "
            "band.\n"
        )
        L.append(
            "| output | "
            + " | ".join(f"seed {p['seed']}" for p in mc["per_seed"])
            + " | held to bar |"
        )
        L.append("|---|" + "---|" * (len(mc["per_seed"]) + 1))
        for o in MC_OUTPUTS:
            L.append(
                f"| {o} | "
                + " | ".join(_mc_cell(p, o) for p in mc["per_seed"])
                + f" | {'yes' if o in mc['bar_outputs'] else 'reported'} |"
            )
        for p in figs["mc"]:
            L.append(f"\n![monte carlo]({p.relative_to(out).as_posix()})\n")
    else:
        L.append("Not run.\n")
    L.append("## Analytic cases\n")
    if d["analytic"]:
        L.append("| case | formula | expected | linear error | nonlinear | tolerances | pass |")
        L.append("|---|---|---|---|---|---|---|")
        for a in d["analytic"]:
            L.append(
                f"| {a['name']} | {a['formula']} | {a['expected']:.4g} | {a['linear_error']:.2e} "
                f"| {a['nonlinear_error']:.3g} | {a['linear_tol']:g} / {a['nonlinear_tol']:g} | "
                f"{'yes' if a['passed'] else 'NO'} |"
            )
        L.append(
            "\nErrors are relative to the formula's peak (Schuler period: relative period error; "
            "random walk, nonlinear column: Monte Carlo max |z| over its 99 % simultaneous "
            "critical value).\n"
        )
        for p in figs["analytic"]:
            L.append(f"![analytic]({p.relative_to(out).as_posix()})\n")
    L.append("## Thesis comparison\n")
    if d["thesis"]:
        L.append(THESIS_DIFFERENCE_NOTE + "\n")
        L.append("| claim (thesis) | linerr | verdict | comment |")
        L.append("|---|---|---|---|")
        for c in d["thesis"]:
            nums = "; ".join(f"{k} = {v:.4g}" for k, v in c["numbers"].items()) or "-"
            L.append(f"| {c['claim']} | {nums} | {c['verdict']} | {c['sentence']} |")
    else:
        L.append("Not evaluated for this scenario.\n")
    L.append("\n## Structural modes: what the linear model explains\n")
    if d.get("structure"):
        L.append(
            "Bent run minus rigid run, ideal sensors, instruments at the scenario's station; "
            "explained = 1 - rms(nonlinear - linear) / rms(nonlinear) for the first-order bending "
            "inputs and with the algorithm's coning/sculling rectification added (`-`: the "
            "nonlinear error is below the noise floor, nothing to explain). Reported, not scored.\n"
        )
        L.append(
            "| sensing | station [m] | output | rms (SI) | explained, first | + rectification |"
        )
        L.append("|---|---|---|---|---|---|")
        for c in d["structure"]:
            for o, rms in c["rms"].items():
                first = c["explained"].get("first", {}).get(o)
                second = c["explained"].get("second", {}).get(o)
                L.append(
                    f"| {c['coupling']} | {c['station_m']:g} | {o} | {rms:.3g} | "
                    f"{'-' if first is None else f'{first:.4f}'} | "
                    f"{'-' if second is None else f'{second:.4f}'} |"
                )
    else:
        L.append("Not run.\n")
    L.append("\nTimings (s): " + ", ".join(f"{k} {v:.1f}" for k, v in d["seconds"].items()) + ".\n")
    return "\n".join(L) + "\n"


_FIGURES = {
    "overlay": _fig_overlays,  # the largest first: it sets the pool's finish
    "heatmap": _fig_heatmap,
    "mc": _fig_mc,
    "analytic": _fig_analytic,
}


def _draw_figure(shared: tuple[Any, Path], name: str) -> list[Path]:  # in a pool worker
    result, out = shared
    return _FIGURES[name](result, out)


def _draw_figures(result: Any, out: Path, workers: int) -> dict[str, list[Path]]:
    """Every figure of the report, on ``workers`` processes (:func:`linerr.pool.pool_map`):
    matplotlib's drawing and PNG encoding are most of the report's time."""
    names = list(_FIGURES)
    if workers <= 1:
        return {name: _FIGURES[name](result, out) for name in names}
    from linerr.pool import pool_map

    drawn = {names[i]: paths for i, paths in pool_map(_draw_figure, (result, out), names, workers)}
    return {name: drawn[name] for name in names}


def write_validation_report(
    result: Any,
    out_dir: str | Path,
    *,
    units: str = "report",
    force: bool = False,
    workers: int = DEFAULT_WORKERS,
) -> Path:
    """Write ``validation.md``, ``validation.json`` and ``figures/*.png`` into ``out_dir``.

    The folder is published whole by :func:`linerr.fileio.output_folder`: built in a temporary
    sibling and swapped in when complete, so a killed run leaves the old report or the new one,
    never a mix.

    Parameters
    ----------
    result : ValidationResult
    out_dir : str or Path
        Created if missing; an earlier linerr validation report there is replaced.
    units : {"report", "si"}
        Units of the tables and the JSON.
    force : bool
        Write into a folder that holds files linerr did not write (they are kept).
    workers : int
        Processes that draw the four figures (1: in this process); the same files either way.

    Returns
    -------
    Path
        The Markdown report.

    Raises
    ------
    linerr.fileio.OutputError
        If ``out_dir`` holds files linerr did not write and ``force`` is false.
    """
    d = result.to_dict(units)
    with output_folder(out_dir, kind="validation", force=force) as out:
        (out / "figures").mkdir()
        figs = _draw_figures(result, out, workers)
        write_json(out / "validation.json", d)
        write_text(out / "validation.md", _markdown(result, d, figs, out))
    return Path(out_dir) / "validation.md"


def _mc_cell(seed: dict[str, Any], output: str) -> str:
    """``max|z| / c (fraction inside)`` of one output of one seed, for the Monte Carlo table."""
    z = seed["max_statistic"][output]
    c = seed["critical"][output]
    frac = seed["fraction_inside"][output]
    if z is None or c is None:
        return "not tested"
    verdict = "" if z <= c else " **over**"
    return f"{z:.2f} / {c:.2f}{verdict} ({100 * (frac or 0):.1f} %)"
