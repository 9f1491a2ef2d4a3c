"""``linerr report``: the decision first, then the thesis's analysis (Reynolds 1979, Chapters
III-V) and more, as evidence, in one call.

Public API
----------
::

    write_report(scenario, out_dir, *, progress=None, schuler=True, mc_runs=200, workers=2,
                 svg=False, force=False, second=None) -> Path
        Build the report of a Scenario into out_dir (created or replaced only when complete)
        and return the path of index.html. The folder holds index.html (the decision summary on
        its first screen; it shows the figures from figures/ beside it), what-if.html
        (self-contained, offline: the budget
        recomputed in the browser for any tolerance set), figures/*.png (150 dpi; *.svg with
        ``svg``), data/*.csv (one per table), data/histories.nc.gz (every plotted history and
        the full linear budget, gzipped netCDF, self-describing; ``xarray.open_dataset`` reads
        it as it is) and data/report.json (every number, provenance, timings).
    default_second(scenario) -> Scenario
        The scenario ``linerr report`` shows beside ``scenario`` by default: the same with the
        bundled ``thesis-aligned`` alignment when it starts at truth, starting at truth when it
        aligns (:mod:`linerr.report.sections.alignment`).
    SECTION_BUILDERS
        The ordered section builders (name, callable, optional); tests monkeypatch them.
"""

from __future__ import annotations

import html
import json
import platform
import time as _time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from linerr.fileio import output_folder, write_text
from linerr.report.context import Context, fmt_num, num_table
from linerr.report.document import Document, Section, Table, render_html, write_table_csv
from linerr.report.numbering import number_and_link
from linerr.report.sections import (
    allocation_section,
    budget_section,
    conclusions_section,
    gyro_types_section,
    monte_carlo_section,
    scenario_section,
    schuler_section,
    second_answer_section,
    sensitivity_section,
    structure_section,
    suite_section,
    summary_section,
    thesis_figures_section,
    validation_section,
    wants_second_answer,
)
from linerr.report.sections.alignment import default_second

__all__ = ["SECTION_BUILDERS", "default_second", "fmt_num", "write_report"]

SectionBuilder = Callable[[Context], Section]


#: The ordered ``(name, builder, optional)`` triples, in the order they are computed; an
#: optional section that fails is replaced by a note saying why. The summary is computed last
#: (it reads the others' cached runs) and shown first (a lead section).
SECTION_BUILDERS: list[tuple[str, SectionBuilder, bool]] = [
    ("scenario", scenario_section, False),
    ("thesis figures", thesis_figures_section, False),
    ("schuler", schuler_section, False),
    ("gyro types", gyro_types_section, True),
    ("error budget", budget_section, False),
    ("sensitivity", sensitivity_section, False),
    ("validation", validation_section, True),
    ("monte carlo", monte_carlo_section, True),
    ("validation suite", suite_section, True),
    ("allocation", allocation_section, True),
    ("second answer", second_answer_section, True),
    ("structure", structure_section, True),
    ("conclusions", conclusions_section, False),
    ("summary", summary_section, False),
]

#: Builders run only when their predicate holds (the second answer needs a second scenario).
CONDITIONS: dict[str, Callable[[Context], bool]] = {"second answer": wants_second_answer}


def _versions() -> dict[str, str]:
    from importlib import metadata

    from linerr import __version__

    out = {"linerr": __version__, "python": platform.python_version()}
    for pkg in (
        "numpy",
        "scipy",
        "control",
        "cvxpy",
        "numba",
        "pint",
        "matplotlib",
        "jinja2",
        "plotly",
    ):
        try:
            out[pkg] = metadata.version(pkg)
        except metadata.PackageNotFoundError:
            out[pkg] = "not installed"
    return out


