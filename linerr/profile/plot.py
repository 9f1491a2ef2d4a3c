"""Profile figure and timeline table (``linerr profile [SCENARIO] --plot FILE.png``)."""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from linerr.earth import FOOT

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from linerr.profile.trajectory import Trajectory

__all__ = ["TIMELINE_COLUMNS", "TIMELINE_FIELDS", "TimelineRow", "plot_profile", "timeline_rows"]


@dataclass(frozen=True)
class TimelineRow:
    """One row of the segment timeline (thesis units); iterating it yields formatted cells."""

    index: int
    kind: str
    label: str
    t_start_s: float
    t_end_s: float
    duration_s: float
    alt_start_ft: float
    alt_end_ft: float
    mach_start: float
    mach_end: float
    heading_end_deg: float
    max_load_factor: float

    def __iter__(self) -> Iterator[str]:
        """Yield the formatted cells in :data:`TIMELINE_COLUMNS` order."""
        for name, _, fmt in TIMELINE_FIELDS:
            yield fmt.format(getattr(self, name))


TIMELINE_FIELDS = (
    ("index", "#", "{:d}"),
    ("kind", "type", "{}"),
    ("label", "label", "{}"),
    ("t_start_s", "start s", "{:.1f}"),
    ("t_end_s", "end s", "{:.1f}"),
    ("duration_s", "length s", "{:.1f}"),
    ("alt_start_ft", "alt0 ft", "{:.0f}"),
    ("alt_end_ft", "alt1 ft", "{:.0f}"),
    ("mach_start", "Mach0", "{:.3f}"),
    ("mach_end", "Mach1", "{:.3f}"),
    ("heading_end_deg", "hdg1 deg", "{:.1f}"),
    ("max_load_factor", "n max g", "{:.2f}"),
)
"""(field, header, format) of each timeline column, in print order."""

TIMELINE_COLUMNS = tuple(header for _, header, _ in TIMELINE_FIELDS)
"""Column headers of the timeline table (iterating a :class:`TimelineRow` gives the cells)."""


def _gap_at_wraps(angle_deg: np.ndarray) -> np.ndarray:
    """The angle history with NaN where it wraps (a jump over 180 deg), so a plot shows a gap
    instead of a vertical line across the panel."""
    out = np.array(angle_deg, dtype=float)
    out[1:][np.abs(np.diff(out)) > 180.0] = np.nan
    return out


def _heading_deg(psi: float) -> float:
    deg = math.degrees(psi) % 360.0
    return 0.0 if deg > 360.0 - 1e-9 else deg


def timeline_rows(trajectory: Trajectory) -> list[TimelineRow]:
    """Return the segment timeline of a trajectory.

    Parameters
    ----------
    trajectory : Trajectory

    Returns
    -------
    list of TimelineRow
        One row per segment: times (s), altitudes (ft), Mach numbers, final heading (deg, in
        [0, 360)) and the peak normal load factor (g) sampled at 20 Hz within the segment.
    """
    rows = []
    for span in trajectory.segments:
        n = max(3, math.ceil((span.t_end - span.t_start) * 20.0) + 1)
        st = trajectory.evaluate(np.linspace(span.t_start, span.t_end, n))
        rows.append(
            TimelineRow(
                index=span.index,
                kind=span.kind,
                label=span.label,
                t_start_s=span.t_start,
                t_end_s=span.t_end,
                duration_s=span.t_end - span.t_start,
                alt_start_ft=float(st.alt[0] / FOOT),
                alt_end_ft=float(st.alt[-1] / FOOT),
                mach_start=float(st.mach[0]),
                mach_end=float(st.mach[-1]),
                heading_end_deg=_heading_deg(float(st.heading[-1])),
                max_load_factor=float(st.load_factor.max()),
            )
        )
    return rows


def _timeline_strip(ax: Any, trajectory: Trajectory) -> None:
    """The segment timeline as a strip: one bar per segment on the time axis, coloured by kind,
    numbered as in the timeline table."""
    kinds: dict[str, str] = {}
    for s in trajectory.segments:
        color = kinds.setdefault(s.kind, f"C{len(kinds) % 10}")
        t0, t1 = s.t_start / 60.0, s.t_end / 60.0
        ax.broken_barh([(t0, max(t1 - t0, 1e-3))], (0.0, 1.0), color=color, alpha=0.75)
        if t1 - t0 > trajectory.duration / 60.0 / 60.0:
            ax.text(0.5 * (t0 + t1), 0.5, str(s.index), ha="center", va="center", fontsize=7)
    ax.set_yticks([])
    ax.set_xlim(0.0, trajectory.duration / 60.0)
    ax.set_ylim(0.0, 1.0)
    ax.set_xlabel("time, min")
    ax.set_title("segment timeline (numbers as in the timeline table)", loc="right", fontsize=9)
    from matplotlib.patches import Patch

    handles = [Patch(color=c, alpha=0.75, label=k.replace("_", " ")) for k, c in kinds.items()]
    ax.legend(
        handles=handles,
        loc="lower left",
        bbox_to_anchor=(0.0, 1.12),
        ncol=8,
        frameon=False,
        fontsize=8,
    )


