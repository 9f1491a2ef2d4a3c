"""Shared state of one report build: the scenario, its trajectory, the budget, cached runs.

Also the small helpers every section uses: unit conversion of linear and nonlinear histories
into report units, number formatting for tables (the same function the tests use to check that
the HTML tables print the CSV data), and numeric-table construction.
"""

from __future__ import annotations

import html
import time as _time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from linerr.outputs import THESIS_OUTPUTS
from linerr.report.document import Table

__all__ = [
    "OUT9",
    "Context",
    "fmt_num",
    "linear_to_report",
    "num_table",
    "report_unit",
    "sim_to_report",
]

FloatArray = NDArray[np.float64]

OUT9: tuple[str, ...] = THESIS_OUTPUTS


def fmt_num(value: Any) -> str:
    """Format one table number: 4 significant digits, ``"n/a"`` for None / NaN.

    Parameters
    ----------
    value : int, float or None

    Returns
    -------
    str
    """
    if value is None:
        return "n/a"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, int | np.integer):
        return str(int(value))
    v = float(value)
    if not np.isfinite(v):
        return "n/a"
    text = f"{v:.4g}"
    return "0" if text in ("-0", "0") else text


def num_table(
    name: str,
    caption: str,
    columns: Sequence[str],
    rows: Sequence[Sequence[Any]],
    *,
    label: str = "",
) -> Table:
    """A table whose numeric cells are printed with :func:`fmt_num` and kept raw for the CSV.

    Strings are printed as they are (HTML-escaped by the template unless marked); numbers (int,
    float, None) are formatted. The CSV holds the unformatted numbers, so every printed number
    is reproducible from it.

    Parameters
    ----------
    name : str
        Table name (the CSV file stem).
    caption : str
    columns : sequence of str
        Column headers.
    rows : sequence of sequences
        Cells: strings, or numbers (int, float, None).
    label : str
        Cross-reference label (default ``tab:NAME``), see :mod:`linerr.report.numbering`.

    Returns
    -------
    Table
    """
    shown: list[tuple[str, ...]] = []
    data: list[tuple[Any, ...]] = []
    for r in rows:
        cells: list[str] = []
        raw: list[Any] = []
        for c in r:
            if isinstance(c, str):
                cells.append(html.escape(c))
                raw.append(c)
            else:
                cells.append(fmt_num(c))
                if c is None or (isinstance(c, float) and not np.isfinite(c)):
                    raw.append("")
                elif isinstance(c, bool):
                    raw.append("yes" if c else "no")
                elif isinstance(c, int | np.integer):
                    raw.append(int(c))
                else:
                    raw.append(repr(float(c)))
        shown.append(tuple(cells))
        data.append(tuple(raw))
    return Table(name, caption, tuple(columns), tuple(shown), tuple(data), label)


def report_unit(output: str) -> str:
    """Report unit of an output (ft, ft/s, nmi, deg).

    Parameters
    ----------
    output : str
        Output name.

    Returns
    -------
    str
    """
    from linerr.units import REPORT_UNITS

    return str(REPORT_UNITS[output])


def linear_to_report(hist: Mapping[str, FloatArray]) -> dict[str, FloatArray]:
    """Linear-model histories (SI, from ``Responses.combine`` / ``Covariance.sigma``) in report
    units; ``lat`` / ``lon`` become the north / east ground distances in nmi.

    Parameters
    ----------
    hist : mapping of str to ndarray
        Output -> SI history (with ``north`` / ``east`` ground distances, m).

    Returns
    -------
    dict of str to ndarray
        Output -> history in report units.
    """
    from linerr.units import to_unit

    out: dict[str, FloatArray] = {}
    for o in (*OUT9, "horizontal_position"):
        src = {"lat": "north", "lon": "east"}.get(o, o)
        out[o] = np.asarray(to_unit(np.asarray(hist[src]), report_unit(o)), dtype=float)
    return out


def sim_to_report(result: Any) -> dict[str, FloatArray]:
    """A :class:`linerr.nav.SimulationResult`'s errors in report units.

    Parameters
    ----------
    result : SimulationResult

    Returns
    -------
    dict of str to ndarray
        Output -> history in report units.
    """
    errs, _ = result.errors_in("report")
    return {k: np.asarray(v, dtype=float) for k, v in errs.items()}


