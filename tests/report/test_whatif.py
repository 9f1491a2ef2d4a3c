"""The what-if page (linerr/report/whatif.py + whatif.js): its payload, and the page itself in
headless Chromium (Debian's chromium + chromium-driver through selenium): a slider moved, the
recomputed CEP rate read from the page and compared with Python's budget at the same scales."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from linerr.report.whatif import MAX_POINTS, render_whatif, whatif_payload
from tests.environment import headless_chromium


def _scaled_set(sensor_set: Any, scales: dict[str, float]) -> Any:
    """The sensor set with each source's tolerance times its scale (an independent budget)."""
    from linerr.sensors.spec import SensorSet

    sources = tuple(
        replace(s, tolerance=s.tolerance * scales.get(s.name, 1.0)) for s in sensor_set.sources
    )
    return SensorSet(
        sensor_set.name,
        sources,
        sensor_set.description,
        sensor_set.gyro_model,
        sensor_set.accel_model,
    )


@pytest.fixture(scope="module")
def payload(thesis_budget: Any, thesis_scenario: Any) -> dict[str, Any]:
    from linerr.allocate import scenario_options

    return whatif_payload(
        thesis_budget,
        thesis_scenario.sensors(),
        thesis_scenario.limits,
        options=scenario_options(thesis_scenario),
        allocated={"gyro.bias": 0.5},
        name="thesis",
    )


def test_payload_is_generic_over_the_sensor_set(
    payload: dict[str, Any], thesis_budget: Any
) -> None:
    # every source with a tolerance is on the page, grouped by its dotted prefix
    names = set(payload["det"]["names"]) | set(payload["noise"]["names"])
    r = thesis_budget.responses
    expected = {
        n
        for n in thesis_budget.covariance.names
        if float(r.sources.tolerance[r.sources.index(n)]) > 0
    }
    assert names == expected
    groups = {g["name"] for g in payload["groups"]}
    assert groups == {n.rsplit(".", 1)[0] for n in expected}
    assert len(payload["t"]) <= MAX_POINTS + 1
    assert payload["t"][-1] == pytest.approx(float(r.time[-1]))


def test_sliders_show_small_angles_in_data_sheet_units(payload: dict[str, Any]) -> None:
    """The thesis writes its misalignments "5e-5 rad": the sliders show them as a data sheet
    does (the sensor spec's unit, urad), never in radians; quantization stays in arcsec."""
    groups = {g["name"]: g for g in payload["groups"]}
    for name in ("gyro.misalignment", "accel.misalignment"):
        assert groups[name]["unit"] == "urad"
        assert groups[name]["nominal"] == pytest.approx([50.0] * 6, rel=1e-12)
    assert groups["gyro.quantization"]["unit"] == "arcsec"
    assert groups["gyro.quantization"]["nominal"] == pytest.approx([1.57] * 3, rel=1e-12)
    assert all(g["unit"] not in ("rad", "SI") for g in payload["groups"])


def test_gravity_sliders_in_its_table_units(tmp_path: Path) -> None:
    """The deflection of the vertical (an angle) and the anomaly in the [gravity] table's units
    (arcsec, mGal), not SI."""
    from linerr.scenario import bundled_scenario_text, load_scenario

    text = bundled_scenario_text("thesis-aligned").replace(
        'sensor_rate = "50 Hz"', 'duration = "60 s"\nsensor_rate = "50 Hz"'
    )
    path = tmp_path / "aligned.toml"
    path.write_text(text, encoding="utf-8")
    sc = load_scenario(path)
    groups = {g["name"]: g for g in whatif_payload(sc.budget(), sc.sensors(), sc.limits)["groups"]}
    assert groups["gravity.deflection"]["unit"] == "arcsec"
    assert groups["gravity.deflection"]["nominal"] == pytest.approx([5.0, 5.0], rel=1e-12)
    assert groups["gravity.anomaly"]["unit"] == "mGal"
    assert groups["gravity.anomaly"]["nominal"] == pytest.approx([30.0], rel=1e-12)


