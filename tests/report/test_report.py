"""Tests of ``linerr.report.write_report`` on a shortened thesis scenario (300 s)."""

from __future__ import annotations

import csv
import html.parser
import json
import subprocess
from pathlib import Path
from typing import Any

import pytest

import linerr.report as report
from linerr.fileio import output_folder
from linerr.report import default_second, fmt_num, write_report
from linerr.scenario import bundled_scenario_text, load_scenario
from tests.environment import CHROMIUM, headless_chromium, needs_chromium


def _short_scenario(folder: Path) -> Path:
    text = bundled_scenario_text("thesis")
    text = text.replace('name = "thesis"', 'name = "thesis-short"')
    text = text.replace('sensor_rate = "50 Hz"', 'duration = "300 s"\nsensor_rate = "50 Hz"')
    path = folder / "short.toml"
    path.write_text(text, encoding="utf-8")
    return path


class _Tables(html.parser.HTMLParser):
    """Collect every <table>: its caption's data file name and its cell texts."""

    def __init__(self) -> None:
        super().__init__()
        self.tables: list[dict[str, object]] = []
        self._cell: list[str] | None = None
        self._row: list[str] | None = None
        self._caption: list[str] | None = None

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        if tag == "table":
            self.tables.append({"caption": "", "rows": []})
        elif tag == "caption":
            self._caption = []
        elif tag == "tr":
            self._row = []
        elif tag in ("td", "th"):
            self._cell = []

    def handle_endtag(self, tag: str) -> None:
        if tag == "caption" and self._caption is not None:
            self.tables[-1]["caption"] = "".join(self._caption)
            self._caption = None
        elif tag in ("td", "th") and self._cell is not None and self._row is not None:
            self._row.append("".join(self._cell).strip())
            self._cell = None
        elif tag == "tr" and self._row is not None:
            rows = self.tables[-1]["rows"]
            assert isinstance(rows, list)
            rows.append(self._row)
            self._row = None

    def handle_data(self, data: str) -> None:
        if self._cell is not None:
            self._cell.append(data)
        elif self._caption is not None:
            self._caption.append(data)


def _no_solver(ctx: object) -> object:
    raise ImportError("no solver here")