@dataclass
class Context:
    """Everything one report build shares between sections.

    Attributes
    ----------
    scenario : Scenario
    folder : Path
        The temporary report folder (renamed onto the output folder at the end).
    progress : callable or None
        Receives one line of text per step.
    schuler : bool
        Include the 84-min (one Schuler period) runs.
    mc_runs : int
        Monte Carlo runs shown in the validation section.
    workers : int
        Processes for the Monte Carlo runs.
    svg : bool
        Also write every figure as SVG.
    histories : dict
        Figure name -> its plotted series, written to ``data/histories.nc.gz``.
    analytic : bool
        Run the validation suite's closed-form cases (scenario-independent checks of the
        library; ``linerr validate`` runs them).
    figure_jobs : list of FigureJob
        Figures recorded by :meth:`render`, drawn when the sections are done.
    second : Any
        An optional second scenario shown beside this one (the alignment hook,
        :mod:`linerr.report.sections.alignment`).
    whatif_written : bool
        ``what-if.html`` is already written (by a concurrent group,
        :mod:`linerr.report.concurrent`).
    """

    scenario: Any
    folder: Path
    progress: Callable[[str], None] | None = None
    schuler: bool = True
    mc_runs: int = 200
    workers: int = 2
    svg: bool = True
    start: float = field(default_factory=_time.perf_counter)
    timings: list[tuple[str, float]] = field(default_factory=list)
    data: dict[str, Any] = field(default_factory=dict)
    cache: dict[str, Any] = field(default_factory=dict)
    trajectory: Any = None
    sensor_set: Any = None
    budget: Any = None
    vertical: Any = None
    histories: dict[str, Any] = field(default_factory=dict)
    second: Any = None
    figure_jobs: list[Any] = field(default_factory=list)
    analytic: bool = False
    whatif_written: bool = False

    @property
    def fig_dir(self) -> Path:
        """Figure folder (PNG and SVG)."""
        return self.folder / "figures"

    @property
    def data_dir(self) -> Path:
        """Data folder (CSV and JSON)."""
        return self.folder / "data"

    @property
    def seed(self) -> int:
        """The scenario's seed."""
        return int(self.scenario.analysis.seed)

    def save(self, fig: Any, name: str, *, colors: int | None = None) -> Path:
        """Write a figure as ``figures/NAME.png`` (150 dpi) and, with :attr:`svg`, ``.svg``.

        Parameters
        ----------
        fig : matplotlib.figure.Figure
        name : str
            File stem.
        colors : int, optional
            PNG palette size (default :data:`linerr.report.figures.PNG_COLORS`).

        Returns
        -------
        Path
            The PNG.
        """
        from linerr.report.figures import PNG_COLORS, save_figure

        return save_figure(fig, self.fig_dir, name, svg=self.svg, colors=colors or PNG_COLORS)

    def render(
        self,
        plot: Callable[..., Any],
        name: str,
        *args: Any,
        colors: int | None = None,
        **kwargs: Any,
    ) -> Path:
        """Record a figure to draw at the end, in parallel (:mod:`linerr.report.render`):
        ``plot(*args, **kwargs)`` saved as ``figures/NAME.png``; returns that path.

        Parameters
        ----------
        plot : callable
            A module-level plot function returning a :class:`matplotlib.figure.Figure`.
        name : str
            File stem.
        *args, **kwargs
            Its arguments (picklable).
        colors : int, optional
            PNG palette size.

        Returns
        -------
        Path
            The PNG it will be.
        """
        from linerr.report.render import FigureJob

        self.figure_jobs.append(FigureJob.of(plot, name, *args, colors=colors, **kwargs))
        return self.fig_dir / f"{name}.png"

    def keep(self, name: str, series: Sequence[Any]) -> None:
        """Keep a figure's plotted histories (its :class:`~linerr.report.figures.Series`) for
        the report's one netCDF file of histories (:mod:`linerr.report.histories`)."""
        self.histories[name] = list(series)

    def say(self, text: str) -> None:
        """Send one progress line (with the elapsed time) to the callback.

        Parameters
        ----------
        text : str
            The message.
        """
        if self.progress is not None:
            self.progress(f"[{_time.perf_counter() - self.start:6.1f} s] {text}")

    def simulate(
        self, key: str, trajectory: Any = None, sensor_set: Any = "default", **kw: Any
    ) -> Any:
        """One nonlinear run with the scenario's options, cached under ``key``.

        Random terms (random walk) use a generator seeded with the scenario seed, the same for
        every run, so differences between runs come from the selected terms only. The
        scenario's alignment applies (a term's response after a stationary alignment includes
        its alignment part, as the linear budget's does); its baro and gravity errors only
        when given in ``kw`` (a term alone is that term alone).

        Parameters
        ----------
        key : str
            Cache key.
        trajectory : Trajectory, optional
            Default: the scenario's.
        sensor_set : SensorSet, str or None
            Default (``"default"``): the scenario's set.
        **kw
            Further :func:`linerr.nav.simulate` options (``only``, ``scale``, ...).

        Returns
        -------
        SimulationResult
        """
        if key in self.cache:
            return self.cache[key]
        from linerr.nav import simulate

        a = self.scenario.analysis
        alg = kw.pop("algorithm", a.algorithm)
        sset = (
            self.sensor_set
            if isinstance(sensor_set, str) and sensor_set == "default"
            else sensor_set
        )
        if "alignment" not in kw and self.scenario.alignment.mode != "truth":
            kw["alignment"] = self.scenario.alignment
        res = simulate(
            self.trajectory if trajectory is None else trajectory,
            sset,
            algorithm=alg,
            rng=np.random.default_rng(self.seed),
            output_rate=a.output_rate,
            nav_rate=kw.pop("nav_rate", a.nav_rate if alg != "exact" else None),
            vertical=self.vertical,
            **kw,
        )
        self.cache[key] = res
        return res
