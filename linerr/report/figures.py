"""Report figures: thesis-style error time histories, budget bars, envelopes, CEP.

Every plot function returns a :class:`matplotlib.figure.Figure`: by default a standalone one
(pyplot is not used, so no backend is selected or switched), or drawn into the caller's empty
``fig``; ``path`` also saves it, and :func:`save_figure` writes the report's PNG (and SVG). The
report style (:data:`REPORT_STYLE`) is applied with :func:`matplotlib.rc_context`, never to the
global rcParams. The functions mark the maneuvers of the trajectory as shaded bands (snap rolls,
dive / pull-up, evasive, loiter) and label the axes with units. matplotlib is imported only when
a figure is drawn.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from linerr.fileio import save_figure as write_figure

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = [
    "GRID_OUTPUTS",
    "OUTPUT_LABELS",
    "REPORT_STYLE",
    "Series",
    "maneuver_bands",
    "plot_budget_bars",
    "plot_cep",
    "plot_error_grid",
    "save_figure",
]

FloatArray = NDArray[np.float64]

GRID_OUTPUTS: tuple[str, ...] = (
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
"""The thesis's nine error outputs, in its panel order (attitude, velocity, position)."""

OUTPUT_LABELS: Mapping[str, str] = {
    "roll": "roll error",
    "pitch": "pitch error",
    "yaw": "yaw (heading) error",
    "v_north": "north velocity error",
    "v_east": "east velocity error",
    "v_up": "vertical velocity error",
    "lat": "latitude error (north distance)",
    "lon": "longitude error (east distance)",
    "alt": "altitude error",
    "horizontal_position": "horizontal position error",
    "cep": "CEP",
}
"""Axis titles of the outputs (latitude / longitude errors are shown as ground distance)."""

_BAND_STYLE: Mapping[str, tuple[str, str]] = {
    "snap_roll": ("#f77f00", "snap roll"),
    "dive": ("#d62828", "dive / pull-up"),
    "pull_up": ("#d62828", "dive / pull-up"),
    "evasive": ("#7b2cbf", "evasive maneuver"),
    "turn": ("#90be6d", "loiter turns"),
}


@dataclass(frozen=True)
class Series:
    """One line of an error figure.

    Attributes
    ----------
    label : str
        Legend text.
    values : Mapping[str, ndarray]
        Output name -> history in report units, shape (n_time,).
    time_s : ndarray
        Instants, s.
    style : Mapping[str, Any]
        matplotlib line keywords (color, linestyle, linewidth).
    band : bool
        Draw as a symmetric +-values band (one-sigma envelope) instead of a line.
    mirror : bool
        Draw the line at +values and at -values (a three-sigma bound).
    reference : bool
        A comparison curve drawn thin that does not set the panel's scale: where it leaves the
        panel, its peak is printed in the panel's corner.
    """

    label: str
    values: Mapping[str, FloatArray]
    time_s: FloatArray
    style: Mapping[str, Any]
    band: bool = False
    mirror: bool = False
    reference: bool = False


REPORT_STYLE: Mapping[str, Any] = {
    "font.size": 10,
    "axes.titlesize": 10.5,
    "axes.labelsize": 10,
    "legend.fontsize": 9.5,
    "svg.hashsalt": "linerr",  # reproducible SVG ids
}
"""matplotlib rcParams of the report figures, applied with :func:`matplotlib.rc_context` while a
figure is drawn and saved (the grid, alpha 0.3, is set on each axes)."""

_GRID_ALPHA = 0.3


def _style() -> Any:
    """The report style as a context manager (imports matplotlib)."""
    import matplotlib

    rc: Any = dict(REPORT_STYLE)  # matplotlib types the keys as a Literal of every rcParam
    return matplotlib.rc_context(rc)


def _new_figure(fig: Figure | None, figsize: tuple[float, float]) -> Figure:
    """``fig`` (a caller's empty figure), else a standalone figure of ``figsize`` inches."""
    from matplotlib.figure import Figure

    return Figure(figsize=figsize) if fig is None else fig