@pytest.fixture(scope="module")
def built(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The report of the 300-s scenario, with one extra optional section that fails the way the
    allocation does without a solver (so one report serves the optional-failure test too)."""
    folder = tmp_path_factory.mktemp("report")
    sc = load_scenario(_short_scenario(folder))
    lines: list[str] = []
    builders = list(report.SECTION_BUILDERS)
    at = 1 + [n for n, _, _ in builders].index("allocation")
    builders.insert(at, ("optional probe", _no_solver, True))
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(report, "SECTION_BUILDERS", builders)
        index = write_report(
            sc,
            folder / "out",
            progress=lines.append,
            schuler=False,
            mc_runs=20,
            workers=1,
            svg=False,
            second=default_second(sc),
        )
    assert lines, "progress callback was never called"
    return index


@pytest.mark.slow
def test_report_files_and_no_temporaries(built: Path) -> None:
    out = built.parent
    assert built.name == "index.html"
    assert built.is_file()
    assert (out / "data" / "report.json").is_file()
    assert list((out / "figures").glob("*.png"))
    leftovers = [p.name for p in out.parent.iterdir() if p.name.startswith(".out.")]
    assert leftovers == []
    data = json.loads((out / "data" / "report.json").read_text())
    assert data["scenario"]["name"] == "thesis-short"
    assert set(data["versions"]) >= {"numpy", "scipy", "control", "cvxpy", "numba", "pint"}


@pytest.mark.slow
def test_html_tables_print_the_csv_numbers(built: Path) -> None:
    parser = _Tables()
    parser.feed(built.read_text(encoding="utf-8"))
    assert len(parser.tables) >= 10
    data_dir = built.parent / "data"
    n_numbers = 0
    for tb in parser.tables:
        caption = str(tb["caption"])
        name = caption.rsplit("(data: ", 1)[1].split(".csv")[0]
        path = data_dir / f"{name}.csv"
        assert path.is_file(), f"table {name!r} has no CSV"
        with path.open(newline="") as fh:
            csv_rows = list(csv.reader(fh))
        html_rows = tb["rows"]
        assert isinstance(html_rows, list)
        assert len(html_rows) == len(csv_rows), name
        assert html_rows[0] == csv_rows[0], name  # headers
        for h_row, c_row in zip(html_rows[1:], csv_rows[1:], strict=True):
            assert len(h_row) == len(c_row), name
            for h, c in zip(h_row, c_row, strict=True):
                if c == "":
                    assert h in ("n/a", ""), (name, h)
                    continue
                if h == c:  # printed exactly as stored (text, or a number kept as printed)
                    continue
                try:
                    value = float(c)
                except ValueError:
                    assert h == c, (name, h, c)
                    continue
                shown = fmt_num(int(c)) if c.lstrip("-").isdigit() else fmt_num(value)
                assert h == shown, (name, h, c)
                n_numbers += 1
    assert n_numbers > 200


@pytest.mark.slow
def test_second_answer_prints_the_aligned_budget(built: Path, tmp_path: Path) -> None:
    """The rendered page's second-answer table holds the aligned scenario's own linear budget
    (``with_alignment`` of the bundled thesis-aligned alignment), and the summary links to it."""
    parser = _Tables()
    page = built.read_text(encoding="utf-8")
    parser.feed(page)
    table = next(tb for tb in parser.tables if "(data: second_answer.csv)" in str(tb["caption"]))
    rows = table["rows"]
    assert isinstance(rows, list)
    assert rows[0] == [
        "quantity",
        "unit",
        "thesis-short, truth start",
        "thesis-short, 10-min stationary alignment",
    ]
    cells = {r[0]: r for r in rows[1:]}
    sc = load_scenario(_short_scenario(tmp_path))
    aligned = sc.with_alignment(load_scenario("thesis-aligned").alignment)
    for budget, column in ((sc.budget(), 2), (aligned.budget(), 3)):
        cov = budget.covariance
        expected = {
            "CEP at the end": float(cov.cep()[-1]) / 1852.0,
            "CEP rate at the end": float(cov.cep_rate()[-1]) * 3600.0 / 1852.0,
            "one sigma v_north at the end": float(cov.sigma()["v_north"][-1]) / 0.3048,
            "one sigma v_east at the end": float(cov.sigma()["v_east"][-1]) / 0.3048,
        }
        for name, value in expected.items():
            assert cells[name][column] == fmt_num(value), (name, column)
    assert cells["CEP rate at the end"][2] != cells["CEP rate at the end"][3]
    # the summary's line links to the section
    summary = page.split('<section id="summary"', 1)[1].split("</section>", 1)[0]
    line = next(p for p in summary.split("<p>") if p.startswith("<b>Second answer"))
    assert "10-min stationary alignment" in line
    assert 'href="#second-answer"' in line
    assert 'id="second-answer"' in page


@pytest.mark.slow
def test_small_angles_in_data_sheet_units(built: Path) -> None:
    """The thesis writes its misalignments "5e-5 rad": every tolerance table of the page shows
    them in the sensor spec's unit (urad, 50), never in radians."""
    parser = _Tables()
    parser.feed(built.read_text(encoding="utf-8"))
    by_name = {
        str(tb["caption"]).rsplit("(data: ", 1)[1].split(".csv")[0]: tb for tb in parser.tables
    }
    checked = 0
    for name, key, value_col in (
        ("sensors", "gyro.misalignment.xy", "tolerance"),
        ("summary_allocation", "gyro.misalignment", "now"),
        ("allocation_tolerances", "accel.misalignment", "allocated"),
        ("second_allocation", "accel.misalignment", "now"),
    ):
        rows = by_name[name]["rows"]
        assert isinstance(rows, list)
        head = rows[0]
        row = next(r for r in rows[1:] if r[0] == key)
        assert row[head.index("unit")] == "urad", (name, row)
        assert row[head.index(value_col)] == "50", (name, row)
        for r in rows[1:]:
            assert r[head.index("unit")] != "rad", (name, r)
        checked += 1
    assert checked == 4


@pytest.mark.slow
def test_failure_leaves_no_output(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    sc = load_scenario(_short_scenario(tmp_path))
    partial: list[str] = []

    def boom(ctx: Any) -> object:
        partial.extend(p.name for p in ctx.fig_dir.iterdir())
        raise RuntimeError("section failed on purpose")

    # Fails in the second section, after the first has written its figure into the temporary
    # folder: a partial report exists, and must vanish.
    builders = [(n, boom if n == "thesis figures" else b, o) for n, b, o in report.SECTION_BUILDERS]
    monkeypatch.setattr(report, "SECTION_BUILDERS", builders)
    out = tmp_path / "rep"
    with pytest.raises(RuntimeError, match="on purpose"):
        write_report(sc, out, schuler=False, mc_runs=0, workers=1, svg=False)
    assert "profile.png" in partial  # the partial report that was cleaned up
    assert not out.exists()
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".rep.")] == []


