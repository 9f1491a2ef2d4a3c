"""Benchmarks of ``linerr report`` on the bundled thesis scenario: time and size.

``report_cli_process`` runs the whole command as a process (imports, trajectory, budget, every
section, the 200-run Monte Carlo, the allocation with its Monte Carlo check, figures, HTML, the
what-if page, the netCDF histories), beside the harness's in-process baseline, three timed
calls (the median of three on a noisy machine); its CPU time includes the pool workers (the
concurrent section groups of :mod:`linerr.report.concurrent` and the figure workers; the
harness counts the children it waited for). After each run it records the sizes the issue
bounds (index.html <= 2 MB, the folder <= 10 MB) and prints them.
``whatif_recompute_in_browser`` opens what-if.html in headless Chromium (Debian's chromium and
chromium-driver, through selenium), drags a slider over its range
(25 moves, each waited for until drawn) and records the page's own timing of each move from the
input event to the figure drawn (superposition and margins, then plotly's redraw): median and
largest, target < 50 ms; ``whatif_slider_redraw`` is the harness's row of the same: one move,
timed by the harness from the call to the figure drawn (a WebDriver round trip included).
Skipped where no browser is installed.

Run ``python benchmarks/run.py report_cli`` (the harness; ``report`` also runs the browser
rows), or this file for the figures alone.
"""

from __future__ import annotations

import shutil
import statistics
import subprocess
import sys
import tempfile
from functools import cache
from pathlib import Path
from typing import Any

MB = 1e6
SIZES: dict[str, float] = {}
BROWSER: dict[str, float] = {}
CHROMIUM = Path("/usr/bin/chromium")
DRIVER = shutil.which("chromedriver") or "/usr/bin/chromedriver"


def _folder_size(folder: Path) -> int:
    return sum(p.stat().st_size for p in folder.rglob("*") if p.is_file())


def _run_report(out: Path) -> None:
    subprocess.run(
        [sys.executable, "-m", "linerr.cli", "--quiet", "report", "--out", str(out)],
        check=True,
        capture_output=True,
    )


def report_cli_process() -> None:
    """`linerr report` (bundled thesis scenario, defaults) as a process; records the sizes."""
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "report"
        _run_report(out)
        SIZES.update(
            index_html_mb=(out / "index.html").stat().st_size / MB,
            whatif_html_mb=(out / "what-if.html").stat().st_size / MB,
            histories_mb=(out / "data" / "histories.nc.gz").stat().st_size / MB,
            figures_mb=_folder_size(out / "figures") / MB,
            folder_mb=_folder_size(out) / MB,
        )
        _keep_whatif(out / "what-if.html")  # the browser benchmark opens this page
    print("  sizes: " + ", ".join(f"{k} {v:.2f}" for k, v in SIZES.items()))


report_cli_process.repeat = 3  # type: ignore[attr-defined]  # the median of three: a noisy machine
report_cli_process.warmup = 0  # type: ignore[attr-defined]


@cache
def _whatif_dir() -> Path:
    return Path(tempfile.mkdtemp(prefix="linerr-bench-whatif-"))


def _keep_whatif(page: Path) -> None:
    shutil.copy(page, _whatif_dir() / "what-if.html")


def _page() -> Path:
    kept = _whatif_dir() / "what-if.html"
    if not kept.exists():  # the report benchmark did not run first: build the page alone
        from linerr.allocate import scenario_options
        from linerr.report.whatif import render_whatif, whatif_payload
        from linerr.scenario import load_scenario

        sc = load_scenario("thesis")
        b = sc.budget()
        payload = whatif_payload(
            b, sc.sensors(), sc.limits, options=scenario_options(sc), name=sc.name
        )
        kept.write_text(render_whatif(payload), encoding="utf-8")
    return kept


def _driver() -> Any:
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    opts = webdriver.ChromeOptions()
    opts.binary_location = str(CHROMIUM)
    for flag in ("--headless=new", "--no-sandbox", "--disable-gpu", "--window-size=1400,1000"):
        opts.add_argument(flag)
    return webdriver.Chrome(service=Service(DRIVER), options=opts)


_DRAG = """
const done = arguments[arguments.length - 1];
const el = document.getElementById('g-accel.bias');
const values = arguments[0];
const out = [];
let i = 0;
function step() {
  if (i === values.length) { done(out); return; }
  el.value = String(values[i++]);
  el.dispatchEvent(new Event('input', {bubbles: true}));
  window.linerrWhatIf.whenDrawn().then(() => {
    const ms = document.getElementById('ms').dataset;
    out.push([Number(ms.value), Number(ms.compute), Number(ms.draw)]);
    setTimeout(step, 0);
  });
}
step();
"""


def whatif_recompute_in_browser() -> None:
    """what-if.html in headless Chromium: a drag of the accelerometer-bias slider over its range
    (25 moves, each waited for until drawn), the page's own timing of each move, input to
    drawn."""
    driver = _driver()
    try:
        driver.set_script_timeout(120)
        driver.get(_page().resolve().as_uri())
        values = [-2.0 + 3.0 * k / 24 for k in range(25)]
        steps = driver.execute_async_script(_DRAG, values)
    finally:
        driver.quit()
    total = [s[0] for s in steps]
    BROWSER.update(
        recompute_ms=statistics.median(total),
        recompute_max_ms=max(total),
        superposition_and_margins_ms=statistics.median(s[1] for s in steps),
        plotly_redraw_ms=statistics.median(s[2] for s in steps),
    )
    print("  browser: " + ", ".join(f"{k} {v:.1f}" for k, v in BROWSER.items()))


whatif_recompute_in_browser.repeat = 1  # type: ignore[attr-defined]
whatif_recompute_in_browser.warmup = 0  # type: ignore[attr-defined]

_MOVE = """
const done = arguments[arguments.length - 1];
const el = document.getElementById('g-accel.bias');
el.value = String(arguments[0]);
el.dispatchEvent(new Event('input', {bubbles: true}));
window.linerrWhatIf.whenDrawn()
  .then(() => done(Number(document.getElementById('ms').dataset.value)));
"""


@cache
def _open_page() -> Any:
    import atexit

    driver = _driver()
    atexit.register(driver.quit)
    driver.set_script_timeout(60)
    driver.get(_page().resolve().as_uri())
    return driver


_MOVES = [0]


def whatif_slider_redraw() -> None:
    """One slider move on what-if.html in headless Chromium until the figure is drawn (the
    page's recompute and plotly's redraw, plus one WebDriver round trip); the values step over
    the slider's range so every call changes the figure and, now and then, an axis range."""
    k = _MOVES[0] = _MOVES[0] + 1
    _open_page().execute_async_script(_MOVE, -2.0 + 3.0 * ((7 * k) % 25) / 24)


BENCHMARKS = {"report_cli_process": report_cli_process}
SKIPPED: dict[str, str] = {}
if CHROMIUM.exists() and Path(DRIVER).exists():
    BENCHMARKS["whatif_recompute_in_browser"] = whatif_recompute_in_browser
    BENCHMARKS["whatif_slider_redraw"] = whatif_slider_redraw
else:
    SKIPPED["whatif_recompute_in_browser"] = "needs Debian's chromium and chromium-driver"
    SKIPPED["whatif_slider_redraw"] = "needs Debian's chromium and chromium-driver"

if __name__ == "__main__":
    import time

    for name, fn in BENCHMARKS.items():
        t0 = time.perf_counter()
        fn()
        print(f"{name}: {time.perf_counter() - t0:.1f} s")