def _grid(ax: Any) -> None:
    ax.grid(True, alpha=_GRID_ALPHA)


DPI = 150
"""Resolution of the report's PNG figures."""


def _save_to(fig: Figure, path: str | Path | None) -> Figure:
    if path is not None:
        with _style():
            write_figure(fig, path, dpi=DPI)
    return fig


def maneuver_bands(segments: Sequence[Any]) -> list[tuple[float, float, str, str]]:
    """Maneuver spans worth marking on a time axis.

    Parameters
    ----------
    segments : sequence of SegmentSpan
        ``trajectory.segments`` (``kind``, ``label``, ``t_start``, ``t_end`` in s).

    Returns
    -------
    list of (t_start_s, t_end_s, color, legend label)
    """
    out = []
    for seg in segments:
        key = "evasive" if "evasive" in str(seg.label).lower() else str(seg.kind)
        if key in _BAND_STYLE:
            color, label = _BAND_STYLE[key]
            out.append((float(seg.t_start), float(seg.t_end), color, label))
    return out


def _mark(ax: Any, bands: Sequence[tuple[float, float, str, str]], t_end_s: float) -> None:
    """Shade the maneuvers on a time axis (minutes): one collection of full-height spans, a
    fraction of the cost of one patch per band."""
    from matplotlib.collections import PolyCollection
    from matplotlib.colors import to_rgba

    polys, colors = [], []
    for t0, t1, color, _ in bands:
        if t0 > t_end_s:
            continue
        # Snap rolls last ~2 s: widen the band to stay visible at page width.
        width = max(t1 - t0, t_end_s / 250.0)
        mid = 0.5 * (t0 + t1)
        lo, hi = (mid - width / 2, mid + width / 2) if t1 - t0 < width else (t0, t1)
        alpha = 0.18 if t1 - t0 > t_end_s / 50.0 else 0.35  # narrow bands darker
        x0, x1 = lo / 60.0, hi / 60.0
        polys.append([(x0, 0.0), (x0, 1.0), (x1, 1.0), (x1, 0.0)])
        colors.append(to_rgba(color, alpha))
    if polys:
        spans = PolyCollection(
            polys, facecolors=colors, linewidths=0, zorder=0, transform=ax.get_xaxis_transform()
        )
        ax.add_collection(spans, autolim=False)


def _band_handles(bands: Sequence[tuple[float, float, str, str]], t_end_s: float) -> list[Any]:
    from matplotlib.patches import Patch

    seen: dict[str, str] = {}
    for t0, _, color, label in bands:
        if t0 <= t_end_s and label not in seen:
            seen[label] = color
    return [Patch(color=c, alpha=0.3, label=lab) for lab, c in seen.items()]


PNG_COLORS = 28
"""Palette size of the report's PNGs: line figures use a dozen colours and their antialiased
edges, so an adaptive 24-colour palette keeps them (grid lines included) visually unchanged at
a third of the size
(stacked charts and the profile ask for more)."""


def _quantized_png(fig: Figure, colors: int) -> bytes:
    """The figure rendered at :data:`DPI` (Agg, in memory) as a palette PNG of at most
    ``colors`` colours."""
    import io

    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from PIL import Image

    old_dpi = fig.dpi
    canvas = FigureCanvasAgg(fig)
    try:
        fig.set_dpi(DPI)
        canvas.draw()
        rgba = np.asarray(canvas.buffer_rgba())
        im = Image.fromarray(rgba[..., :3])
    finally:
        fig.set_dpi(old_dpi)
    q = im.quantize(colors=colors, method=Image.Quantize.FASTOCTREE)
    out = io.BytesIO()
    q.save(out, format="PNG", compress_level=6, dpi=(DPI, DPI))
    return out.getvalue()