@pytest.mark.slow
def test_failure_keeps_an_old_report(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    sc = load_scenario(_short_scenario(tmp_path))
    out = tmp_path / "rep"
    with output_folder(out, kind="report") as staging:  # an earlier report linerr wrote
        (staging / "index.html").write_text("old")

    def boom(ctx: object) -> object:
        raise RuntimeError("section failed on purpose")

    builders = [(n, boom if n == "scenario" else b, o) for n, b, o in report.SECTION_BUILDERS]
    monkeypatch.setattr(report, "SECTION_BUILDERS", builders)
    with pytest.raises(RuntimeError, match="on purpose"):
        write_report(sc, out, schuler=False, mc_runs=0, workers=1, svg=False)
    assert (out / "index.html").read_text() == "old"
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".rep.")] == []


@pytest.mark.slow
def test_optional_section_failure_is_reported(built: Path) -> None:
    # The module's report carries an optional section that raised (see `built`): its note is
    # in the page, and the other tests of this module check that the rest is complete.
    text = built.read_text(encoding="utf-8")
    assert "ImportError: no solver here" in text


@pytest.mark.slow
def test_html_renders_in_headless_chromium(built: Path, tmp_path: Path) -> None:
    needs_chromium()
    shot = tmp_path / "shot.png"
    proc = subprocess.run(
        [
            str(CHROMIUM),
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--no-first-run",
            f"--screenshot={shot}",
            "--window-size=1200,3000",
            built.resolve().as_uri(),
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert shot.is_file()
    assert shot.stat().st_size > 50_000


def test_report_refuses_a_foreign_folder_before_any_work(tmp_path: Path) -> None:
    """`linerr report --out DIR` onto a user's folder: exit 2 at once, every file kept."""
    import time

    from click.testing import CliRunner

    from linerr.cli import main

    folder = tmp_path / "thesis-work"
    (folder / "chapters").mkdir(parents=True)
    (folder / "thesis.docx").write_bytes(b"years of work")
    (folder / "chapters" / "one.tex").write_text("draft")
    start = time.perf_counter()
    result = CliRunner().invoke(main, ["report", "--out", str(folder)])
    elapsed = time.perf_counter() - start
    assert result.exit_code == 2, result.output
    assert "holds files linerr did not write" in result.output
    assert "thesis.docx" in result.output
    assert "--force" in result.output
    assert elapsed < 5.0  # refused before the trajectory is built (about 0.3 s)
    assert (folder / "thesis.docx").read_bytes() == b"years of work"
    assert (folder / "chapters" / "one.tex").read_text() == "draft"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["thesis-work"]


@pytest.mark.slow
def test_forced_report_keeps_foreign_files(tmp_path: Path) -> None:
    sc = load_scenario(_short_scenario(tmp_path))
    out = tmp_path / "work"
    out.mkdir()
    (out / "thesis.docx").write_text("mine")
    write_report(sc, out, schuler=False, mc_runs=0, workers=1, svg=False, force=True)
    assert (out / "thesis.docx").read_text() == "mine"
    assert (out / "index.html").is_file()
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".work.")] == []