def _provenance_section(ctx: Context, versions: dict[str, str]) -> Section:
    sc = ctx.scenario
    sec = Section("Provenance and run time", "provenance")
    rows: list[tuple[Any, ...]] = [
        ("scenario", sc.name),
        ("scenario source", sc.source),
        ("scenario sha256", sc.sha256),
        ("seed", str(sc.analysis.seed)),
        ("mechanization", sc.analysis.algorithm),
        ("Monte Carlo runs in this report", str(ctx.mc_runs)),
        ("platform", f"{platform.system()} {platform.machine()}"),
    ]
    rows += [(f"version: {k}", v) for k, v in versions.items()]
    sec.add(num_table("provenance", "Provenance", ("item", "value"), rows))
    total = sum(t for _, t in ctx.timings)
    trows = [(name, t, 100.0 * t / total if total > 0 else None) for name, t in ctx.timings]
    sec.add(
        num_table(
            "timings",
            "Wall time of each step (s); rendering and writing follow after this table",
            ("step", "time [s]", "share [%]"),
            trows,
        )
    )
    return sec


def _collect_tables(doc: Document) -> list[Table]:
    return [b for s in doc.sections for b in s.blocks if isinstance(b, Table)]


def _error_section(name: str, exc: BaseException) -> Section:
    sec = Section(name.capitalize(), name.replace(" ", "-"))
    sec.add(
        f"This section could not be computed: <b>{html.escape(type(exc).__name__)}: "
        f"{html.escape(str(exc))}</b>. The rest of the report is unaffected."
    )
    return sec


def _json_default(obj: Any) -> Any:
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, Path):
        return str(obj)
    if isinstance(obj, tuple | set):
        return list(obj)
    raise TypeError(f"not JSON serialisable: {type(obj).__name__}")