def save_figure(
    fig: Figure, folder: Path, name: str, *, svg: bool = True, colors: int = PNG_COLORS
) -> Path:
    """Save ``fig`` as ``folder/NAME.png`` (:data:`DPI`, 150 dpi, a palette of ``colors``
    colours) and, optionally, ``.svg`` (vector, full colour).

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    folder : Path
        Created if missing.
    name : str
        File stem.
    svg : bool
        Also write the SVG.
    colors : int
        PNG palette size (2-256).

    Returns
    -------
    Path
        The PNG.
    """
    from linerr.fileio import atomic_open

    folder.mkdir(parents=True, exist_ok=True)
    png = folder / f"{name}.png"
    with _style():
        data = _quantized_png(fig, int(colors))
        with atomic_open(png, "wb") as handle:
            handle.write(data)
        if svg:
            write_figure(fig, folder / f"{name}.svg")
    return png


def plot_error_grid(
    series: Sequence[Series],
    units: Mapping[str, str],
    *,
    title: str,
    segments: Sequence[Any] = (),
    outputs: Sequence[str] = GRID_OUTPUTS,
    bounds: Mapping[str, tuple[FloatArray, FloatArray]] | None = None,
    fig: Figure | None = None,
    path: str | Path | None = None,
) -> Figure:
    """Error time histories on a grid of panels (three per row), thesis style.

    Parameters
    ----------
    series : sequence of Series
        Lines (or bands) drawn on every panel, same colours on all panels.
    units : mapping
        Output -> report unit (axis labels).
    title : str
        Figure title.
    segments : sequence of SegmentSpan
        Maneuvers to shade.
    outputs : sequence of str
        Panels.
    bounds : mapping of output to (time_s, bound), optional
        Spec limits drawn as +-bound (red dotted).
    fig : matplotlib.figure.Figure, optional
        An empty figure to draw into, or one this function drew before with as many panels (its
        panels are emptied and reused: cheaper than new ones); default a new standalone one,
        13 in wide and 2.9 in per row of panels plus 1.3 in for the title and legend.
    path : str or Path, optional
        Also save the figure there (150 dpi; the suffix picks the format).

    Returns
    -------
    matplotlib.figure.Figure
    """
    n = len(outputs)
    ncol = 3 if n >= 3 else n
    nrow = int(np.ceil(n / ncol))
    with _style():
        axes = _reused_panels(fig, nrow, ncol) if fig is not None else None
        if axes is None:
            fig = _new_figure(fig, (13, 2.9 * nrow + 1.3))
            axes = fig.subplots(nrow, ncol, squeeze=False)
        for row in axes:
            for ax in row:
                _grid(ax)
        _draw_error_grid(axes, series, units, title, segments, outputs, bounds)
    return _save_to(axes[0][0].figure, path)


def _reused_panels(fig: Figure, nrow: int, ncol: int) -> Any:
    """The panels of a figure :func:`plot_error_grid` drew before, emptied for the next one
    (None when ``fig`` holds no such grid): their axes, ticks and labels are kept, which saves
    about a quarter of a grid figure's drawing; everything drawn (lines, bands, notes, the
    legend) is removed, the colour cycle, data limits and autoscaling reset."""
    axes = list(fig.axes)
    if not axes or len(axes) != nrow * ncol:
        return None
    spec = axes[0].get_subplotspec()
    if spec is None or spec.get_gridspec().get_geometry() != (nrow, ncol):
        return None
    for legend in list(fig.legends):
        legend.remove()
    for ax in axes:
        for art in [*ax.lines, *ax.collections, *ax.patches, *ax.texts]:
            art.remove()
        ax.set_prop_cycle(None)
        ax.relim()
        ax.set_autoscale_on(True)
        ax.set_visible(True)
        ax.set_xlabel("")
    return np.asarray(axes, dtype=object).reshape(nrow, ncol)


