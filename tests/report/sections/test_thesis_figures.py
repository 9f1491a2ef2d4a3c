"""The per-term figures (linerr/report/sections/thesis_figures.py): both branches start the way
the scenario says, and the baro and gravity terms have figures of their own."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from linerr.report.context import Context
from linerr.report.sections.thesis_figures import (
    reference_term_groups,
    reference_term_series,
    term_series,
)
from linerr.scenario import bundled_scenario_text, load_scenario


@pytest.fixture(scope="module")
def aligned_ctx(tmp_path_factory: pytest.TempPathFactory) -> Context:
    """thesis-aligned (alignment, bias instability, gravity, baro) cut to 300 s."""
    folder = tmp_path_factory.mktemp("aligned")
    text = bundled_scenario_text("thesis-aligned").replace(
        'sensor_rate = "50 Hz"', 'duration = "300 s"\nsensor_rate = "50 Hz"'
    )
    path = folder / "short.toml"
    path.write_text(text, encoding="utf-8")
    sc = load_scenario(path)
    ctx = Context(sc, folder, svg=False)
    ctx.trajectory = sc.trajectory()
    ctx.sensor_set = sc.sensors()
    ctx.budget = sc.budget(trajectory=ctx.trajectory)
    return ctx


def _lines(series: Any) -> tuple[Any, Any, Any]:
    nonlinear = next(s for s in series if s.label.endswith("alone (nonlinear)"))
    linear = next(s for s in series if s.label.endswith("alone (linear model)"))
    ideal = next(s for s in series if s.label.startswith("ideal sensors"))
    return nonlinear, linear, ideal


def _nrms(nonlinear: Any, linear: Any, ideal: Any, output: str) -> float:
    """NRMS of the linear line against the nonlinear one less the algorithm's own error (the
    ideal-sensor run), as linerr.validate scores a case."""
    nl = np.asarray(nonlinear.values[output], dtype=float)
    nl = nl - np.asarray(ideal.values[output], dtype=float)
    lin = np.interp(nonlinear.time_s, linear.time_s, np.asarray(linear.values[output], dtype=float))
    return float(np.sqrt(np.mean((nl - lin) ** 2)) / np.sqrt(np.mean(nl**2)))


def test_aligned_term_runs_start_aligned(aligned_ctx: Context) -> None:
    """After an alignment the accelerometer bias's tilt cancels its level error: the nonlinear
    run of the figure starts aligned like the linear response (it used to start at truth, a
    figure whose two lines disagreed by the whole alignment part: pitch 3e-3 deg at t = 0)."""
    nonlinear, linear, ideal = _lines(term_series(aligned_ctx, "accel.bias", "constant"))
    assert abs(float(np.asarray(nonlinear.values["pitch"])[0])) > 1e-3  # deg: an aligned start
    for o in ("pitch", "roll", "v_north", "v_east"):
        assert _nrms(nonlinear, linear, ideal, o) < 0.01, o


def test_reference_terms_have_figures(aligned_ctx: Context) -> None:
    """Every [baro] term and both gravity groups get a figure: the baro terms' linear responses
    agree with the simulator on the vertical channel to the validation bar; the gravity groups
    show a one-sigma envelope and one realisation."""
    groups = dict(reference_term_groups(aligned_ctx))
    assert groups == {
        "baro.bias": "constant",
        "baro.scale_factor": "constant",
        "baro.lag": "lag",
        "gravity.deflection": "gauss_markov",
        "gravity.anomaly": "gauss_markov",
    }
    for group in ("baro.bias", "baro.lag"):
        lines = _lines(reference_term_series(aligned_ctx, group, groups[group]))
        for o in ("alt", "v_up"):
            assert _nrms(*lines, o) < 0.01, (group, o)
    series = reference_term_series(aligned_ctx, "gravity.deflection", "gauss_markov")
    envelope = next(s for s in series if s.band)
    assert float(np.max(np.asarray(envelope.values["v_north"]))) > 0.0