def _clean(obj: Any) -> Any:
    """Replace NaN / inf by None so the JSON is strict."""
    if isinstance(obj, float):
        return obj if np.isfinite(obj) else None
    if isinstance(obj, dict):
        return {str(k): _clean(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_clean(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _clean(obj.tolist())
    if isinstance(obj, np.generic):
        return _clean(obj.item())
    return obj


def _prepare(ctx: Context) -> None:
    """The one trajectory and the one linear budget every section shares."""
    sc = ctx.scenario
    t0 = _time.perf_counter()
    ctx.say(f"report: scenario {sc.name}, trajectory")
    ctx.trajectory = sc.trajectory()
    ctx.sensor_set = sc.sensors()
    ctx.vertical = sc.vertical()
    ctx.say("report: linear error budget")
    ctx.budget = sc.budget(trajectory=ctx.trajectory)
    ctx.timings.append(("trajectory and linear error budget", _time.perf_counter() - t0))
    ctx.say(f"report: trajectory and budget done in {ctx.timings[-1][1]:.1f} s")


def _build_one(ctx: Context, name: str) -> Section | None:
    """Build one section (None when its condition does not hold); an optional section that
    fails becomes a note saying why."""
    builder, optional = next((b, o) for n, b, o in SECTION_BUILDERS if n == name)
    if name in CONDITIONS and not CONDITIONS[name](ctx):
        return None
    ctx.say(f"section: {name}")
    try:
        return builder(ctx)
    except Exception as exc:
        if not optional:
            raise
        ctx.say(f"section {name} failed: {type(exc).__name__}: {exc}")
        return _error_section(name, exc)


def _build_sections(ctx: Context) -> list[Section]:
    """Every section, in the report's order: with two or more workers, the
    :data:`~linerr.report.concurrent.CONCURRENT_GROUPS` on the pool while this process builds
    the others and draws the figures recorded so far (:mod:`linerr.report.concurrent`)."""
    from linerr.report.concurrent import start_groups
    from linerr.report.render import draw_one

    names = [n for n, _, _ in SECTION_BUILDERS]
    groups = start_groups(ctx, _build_one, set(names))
    merged: dict[str, tuple[Section, float]] | None = None
    sections: list[Section] = []
    origin: dict[str, str] = {}  # top-level key of ctx.data -> the section that wrote it
    drawn = 0
    recycled: dict[int, Any] = {}
    try:
        for name in names:
            if groups is not None and name in groups.names:
                if merged is None:  # the first concurrent one: draw while waiting, then merge
                    t_draw = _time.perf_counter()
                    while groups.running() and drawn < len(ctx.figure_jobs):
                        job = ctx.figure_jobs[drawn]
                        draw_one(job, ctx.fig_dir, svg=ctx.svg, recycled=recycled)
                        drawn += 1
                    ctx.timings.append(("figures while waiting", _time.perf_counter() - t_draw))
                    merged = groups.merge(ctx)
                    origin.update(groups.origin)
                    if "what-if page" in groups.steps_done:
                        ctx.whatif_written = True
                        ctx.timings.append(
                            ("what-if page (concurrent)", groups.steps_done["what-if page"])
                        )
                if name in merged:
                    sec, seconds = merged[name]
                    sections.append(sec)
                    ctx.timings.append((f"{name} (concurrent)", seconds))
                    ctx.say(f"section {name}: {seconds:.1f} s (concurrent)")
                continue
            t1 = _time.perf_counter()
            before = set(ctx.data)
            built = _build_one(ctx, name)
            origin.update({k: name for k in ctx.data if k not in before})
            if built is None:
                continue
            sections.append(built)
            ctx.timings.append((name, _time.perf_counter() - t1))
            ctx.say(f"section {name}: {ctx.timings[-1][1]:.1f} s")
    except BaseException:
        if groups is not None:
            groups.stop()
        raise
    ctx.figure_jobs[:drawn] = []
    if groups is not None:  # the numbers in the order the sections come in the report
        rank = {n: k for k, n in enumerate(names)}
        keys = sorted(ctx.data, key=lambda key: rank.get(origin.get(key, ""), len(rank)))
        ctx.data = {key: ctx.data[key] for key in keys}
    return sections


def _document(ctx: Context, sections: list[Section], versions: dict[str, str]) -> Document:
    sc = ctx.scenario
    return Document(
        title=f"linerr report: {sc.name}",
        subtitle=html.escape(sc.description)
        + f" | linerr {versions['linerr']} | scenario sha256 {sc.sha256[:12]}"
        + " | <a href='what-if.html'>what-if page: change any tolerance, see the budget</a>",
        sections=number_and_link(sections),
        footer=(
            "Generated by linerr "
            + versions["linerr"]
            + ". Data: data/*.csv (one per table), data/histories.nc.gz (every plotted history "
            "and the full linear budget, gzipped netCDF; xarray.open_dataset reads it) and "
            "data/report.json; "
            + ("figures: figures/*.png and *.svg. " if ctx.svg else "figures: figures/*.png. ")
            + "Units: ft, ft/s, nmi, deg unless stated."
        ),
    )


def _report_json(ctx: Context, tables: list[Table], versions: dict[str, str]) -> str:
    sc = ctx.scenario
    report_json = {
        "scenario": {
            "name": sc.name,
            "description": sc.description,
            "source": sc.source,
            "sha256": sc.sha256,
            "seed": sc.analysis.seed,
        },
        "versions": versions,
        "timings_s": dict(ctx.timings),
        "total_s": _time.perf_counter() - ctx.start,
        "tables": {
            tb.name: {
                "caption": tb.caption,
                "columns": list(tb.columns),
                "rows": [list(r) for r in tb.data or tb.rows],
            }
            for tb in tables
        },
        "budget": ctx.budget.to_dict("report"),
        "results": ctx.data,
    }
    text = json.dumps(
        _clean(json.loads(json.dumps(report_json, default=_json_default))),
        indent=1,
        allow_nan=False,
    )
    return text + "\n"


def _write_outputs(ctx: Context, sections: list[Section]) -> None:
    from linerr.report.render import render_figures, start_figures

    t_fig = _time.perf_counter()
    ctx.say(f"report: drawing {len(ctx.figure_jobs)} figures on {ctx.workers} processes")
    # on two or more workers the figures are drawn while this process writes the pages
    drawing = start_figures(ctx.figure_jobs, ctx.fig_dir, svg=ctx.svg, workers=ctx.workers)
    try:
        if drawing is None:
            render_figures(ctx.figure_jobs, ctx.fig_dir, svg=ctx.svg, workers=ctx.workers)
            ctx.timings.append(("figures", _time.perf_counter() - t_fig))
        tables, versions = _write_pages(ctx, sections)
        if drawing is not None:
            drawing.join()
            ctx.timings.append(("figures (while writing)", _time.perf_counter() - t_fig))
    except BaseException:
        if drawing is not None:
            drawing.stop()
        raise
    write_text(ctx.data_dir / "report.json", _report_json(ctx, tables, versions))


def _write_pages(ctx: Context, sections: list[Section]) -> tuple[list[Table], dict[str, str]]:
    """index.html (with the provenance section, appended to ``sections``), one CSV per table,
    what-if.html (unless a worker wrote it) and the histories; returns the tables and the
    versions for report.json."""
    from linerr.report.histories import write_histories
    from linerr.report.whatif import write_whatif

    t2 = _time.perf_counter()
    versions = _versions()
    sections.append(_provenance_section(ctx, versions))
    doc = _document(ctx, sections, versions)
    tables = _collect_tables(doc)
    for tb in tables:
        write_table_csv(tb, ctx.data_dir)
    write_text(ctx.folder / "index.html", render_html(doc))
    ctx.say("report: what-if page and histories")
    if not ctx.whatif_written:
        write_whatif(ctx, ctx.folder / "what-if.html")
    write_histories(ctx, ctx.data_dir / "histories.nc.gz")
    ctx.timings.append(("render HTML, what-if page, CSV, netCDF, JSON", _time.perf_counter() - t2))
    return tables, versions


def write_report(
    scenario: Any,
    out_dir: str | Path,
    *,
    progress: Callable[[str], None] | None = None,
    schuler: bool = True,
    mc_runs: int = 200,
    workers: int = 2,
    svg: bool = False,
    force: bool = False,
    second: Any = None,
    analytic: bool = False,
) -> Path:
    """Write the analysis report of a scenario.

    Parameters
    ----------
    scenario : linerr.scenario.Scenario
        From :func:`linerr.scenario.load_scenario`.
    out_dir : str or Path
        Output folder, published whole by :func:`linerr.fileio.output_folder`: everything is
        written into a temporary sibling folder that replaces ``out_dir`` only when the report is
        complete (an old linerr report there is replaced then); a failure leaves ``out_dir`` as it
        was. A folder holding files linerr did not write is refused unless ``force``. Files are
        written 0644 and folders 0755 under the usual umask (the fileio writer).
    progress : callable, optional
        Called with one line of text per step (elapsed time, step); the library prints nothing.
    schuler : bool
        Include the one-Schuler-period (84 min) runs of the thesis.
    mc_runs : int
        Monte Carlo runs of the validation section and of the allocation's statistical check
        (0 skips both; the full N is ``linerr validate``).
    workers : int
        Processes for the Monte Carlo runs (:mod:`linerr.pool`).
    svg : bool
        Also write every figure as SVG beside the PNG.
    force : bool
        Write into a folder that holds files linerr did not write (they are kept, nothing of
        theirs is removed).
    second : linerr.scenario.Scenario, optional
        A second scenario whose answer is shown beside this one's (same limits; linear work
        only, no nonlinear run or Monte Carlo), for example :func:`default_second` (what
        ``linerr report`` passes unless ``--no-second``), with a line in the summary
        (:mod:`linerr.report.sections.alignment`). None: one answer.
    analytic : bool
        Include the validation suite's closed-form (analytic) cases: they check the library
        itself, whatever the scenario, and cost several seconds (``linerr validate`` runs them).

    Returns
    -------
    Path
        ``out_dir / "index.html"``.
    """
    with output_folder(out_dir, kind="report", force=force) as tmp:
        ctx = Context(scenario, tmp, progress, schuler, int(mc_runs), int(workers), svg)
        ctx.second = second
        ctx.analytic = bool(analytic)
        ctx.fig_dir.mkdir()
        ctx.data_dir.mkdir()
        _prepare(ctx)
        sections = _build_sections(ctx)
        _write_outputs(ctx, sections)
        ctx.say(f"report: complete in {_time.perf_counter() - ctx.start:.1f} s")
    return Path(out_dir) / "index.html"