def fixed_layout(
    fig: Figure,
    *,
    legend_rows: int = 0,
    left: float = 0.75,
    hspace: float = 0.35,
    wspace: float = 0.25,
) -> None:
    """A fixed layout (margins in inches, no layout engine: no text-extent passes, a
    fraction of constrained layout's cost): the title on top, a figure legend of
    ``legend_rows`` rows below the panels."""
    w, h = fig.get_size_inches()
    bottom = 0.55 + 0.24 * legend_rows
    fig.subplots_adjust(
        left=left / w,
        right=1.0 - 0.2 / w,
        top=1.0 - 0.55 / h,
        bottom=bottom / h,
        hspace=hspace,
        wspace=wspace,
    )


def _panel_limits(ax: Any, spans: list[FloatArray]) -> None:
    """Y limits from the scale-setting data only (10 % headroom; a flat line gets +-1e-12)."""
    finite = [np.abs(v[np.isfinite(v)]) for v in spans]
    finite = [v for v in finite if v.size]
    if not finite:
        return
    lo = min(float(np.nanmin(v)) for v in spans if np.isfinite(v).any())
    hi = max(float(np.nanmax(v)) for v in spans if np.isfinite(v).any())
    pad = 0.08 * (hi - lo) if hi > lo else max(abs(hi), 1e-12)
    ax.set_ylim(lo - pad, hi + pad)


def _off_scale_note(ax: Any, series: Sequence[Series], out: str) -> None:
    """Print the peak of every reference curve that leaves the panel, in its upper-left corner."""
    lo, hi = ax.get_ylim()
    notes = []
    for s in series:
        if not s.reference or out not in s.values:
            continue
        v = np.asarray(s.values[out], dtype=float)
        v = v[np.isfinite(v)]
        if v.size and (v.max() > hi or v.min() < lo):
            k = int(np.argmax(np.abs(v)))
            notes.append(f"{s.label.split(' (')[0]}: peak {v[k]:.3g}")
    if notes:
        ax.text(
            0.01,
            0.98,
            "off scale: " + "; ".join(notes),
            transform=ax.transAxes,
            va="top",
            ha="left",
            fontsize=7.5,
            color="0.3",
            bbox={"facecolor": "white", "alpha": 0.85, "lw": 0, "pad": 1.5},
        )


def _draw_panel(ax: Any, series: Sequence[Series], out: str) -> None:
    spans: list[FloatArray] = []
    for s in series:
        if out not in s.values:
            continue
        t_min = np.asarray(s.time_s) / 60.0
        v = np.asarray(s.values[out], dtype=float)
        style = dict(s.style)
        if s.reference:
            style["lw"] = min(float(style.get("lw", 1.0)), 1.0)
        if s.band:
            ax.fill_between(t_min, -v, v, label=s.label, lw=0, **style)
            # the band's edges as thin lines of its own colour: under a maneuver's shading the
            # translucent fill alone blends into it (and the PNG palette merges the two)
            edge = {"color": style.get("color", "C0"), "lw": 0.6, "alpha": 0.9}
            ax.plot(t_min, v, **edge)
            ax.plot(t_min, -v, **edge)
            spans += [v, -v]
        else:
            ax.plot(t_min, v, label=s.label, **style)
            if s.mirror:
                ax.plot(t_min, -v, **style)
                spans.append(-v)
            if not s.reference:
                spans.append(v)
    if not spans:  # only references: let them set the scale
        spans = [np.asarray(s.values[out], dtype=float) for s in series if out in s.values]
    _panel_limits(ax, spans)
    _off_scale_note(ax, series, out)


def _fixed_labels(ax: Any, title: str, ylabel: str) -> None:
    """Title and y label at fixed positions: matplotlib then skips the per-draw search for
    their place (a quarter of a grid figure's drawing time); the title is set right, away
    from the y axis's offset text (``1e-4``) on the left."""
    from matplotlib.ticker import MaxNLocator

    ax.set_title(title, y=1.0, pad=4.0, loc="right")
    ax.set_ylabel(ylabel)
    ax.yaxis.set_label_coords(-0.17, 0.5)
    # at most five intervals per axis: fewer tick objects to make and draw, still readable
    ax.xaxis.set_major_locator(MaxNLocator(nbins=6, steps=[1, 2, 5, 10]))
    ax.yaxis.set_major_locator(MaxNLocator(nbins=5))