@pytest.mark.slow
def test_files_are_readable_by_colleagues_and_histories_are_one_netcdf(built: Path) -> None:
    import os
    import stat

    import xarray as xr

    out = built.parent
    umask = os.umask(0)
    os.umask(umask)
    for p in [out, *out.rglob("*")]:
        mode = stat.S_IMODE(p.stat().st_mode)
        want = (0o777 if p.is_dir() else 0o666) & ~umask
        assert mode == want, (p, oct(mode))
    assert not list((out / "data").glob("term_*.csv"))  # no history CSVs per figure any more
    with xr.open_dataset(out / "data" / "histories.nc.gz") as ds:
        assert "cep" in ds
        assert "sigma" in ds
        labels = {ds[v].attrs.get("long_name", "") for v in ds.data_vars if v.startswith("series_")}
        assert any("ideal sensors" in lab for lab in labels)
        ideal = [v for v in ds.data_vars if "ideal sensors" in ds[v].attrs.get("long_name", "")]
        assert len({ds[v].attrs["output"] for v in ideal}) == len(ideal)  # each run stored once


@pytest.fixture(scope="module")
def browser() -> Any:
    with headless_chromium(1280, 900) as driver:
        yield driver


@pytest.mark.slow
def test_first_screen_is_the_decision(built: Path, browser: Any) -> None:
    """Rendered in Chromium at 1280 x 900: the first screen answers "what must I buy and does it
    meet the spec"; everything below is linked from it."""
    browser.get(built.resolve().as_uri())
    height = browser.execute_script("return window.innerHeight")
    summary = browser.find_element("id", "summary")
    assert summary.rect["y"] < 200  # the page opens on the summary
    verdicts = summary.find_elements("css selector", "ul.verdicts li")
    assert len(verdicts) == 3  # statistical, guaranteed, the thesis's deterministic run
    for li, word in zip(verdicts, ("statistical", "guaranteed", "deterministic"), strict=True):
        assert word in li.text
        assert ("meets the spec" in li.text) or ("does not meet the spec" in li.text)
        assert li.rect["y"] + li.rect["height"] <= height  # on the first screen
        for limit in ("horizontal_position", "v_north", "v_east"):
            assert limit in li.text
    assert "-" not in "".join(li.text.split("exceeds by")[0][-2:] for li in verdicts)
    text = summary.text
    assert "What to buy" in text
    assert "Cost of the allocated set" in text
    assert "Verification of the allocated set" in text
    assert "Monte Carlo" in text
    for p in summary.find_elements("css selector", "p"):
        if p.text.startswith(("Cost of the allocated set", "Verification of the allocated set")):
            assert p.rect["y"] + p.rect["height"] <= height, p.text  # on the first screen
    second = next(
        p for p in summary.find_elements("css selector", "p") if p.text.startswith("Second answer")
    )
    assert second.rect["y"] + second.rect["height"] <= height, second.text  # on the first screen
    buy = summary.find_element("css selector", "table")
    assert buy.rect["y"] < height  # the allocation table starts on the first screen
    header = [th.text for th in buy.find_elements("css selector", "th")]
    assert header[:3] == ["term group", "now", "allocated"]
    assert "cost share [%]" in header
    # the summary comes before the contents and the evidence, and its links resolve
    order = browser.execute_script(
        "return [...document.querySelectorAll('section, nav')].map(e => e.id || e.tagName)"
    )
    assert order[0] == "summary"
    assert order[1] == "NAV"
    hrefs = [
        a.get_attribute("href").split("#", 1)[1] for a in summary.find_elements("css selector", "a")
    ]
    assert len(hrefs) >= 6
    for h in hrefs:
        assert browser.execute_script("return document.getElementById(arguments[0]) !== null", h), h
    # every section title is numbered, every cross-reference resolved
    assert "{ref:" not in browser.page_source
