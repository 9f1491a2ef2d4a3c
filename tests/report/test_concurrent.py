"""The concurrent report build (:mod:`linerr.report.concurrent`) writes what the serial one does."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from scipy import stats

import linerr.report as report
from linerr.report import default_second, write_report
from linerr.report.concurrent import CONCURRENT_GROUPS, merge_data
from linerr.report.sections.monte_carlo import chi2_band
from linerr.scenario import load_scenario
from tests.report.test_report import _short_scenario


def _boom(ctx: Any) -> Any:
    raise RuntimeError("structure study left out of this test")


def _numbers(folder: Path) -> dict[str, Any]:
    data = json.loads((folder / "data" / "report.json").read_text(encoding="utf-8"))
    data.pop("timings_s")
    data.pop("total_s")
    data["tables"].pop("timings")
    return data


@pytest.fixture(scope="module")
def builds(tmp_path_factory: pytest.TempPathFactory) -> dict[int, tuple[Path, list[str]]]:
    """The 300-s scenario built on 1 and on 2 workers (4 Monte Carlo runs, the second answer;
    the structure study fails on purpose in both, which also checks a concurrent optional
    section's failure note)."""
    folder = tmp_path_factory.mktemp("concurrent")
    sc = load_scenario(_short_scenario(folder))
    builders = [(n, _boom if n == "structure" else b, o) for n, b, o in report.SECTION_BUILDERS]
    out: dict[int, tuple[Path, list[str]]] = {}
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(report, "SECTION_BUILDERS", builders)
        for workers in (1, 2):
            lines: list[str] = []
            write_report(
                sc,
                folder / f"w{workers}",
                progress=lines.append,
                schuler=False,
                mc_runs=4,
                workers=workers,
                svg=False,
                second=default_second(sc),
            )
            out[workers] = (folder / f"w{workers}", lines)
    return out


def test_same_numbers_and_order(builds: dict[int, tuple[Path, list[str]]]) -> None:
    serial, concurrent = _numbers(builds[1][0]), _numbers(builds[2][0])
    assert serial == concurrent
    # the same key order too (sections, tables and results in the report's order)
    assert json.dumps(serial) == json.dumps(concurrent)


def test_same_pages_and_figures(builds: dict[int, tuple[Path, list[str]]]) -> None:
    one, two = builds[1][0], builds[2][0]
    assert (one / "what-if.html").read_bytes() == (two / "what-if.html").read_bytes()
    assert sorted(p.name for p in (one / "figures").iterdir()) == sorted(
        p.name for p in (two / "figures").iterdir()
    )


def test_concurrent_sections_ran_there(builds: dict[int, tuple[Path, list[str]]]) -> None:
    folder, lines = builds[2]
    timings = json.loads((folder / "data" / "report.json").read_text())["timings_s"]
    assert "monte carlo (concurrent)" in timings
    assert "monte carlo" not in timings
    # the workers' progress lines reach the caller
    assert any("section: validation suite" in line for line in lines)
    assert any("section structure failed: RuntimeError" in line for line in lines)
    page = (folder / "index.html").read_text(encoding="utf-8")
    assert "structure study left out of this test" in page


def test_groups_name_real_sections() -> None:
    names = {n for n, _, _ in report.SECTION_BUILDERS} | {"what-if page"}
    flat = [n for g in CONCURRENT_GROUPS for n in g]
    assert set(flat) <= names
    assert len(flat) == len(set(flat))


def test_merge_data_nested_in_order() -> None:
    into = {"validation": {"a": 1}, "x": [1]}
    merge_data(into, {"validation": {"monte_carlo": 2}, "x": [3], "y": {"b": 4}})
    assert into == {"validation": {"a": 1, "monte_carlo": 2}, "x": [3], "y": {"b": 4}}
    assert list(into["validation"]) == ["a", "monte_carlo"]
    assert list(into) == ["validation", "x", "y"]


@pytest.mark.parametrize("n", [2, 3, 10, 200, 5000])
@pytest.mark.parametrize("level", [0.6827, 0.95, 0.99])
def test_chi2_band_is_scipy_stats_bit_for_bit(n: int, level: float) -> None:
    k = n - 1
    lo = float(np.sqrt(stats.chi2.ppf((1 - level) / 2, k) / k))
    hi = float(np.sqrt(stats.chi2.ppf((1 + level) / 2, k) / k))
    assert chi2_band(n, level) == (lo, hi)