def _draw_error_grid(
    axes: Any,
    series: Sequence[Series],
    units: Mapping[str, str],
    title: str,
    segments: Sequence[Any],
    outputs: Sequence[str],
    bounds: Mapping[str, tuple[FloatArray, FloatArray]] | None,
) -> None:
    fig = axes[0][0].figure
    n = len(outputs)
    nrow, ncol = axes.shape
    t_end = max(float(s.time_s[-1]) for s in series) if series else 0.0
    bands = maneuver_bands(segments)
    for k, out in enumerate(outputs):
        ax = axes[k // ncol][k % ncol]
        _mark(ax, bands, t_end)
        _draw_panel(ax, series, out)
        if bounds and out in bounds:
            tb, b = bounds[out]
            ylim = ax.get_ylim()
            ax.plot(np.asarray(tb) / 60.0, b, color="#b42318", ls=":", lw=1.3, label="spec limit")
            ax.plot(np.asarray(tb) / 60.0, -np.asarray(b), color="#b42318", ls=":", lw=1.3)
            ax.set_ylim(min(ylim[0], -np.nanmax(b) * 1.05), max(ylim[1], np.nanmax(b) * 1.05))
        _fixed_labels(ax, OUTPUT_LABELS.get(out, out), f"[{units.get(out, '')}]")
        ax.set_xlim(0.0, t_end / 60.0)
        ax.ticklabel_format(axis="y", style="sci", scilimits=(-3, 4), useMathText=False)
        if k // ncol == nrow - 1 or k + ncol >= n:
            ax.set_xlabel("time [min]")
            ax.xaxis.set_label_coords(0.5, -0.13)
    for k in range(n, nrow * ncol):
        axes[k // ncol][k % ncol].set_visible(False)
    handles: list[Any] = []
    labels: list[str] = []
    for row in axes:
        for ax in row:
            for h, lab in zip(*ax.get_legend_handles_labels(), strict=True):
                if lab not in labels and not lab.startswith("_"):
                    handles.append(h)
                    labels.append(lab)
    extra = _band_handles(bands, t_end)
    handles += extra
    labels += [h.get_label() for h in extra]
    fig.suptitle(title, fontsize=12.5, fontweight="bold", y=1.0 - 0.12 / fig.get_figheight())
    ncol_legend = min(len(labels), 4)
    fixed_layout(
        fig,
        legend_rows=int(np.ceil(len(labels) / max(ncol_legend, 1))),
        left=0.95,
        hspace=0.42,
        wspace=0.32,
    )
    fig.legend(handles, labels, loc="lower center", ncol=ncol_legend, frameon=False)


OTHER_SHARE = 2.0
"""Groups whose share stays below this (%) in every panel and at every time are merged as
"other" in the stacked chart."""

_FAMILIES: tuple[tuple[str, ...], ...] = (
    ("#08306b", "#2171b5", "#6baed6", "#9ecae1", "#3f007d", "#807dba"),  # blues / purples
    ("#7f2704", "#d94801", "#fd8d3c", "#fdd0a2", "#8c2d04", "#fe9929"),  # oranges
    ("#00441b", "#238b45", "#74c476", "#c7e9c0", "#005a32", "#41ab5d"),  # greens
    ("#67000d", "#cb181d", "#fb6a4a", "#fcbba1", "#a50f15", "#ef3b2c"),  # reds
)


def merge_small_groups(
    shares: Mapping[str, Mapping[str, Sequence[float]]], threshold: float = OTHER_SHARE
) -> dict[str, dict[str, list[float]]]:
    """Merge the groups below ``threshold`` % everywhere into one ``"other"`` entry.

    Parameters
    ----------
    shares : mapping output -> group -> share (%) per time
    threshold : float
        Percent.

    Returns
    -------
    dict
        The same layout, small groups summed as ``"other"`` (last).
    """
    big: set[str] = set()
    for per in shares.values():
        for g, v in per.items():
            if max(v, default=0.0) >= threshold:
                big.add(g)
    out: dict[str, dict[str, list[float]]] = {}
    for o, per in shares.items():
        row: dict[str, list[float]] = {}
        other: list[float] | None = None
        for g, v in per.items():
            if g in big:
                row[g] = list(v)
            else:
                other = list(v) if other is None else [a + b for a, b in zip(other, v, strict=True)]
        if other is not None:
            row["other"] = other
        out[o] = row
    return out


def group_colors(groups: Sequence[str]) -> dict[str, str]:
    """A colour per group: one hue family per sensor (first dotted part), shades within it, so
    the groups of a sensor read together and no two groups share a colour; ``other`` is grey."""
    sensors: list[str] = []
    for g in groups:
        sensor = g.split(".")[0]
        if g != "other" and sensor not in sensors:
            sensors.append(sensor)
    used: dict[str, int] = {}
    out: dict[str, str] = {}
    for g in groups:
        if g == "other":
            out[g] = "#bdbdbd"
            continue
        sensor = g.split(".")[0]
        fam = _FAMILIES[sensors.index(sensor) % len(_FAMILIES)]
        k = used.get(sensor, 0)
        used[sensor] = k + 1
        out[g] = fam[k % len(fam)]
    return out


def plot_budget_bars(
    shares: Mapping[str, Mapping[str, Sequence[float]]],
    times_s: Sequence[float],
    *,
    title: str,
    fig: Figure | None = None,
    path: str | Path | None = None,
) -> Figure:
    """Stacked bars: share of each source group in each output's variance at chosen times.

    Parameters
    ----------
    shares : mapping output -> group -> share (%) per time
    times_s : sequence of float
        The chosen instants, s.
    title : str
        Figure title.
    fig : matplotlib.figure.Figure, optional
        An empty figure to draw into; default a new standalone one, 13 in wide and 3.6 in per row
        of panels (three per row) plus 1.4 in.
    path : str or Path, optional
        Also save the figure there (150 dpi; the suffix picks the format).

    Returns
    -------
    matplotlib.figure.Figure
    """
    from matplotlib.patches import Rectangle

    outs = list(shares)
    merged = merge_small_groups(shares)
    groups: list[str] = []
    for o in outs:
        for g in merged[o]:
            if g not in groups:
                groups.append(g)
    colors = group_colors(groups)
    ncol = min(len(outs), 3)
    nrow = int(np.ceil(len(outs) / ncol))
    with _style():
        fig = _new_figure(fig, (13, 3.6 * nrow + 1.4))
        axes = fig.subplots(nrow, ncol, squeeze=False)
        for row in axes:
            for ax in row:
                _grid(ax)
        _draw_bars(axes, merged, times_s, outs, groups, colors)
        handles = [Rectangle((0, 0), 1, 1, color=colors[g]) for g in groups]
        fig.suptitle(title, fontsize=12.5, fontweight="bold", y=1.0 - 0.12 / fig.get_figheight())
        fixed_layout(fig, legend_rows=int(np.ceil(len(groups) / 5)), hspace=0.3)
        fig.legend(handles, groups, loc="lower center", ncol=min(len(groups), 5), frameon=False)
    return _save_to(fig, path)


def _draw_bars(
    axes: Any,
    shares: Mapping[str, Mapping[str, Sequence[float]]],
    times_s: Sequence[float],
    outs: Sequence[str],
    groups: Sequence[str],
    colors: Mapping[str, Any],
) -> None:
    nrow, ncol = axes.shape
    x = np.arange(len(times_s))
    labels = [f"{t / 60:.0f} min" for t in times_s]
    for k, o in enumerate(outs):
        ax = axes[k // ncol][k % ncol]
        bottom = np.zeros(len(times_s))
        for g in groups:
            v = np.asarray(shares[o].get(g, [0.0] * len(times_s)), dtype=float)
            ax.bar(x, v, bottom=bottom, color=colors[g], label=g, width=0.6)
            bottom += v
        ax.set_axisbelow(True)
        ax.set_xticks(x, labels)
        ax.set_ylim(0, 100)
        ax.set_ylabel("share of variance [%]")
        ax.set_title(OUTPUT_LABELS.get(o, o))
    for k in range(len(outs), nrow * ncol):
        axes[k // ncol][k % ncol].set_visible(False)


def plot_cep(
    time_s: FloatArray,
    cep_nmi: FloatArray,
    cep_rate_nmi_hr: FloatArray,
    *,
    deterministic_nmi: FloatArray | None = None,
    bound_nmi: FloatArray | None = None,
    rate_limit_nmi_hr: float | None = None,
    segments: Sequence[Any] = (),
    fig: Figure | None = None,
    path: str | Path | None = None,
) -> Figure:
    """CEP and CEP rate against time, with the spec and the deterministic horizontal error.

    Parameters
    ----------
    time_s : ndarray, shape (n,)
        Instants, s.
    cep_nmi, cep_rate_nmi_hr : ndarray, shape (n,)
        CEP (nmi) and CEP rate (nmi/hr).
    deterministic_nmi : ndarray, shape (n,), optional
        Horizontal error of the deterministic run (all terms at tolerance), nmi.
    bound_nmi : ndarray, shape (n,), optional
        Horizontal-position spec limit, nmi.
    rate_limit_nmi_hr : float, optional
        The spec's rate, nmi/hr.
    segments : sequence of SegmentSpan
        Maneuvers to shade.
    fig : matplotlib.figure.Figure, optional
        An empty figure to draw the two panels into; default a new standalone 13 x 4.6 in one.
    path : str or Path, optional
        Also save the figure there (150 dpi; the suffix picks the format).

    Returns
    -------
    matplotlib.figure.Figure
    """
    with _style():
        fig = _new_figure(fig, (13, 4.8))
        a1, a2 = fig.subplots(1, 2)
        fig.subplots_adjust(left=0.06, right=0.99, top=0.93, bottom=0.3, wspace=0.15)
        _grid(a1)
        _grid(a2)
        _draw_cep(
            (a1, a2),
            time_s,
            cep_nmi,
            cep_rate_nmi_hr,
            deterministic_nmi,
            bound_nmi,
            rate_limit_nmi_hr,
            segments,
        )
    return _save_to(fig, path)


def _draw_cep(
    panels: tuple[Any, Any],
    time_s: FloatArray,
    cep_nmi: FloatArray,
    cep_rate_nmi_hr: FloatArray,
    deterministic_nmi: FloatArray | None,
    bound_nmi: FloatArray | None,
    rate_limit_nmi_hr: float | None,
    segments: Sequence[Any],
) -> None:
    a1, a2 = panels
    t = np.asarray(time_s)
    bands = maneuver_bands(segments)
    for ax in (a1, a2):
        _mark(ax, bands, float(t[-1]))
    a1.plot(t / 60, cep_nmi, color="#1f4e79", lw=2, label="CEP (covariance, all sources)")
    if deterministic_nmi is not None:
        a1.plot(
            t / 60,
            deterministic_nmi,
            color="#2a9d8f",
            ls="--",
            lw=1.5,
            label="horizontal error, deterministic (all at tolerance)",
        )
    if bound_nmi is not None:
        a1.plot(t / 60, bound_nmi, color="#b42318", ls=":", lw=1.5, label="spec limit")
    a1.set_title("circular error probable")
    a1.set_ylabel("[nmi]")
    a1.set_xlabel("time [min]")
    start = max(1, int(0.05 * len(t)))
    a2.plot(t[start:] / 60, cep_rate_nmi_hr[start:], color="#1f4e79", lw=2, label="CEP rate")
    if rate_limit_nmi_hr is not None:
        a2.axhline(rate_limit_nmi_hr, color="#b42318", ls=":", lw=1.5, label="spec rate")
    a2.set_title("CEP rate = CEP(t) / t")
    a2.set_ylabel("[nmi/hr]")
    a2.set_xlabel("time [min]")
    for ax in (a1, a2):
        ax.set_xlim(0, t[-1] / 60)
        ax.set_ylim(bottom=0.0)
        # legends below the axes, off the data (the spec-rate line included)
        ax.legend(
            handles=ax.get_legend_handles_labels()[0] + _band_handles(bands, float(t[-1])),
            loc="upper center",
            bbox_to_anchor=(0.5, -0.16),
            ncol=2,
            frameon=False,
            fontsize=8.5,
        )


def pareto_values(result: Any) -> tuple[FloatArray, str]:
    """The swept limit values of a :class:`linerr.allocate.ParetoResult` in report units
    (nmi/hr for a horizontal rate; ft/s, nmi, ... for a maximum) and that unit."""
    from linerr.units import REPORT_UNITS, to_unit

    out = "horizontal_position" if result.output == "cep" else result.output
    unit = str(REPORT_UNITS.get(out, ""))
    v = np.asarray(result.values, dtype=float)
    if result.label.startswith("rate"):
        return np.asarray(to_unit(v * 3600.0, unit), dtype=float), f"{unit}/hr"
    return (np.asarray(to_unit(v, unit), dtype=float), unit) if unit else (v, "SI")


def plot_pareto_front(
    result: Any,
    *,
    nominal_cost: float | None = None,
    halved_cost: float | None = None,
    fig: Figure | None = None,
    path: str | Path | None = None,
) -> Figure:
    """Minimum cost against the swept limit, infeasible limits marked on the axis.

    Parameters
    ----------
    result : linerr.allocate.ParetoResult
    nominal_cost, halved_cost : float, optional
        Costs of the nominal and the all-halved sets (default the result's).
    fig : matplotlib.figure.Figure, optional
        An empty figure; default a new 8 x 4.6 in one.
    path : str or Path, optional
        Also save the figure there.

    Returns
    -------
    matplotlib.figure.Figure
    """
    x, unit = pareto_values(result)
    costs = np.asarray(result.costs, dtype=float)
    ok = np.isfinite(costs)
    nominal = result.nominal_cost if nominal_cost is None else nominal_cost
    halved = result.halved_cost if halved_cost is None else halved_cost
    with _style():
        fig = _new_figure(fig, (8.0, 4.6))
        ax = fig.subplots()
        fig.subplots_adjust(left=0.09, right=0.7, top=0.92, bottom=0.12)
        _grid(ax)
        ax.plot(x[ok], costs[ok], "o-", color="#1f4e79", label="minimum cost")
        if np.any(~ok):
            # on the x axis itself (axes coordinates in y): an infeasible limit has no cost
            ax.plot(
                x[~ok],
                np.zeros((~ok).sum()),
                "x",
                color="#b42318",
                ms=9,
                mew=2,
                clip_on=False,
                transform=ax.get_xaxis_transform(),
                label="infeasible: no tolerance set meets it",
            )
        ax.axhline(nominal, color="0.45", ls=":", label="nominal set")
        ax.axhline(halved, color="#e76f51", ls="--", label="'all halved' set")
        what = OUTPUT_LABELS.get(result.output, result.output).replace(" error", "")
        kind = "rate" if result.label.startswith("rate") else "limit"
        ax.set_xlabel(f"{what} {kind} [{unit}]")
        ax.set_ylabel("cost (the allocation's cost model)")
        ax.set_ylim(bottom=0.0)
        ax.set_title(f"Cost against spec tightness ({result.method} reading)")
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False, fontsize=8.5)
    return _save_to(fig, path)