def test_end_values_are_the_budgets_own(payload: dict[str, Any], thesis_budget: Any) -> None:
    """The float64 end values reproduce Python's CEP rate at the nominal set to rounding."""
    from linerr.propagate.cep import cep_from_covariance

    out = payload["outputs"]
    iN, iE = out.index("north"), out.index("east")
    Y = np.array(payload["det"]["Yend"])
    V = np.array(payload["noise"]["Vend"])
    pnn = (Y[:, iN] ** 2).sum() + V[:, iN].sum()
    pee = (Y[:, iE] ** 2).sum() + V[:, iE].sum()
    pne = (Y[:, iN] * Y[:, iE]).sum() + sum(payload["noise"]["Cend"])
    c = float(cep_from_covariance(np.array([[pnn, pne], [pne, pee]])))
    rate = c / (payload["t_end"] / 3600.0)
    expected = float(thesis_budget.covariance.cep_rate()[-1]) * 3600.0 / 1852.0
    assert rate == pytest.approx(expected, rel=1e-12)  # float64 throughout: rounding only


@pytest.fixture(scope="module")
def browser() -> Any:
    with headless_chromium(1400, 1000) as driver:
        yield driver


def _page(payload: dict[str, Any], folder: Path) -> str:
    path = folder / "what-if.html"
    path.write_text(render_whatif(payload), encoding="utf-8")
    return path.resolve().as_uri()


def _set_slider(driver: Any, element_id: str, value: float) -> None:
    driver.execute_script(
        "const el = document.getElementById(arguments[0]); el.value = String(arguments[1]);"
        "el.dispatchEvent(new Event('input', {bubbles: true}));",
        element_id,
        value,
    )


def test_page_recomputes_the_cep_rate_exactly(
    browser: Any,
    payload: dict[str, Any],
    tmp_path: Path,
    thesis_trajectory: Any,
    thesis_scenario: Any,
    thesis_vertical: Any,
) -> None:
    from linerr.propagate import error_budget

    browser.get(_page(payload, tmp_path))
    assert browser.execute_script("return typeof Plotly") == "object"  # inlined, offline
    nominal = float(browser.find_element("id", "cep-rate").get_attribute("data-value"))
    expected0 = float(payload_rate_nominal(payload))
    assert nominal == pytest.approx(expected0, rel=1e-12)
    # move the accelerometer-bias group and one gyro-bias axis, as a user would
    _set_slider(browser, "g-accel.bias", -0.3)
    _set_slider(browser, "a-gyro.bias.z", 0.25)
    scales = browser.execute_script("return Object.assign({}, window.linerrWhatIf.scales())")
    shown = float(browser.find_element("id", "cep-rate").get_attribute("data-value"))
    scaled = _scaled_set(thesis_scenario.sensors(), scales)
    b = error_budget(thesis_trajectory, scaled, vertical=thesis_vertical)
    expected = float(b.covariance.cep_rate()[-1]) * 3600.0 / 1852.0
    # the page computes in float64 from the float64 end values: 1e-6 is generous (observed ~1e-15)
    assert shown == pytest.approx(expected, rel=1e-6)
    assert shown != pytest.approx(nominal, rel=1e-3)  # the sliders did change the answer
    vn = float(browser.find_element("id", "sigma-v_north").get_attribute("data-value"))
    assert vn == pytest.approx(float(b.covariance.sigma()["v_north"][-1]) / 0.3048, rel=1e-6)
    errors = [e for e in browser.get_log("browser") if e["level"] == "SEVERE"]
    assert errors == []


_DRAG = """
const done = arguments[arguments.length - 1];
const el = document.getElementById(arguments[0]);
const values = arguments[1];
const out = [];
let i = 0;
function panels(gd) {
  // per y axis: its range and the largest |y| of its traces
  const out = {};
  for (const tr of gd.data) {
    const name = 'yaxis' + (tr.yaxis || 'y').slice(1);
    const top = Math.max(...Array.from(tr.y).filter(Number.isFinite).map(Math.abs));
    const cur = out[name] || {range: gd.layout[name].range.slice(), top: 0};
    cur.top = Math.max(cur.top, top);
    out[name] = cur;
  }
  return out;
}
function step() {
  if (i === values.length) { done(out); return; }
  el.value = String(values[i++]);
  el.dispatchEvent(new Event('input', {bubbles: true}));
  window.linerrWhatIf.whenDrawn().then(() => {
    const ms = document.getElementById('ms').dataset;
    const gd = document.getElementById('plot');
    out.push({
      total: Number(ms.value), compute: Number(ms.compute), draw: Number(ms.draw),
      panels: panels(gd),
      cepEnd: gd.data[0].y[gd.data[0].y.length - 1],
      rate: Number(document.getElementById('cep-rate').dataset.value),
    });
    setTimeout(step, 0);
  });
}
step();
"""