def plot_profile(
    trajectory: Trajectory,
    path: str | Path | None = None,
    *,
    fig: Figure | None = None,
    rate: float = 10.0,
) -> Figure:
    """Draw the profile figure.

    Panels: altitude, speed and Mach, flight-path angle, roll, pitch, heading, load factor, body
    rates ``omega_ib^b`` and the ground track (north/east distance from the start, nmi), with the
    segment timeline as its own strip (roll unwrapped, so a snap roll reads as a full turn).
    Segment boundaries are marked. The library does not use pyplot
    (and so never selects a backend): without ``fig`` the figure is a standalone
    :class:`matplotlib.figure.Figure`, which saves anywhere and displays in a notebook.

    Parameters
    ----------
    trajectory : Trajectory
    path : str or Path, optional
        Also save the figure to this image file (PNG, SVG or PDF by extension; 110 dpi).
    fig : matplotlib.figure.Figure, optional
        An empty figure to draw the panels (4 x 2, the ground track, the timeline strip)
        into (e.g. ``plt.figure(figsize=(13,
        15))``); default a new 13 x 15 in figure.
    rate : float
        Plot sampling rate, Hz (snap rolls are always sampled at >= 50 Hz).

    Returns
    -------
    matplotlib.figure.Figure
        The figure drawn.
    """
    from matplotlib.figure import Figure

    t_end = trajectory.duration
    t = np.linspace(0.0, t_end, int(t_end * rate) + 1)
    extra = [
        np.linspace(s.t_start, s.t_end, 200) for s in trajectory.segments if s.kind == "snap_roll"
    ]
    t = np.unique(np.concatenate([t, *extra]))
    st = trajectory.evaluate(t)
    tm = t / 60.0
    deg = np.degrees
    if fig is None:
        fig = Figure(figsize=(13, 15))
    # a fixed layout (no layout engine: a fraction of its cost), margins for the 13 x 15 in figure
    gs = fig.add_gridspec(
        6,
        2,
        height_ratios=(1, 1, 1, 1, 1.15, 0.32),
        left=0.07,
        right=0.93,
        top=0.955,
        bottom=0.035,
        hspace=0.5,
        wspace=0.25,
    )
    ax = [fig.add_subplot(gs[i // 2, i % 2]) for i in range(8)]
    ax += [fig.add_subplot(gs[4, :]), fig.add_subplot(gs[5, :])]
    ax[0].plot(tm, st.alt / FOOT)
    ax[0].set_ylabel("altitude, ft")
    ax[1].plot(tm, st.speed / FOOT, label="true airspeed")
    ax[1].set_ylabel("TAS, ft/s")
    twin = ax[1].twinx()
    twin.plot(tm, st.mach, color="C1")
    twin.set_ylabel("Mach", color="C1")
    ax[2].plot(tm, deg(st.flight_path))
    ax[2].set_ylabel("flight-path angle, deg")
    ax[3].plot(tm, deg(np.unwrap(st.euler[:, 0])))
    ax[3].set_ylabel("roll, deg (unwrapped)")
    ax[4].plot(tm, deg(st.euler[:, 1]))
    ax[4].set_ylabel("pitch, deg")
    ax[5].plot(tm, _gap_at_wraps(deg(st.euler[:, 2]) % 360.0))
    ax[5].set_ylabel("heading, deg (0-360)")
    ax[6].plot(tm, st.load_factor)
    ax[6].set_ylabel("load factor -f_z / g_ref, g")
    for i, name in enumerate("pqr"):
        ax[7].plot(tm, deg(st.omega_ib_b[:, i]), label=name)
    ax[7].set_ylabel("body rate w_ib^b, deg/s")
    ax[7].legend(loc="upper right")
    R = trajectory.earth.a
    north = (st.lat - st.lat[0]) * R / 1852.0
    east = (st.lon - st.lon[0]) * R * np.cos(st.lat[0]) / 1852.0
    ax[8].plot(east, north)
    ax[8].set_xlabel("east, nmi")
    ax[8].set_ylabel("north, nmi")
    ax[8].set_aspect("equal", adjustable="datalim")
    ax[8].set_title("ground track")
    for a in ax[:8]:
        for s in trajectory.segments:
            a.axvline(s.t_start / 60.0, color="0.85", linewidth=0.6, zorder=0)
        a.set_xlabel("time, min")
        a.grid(True, alpha=0.3)
    _timeline_strip(ax[9], trajectory)
    name = trajectory.profile.name if trajectory.profile is not None else "profile"
    fig.suptitle(
        f"Flight profile '{name}': {t_end / 60.0:.1f} min, earth model {trajectory.earth.name}"
    )
    if path is not None:
        from linerr.fileio import save_figure

        save_figure(fig, path, dpi=110)
    return fig