def test_a_slider_drag_redraws_the_latest_numbers(
    browser: Any, payload: dict[str, Any], tmp_path: Path, record_property: Any
) -> None:
    """A drag over the slider's whole range, one redraw after another: each drawn figure holds
    the recomputed numbers (the CEP history ends at the headline CEP), every panel's y range
    holds its data and is not mostly empty; the page's own timing of each recompute and redraw
    (input to drawn) is read and reported (the benchmark harness records the figure,
    benchmarks/bench_report.py)."""
    browser.get(_page(payload, tmp_path))
    browser.set_script_timeout(120)
    values = [-2.0 + 3.0 * k / 24 for k in range(25)] + [0.0]
    steps = browser.execute_async_script(_DRAG, "g-accel.bias", values)
    assert len(steps) == len(values)
    hours = payload["t_end"] / 3600.0
    for st in steps:
        # float32 history against the float64 headline: 1e-6 relative
        assert st["cepEnd"] == pytest.approx(st["rate"] * hours, rel=1e-6)
        assert len(st["panels"]) == 4
        for name, panel in st["panels"].items():
            lo, hi = panel["range"]
            assert lo in (0.0, -hi), name  # the radial panel starts at 0, the others symmetric
            assert panel["top"] <= hi, name  # every drawn curve inside its panel
            assert panel["top"] * 1.05 >= hi / 3.0, name  # and the panel not mostly empty
    assert steps[0]["panels"] != steps[-2]["panels"]  # x0.01 and x10 need other ranges
    times = np.array([st["total"] for st in steps])
    assert np.all(np.isfinite(times))
    assert np.all(times > 0.0)
    draws = np.array([st["draw"] for st in steps])
    record_property("whatif_redraw_median_ms", float(np.median(times)))
    record_property("whatif_redraw_max_ms", float(times.max()))
    print(
        f"what-if redraw (input to drawn): median {np.median(times):.1f} ms, max "
        f"{times.max():.1f} ms over {len(times)} moves (plotly part median {np.median(draws):.1f} "
        "ms); recorded by benchmarks/bench_report.py"
    )
    errors = [e for e in browser.get_log("browser") if e["level"] == "SEVERE"]
    assert errors == []


def test_allocated_button_loads_the_allocated_ratios(
    browser: Any, payload: dict[str, Any], tmp_path: Path
) -> None:
    browser.get(_page(payload, tmp_path))
    browser.find_element("id", "allocated").click()
    scales = browser.execute_script("return Object.assign({}, window.linerrWhatIf.scales())")
    assert scales["gyro.bias.x"] == pytest.approx(0.5, rel=1e-12)
    assert scales["accel.bias.x"] == 1.0
    browser.find_element("id", "nominal").click()
    scales = browser.execute_script("return Object.assign({}, window.linerrWhatIf.scales())")
    assert set(scales.values()) == {1.0}
    label = browser.find_element("id", "val-gyro.misalignment").text
    assert label.endswith("50.0 urad"), label  # data-sheet units, not 5e-05 rad
    rows = browser.find_elements("css selector", "#margins tr")
    assert len(rows) == len(payload["limits"])
    assert all(("within" in r.text) or ("exceeds" in r.text) for r in rows)


def payload_rate_nominal(payload: dict[str, Any]) -> float:
    """CEP rate at the nominal set from the payload's float64 end values (numpy)."""
    from linerr.propagate.cep import cep_from_covariance

    out = payload["outputs"]
    iN, iE = out.index("north"), out.index("east")
    Y = np.array(payload["det"]["Yend"])
    V = np.array(payload["noise"]["Vend"])
    P = np.array(
        [
            [
                (Y[:, iN] ** 2).sum() + V[:, iN].sum(),
                (Y[:, iN] * Y[:, iE]).sum() + sum(payload["noise"]["Cend"]),
            ],
            [
                (Y[:, iN] * Y[:, iE]).sum() + sum(payload["noise"]["Cend"]),
                (Y[:, iE] ** 2).sum() + V[:, iE].sum(),
            ],
        ]
    )
    return float(cep_from_covariance(P)) / (payload["t_end"] / 3600.0)
