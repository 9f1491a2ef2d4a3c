"""``what-if.html``: the linear budget recomputed in the browser for any tolerance set.

One self-contained, offline page: plotly's own ``plotly.min.js`` (from the plotly package on
PyPI) inlined, the data embedded, no network. It embeds, from the report's budget, every
deterministic source's response history at its signed tolerance and every noise source's
variance history (decimated to at most :data:`MAX_POINTS` instants, float32) plus their values
at the last instant in float64; a slider per term group (log scale, x0.01 to x10, labelled in
data-sheet units) with a per-axis factor under it. Moving one recomputes by superposition, in
the browser, the error histories, the CEP and CEP rate, the per-axis velocity sigma and the
margin to every limit under the chosen reading of the spec (``whatif.js`` documents the
formulas: they are those of :mod:`linerr.propagate.covariance` and :mod:`linerr.propagate.cep`).
It starts at the nominal set; a button loads the allocated one.

Groups are the sources' dotted prefixes (``gyro.bias`` for ``gyro.bias.x``), taken from the
budget, so a new sensor term appears on the page without a change here.
"""

from __future__ import annotations

import base64
import html
import json
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from linerr.errors import LinerrError
from linerr.report.context import Context, report_unit

__all__ = ["MAX_POINTS", "PANELS", "WHATIF_OUTPUTS", "plotly_js", "whatif_payload", "write_whatif"]

FloatArray = NDArray[np.float64]

MAX_POINTS = 300
"""Most instants embedded per history (the last instant is always one of them)."""

WHATIF_OUTPUTS = ("roll", "pitch", "yaw", "v_north", "v_east", "v_up", "north", "east", "alt")
"""The linear outputs embedded (``north`` / ``east``: ground distance, nmi)."""

PANELS = (
    ("horizontal_position", "CEP / horizontal error", "nmi"),
    ("v_north", "north velocity error", "ft/s"),
    ("v_east", "east velocity error", "ft/s"),
    ("yaw", "yaw (heading) error", "deg"),
)
"""The page's panels: (output, title, unit). A slider move redraws only their changing traces
(plotly's animate fast path, ``whatif.js``); an axis is redrawn only when its range must change."""

_UNITS = {"north": "nmi", "east": "nmi"}


def plotly_js() -> str:
    """The text of plotly's bundled ``plotly.min.js`` (the plotly package from PyPI)."""
    try:
        ref = resources.files("plotly") / "package_data" / "plotly.min.js"
        return ref.read_text(encoding="utf-8")
    except (ModuleNotFoundError, FileNotFoundError) as exc:
        raise LinerrError(
            "what-if page: plotly's bundled plotly.min.js was not found; install plotly "
            f"(pip install plotly): {exc}"
        ) from exc


def _unit(output: str) -> str:
    return _UNITS.get(output) or report_unit(output)


def _b64(a: Any) -> str:
    return base64.b64encode(np.ascontiguousarray(a, dtype="<f4").tobytes()).decode("ascii")


def _picks(n: int) -> NDArray[np.int64]:
    step = max(1, int(np.ceil((n - 1) / (MAX_POINTS - 1))))
    idx = np.arange(0, n, step)
    return idx if idx[-1] == n - 1 else np.append(idx, n - 1)


def _to_report(values: FloatArray, rows: list[int], squared: bool) -> FloatArray:
    """(..., 11, ...) SI rows -> report units (squared for variances), axis -2 the outputs."""
    from linerr.units import to_unit

    out = np.empty((*values.shape[:-2], len(rows), *values.shape[-1:]))
    for j, (o, r) in enumerate(zip(WHATIF_OUTPUTS, rows, strict=True)):
        f = float(to_unit(1.0, _unit(o)))
        out[..., j, :] = values[..., r, :] * (f * f if squared else f)
    return out


def _sources(budget: Any) -> tuple[list[str], list[int], list[str], list[int]]:
    r, cov = budget.responses, budget.covariance
    det, cols = [], []
    for c, name in enumerate(r.names):
        i = r.sources.index(name)
        if float(r.sources.tolerance[i]) > 0.0:
            det.append(name)
            cols.append(c)
    noise, idx = [], []
    for k, s in enumerate(cov.noise_index):
        name = cov.names[s]
        if float(r.sources.tolerance[r.sources.index(name)]) > 0.0:
            noise.append(name)
            idx.append(k)
    return det, cols, noise, idx


def _groups(sensor_set: Any, table: Any, names: list[str]) -> list[dict[str, Any]]:
    """Sliders: one group per dotted prefix, members with their nominal tolerance in data-sheet
    units (:attr:`linerr.sensors.spec.SourceSpec.sheet_unit`: a small angle in urad or arcsec,
    never rad; the gravity disturbance in :data:`linerr.gravity.SHEET_UNITS`; the baro
    reference's terms and a given alignment's ``init.*`` errors in SI)."""
    from linerr.gravity import SHEET_UNITS
    from linerr.units import to_unit

    groups: dict[str, dict[str, Any]] = {}
    for name in names:
        g = name.rsplit(".", 1)[0]
        sensor, term = name.split(".")[:2]
        tol = float(table.tolerance[table.index(name)])
        if name in sensor_set:
            src = sensor_set.source(name)
            unit = src.sheet_unit or src.si_unit
            nominal = float(to_unit(src.tolerance, unit)) if unit else float(src.tolerance)
        elif sensor == "gravity" and term in SHEET_UNITS:
            unit = SHEET_UNITS[term]
            nominal = float(to_unit(tol, unit))
        else:
            unit, nominal = "SI", tol
        entry = groups.setdefault(g, {"name": g, "members": [], "nominal": [], "unit": unit})
        entry["members"].append(name)
        entry["nominal"].append(nominal)
    return list(groups.values())


def _limits(limits: Any) -> list[dict[str, Any]]:
    from linerr.units import to_unit

    out = []
    for lim in limits:
        if lim.output not in ("v_north", "v_east", "horizontal_position", "cep"):
            continue
        unit = report_unit("horizontal_position" if lim.output == "cep" else lim.output)
        out.append(
            {
                "output": lim.output,
                "unit": unit,
                "rate": None if lim.rate is None else float(to_unit(lim.rate, unit)),
                "floor": float(to_unit(lim.floor, unit)),
                "max": None if lim.max is None else float(to_unit(lim.max, unit)),
                "start": float(lim.start),
                "end": float(lim.end) if np.isfinite(lim.end) else 1e300,
            }
        )
    return out


def _reading(options: Any) -> dict[str, Any]:
    from linerr.allocate.probability import axis_factor, radial_factor
    from linerr.propagate.cep import N_THETA

    p_pos = float(getattr(options, "position_probability", 0.5))
    p_vel = float(getattr(options, "velocity_probability", 0.6827))
    return {
        "method": str(getattr(options, "method", "statistical")),
        "position_probability": p_pos,
        "velocity_probability": p_vel,
        "velocity_z": float(axis_factor(p_vel)),
        "radial_kappa": float(radial_factor(p_pos)),
        "noise_sigma": float(getattr(options, "noise_sigma", 3.0)),
        "directions": 180,
        "n_theta": int(N_THETA),
    }


def whatif_payload(
    budget: Any,
    sensor_set: Any,
    limits: Any,
    *,
    options: Any = None,
    allocated: dict[str, float] | None = None,
    name: str = "",
) -> dict[str, Any]:
    """The data the page embeds (JSON-ready; histories as base64 float32).

    Parameters
    ----------
    budget : ErrorBudget
    sensor_set : SensorSet
        The budget's set (display units of the sliders).
    limits : sequence of Limit
    options : AllocationOptions, optional
        The spec's reading (method, probabilities, noise sigma); default statistical.
    allocated : dict, optional
        Group -> allocated ratio (the button's set).
    name : str
        Scenario name.

    Returns
    -------
    dict
    """
    from linerr.errormodel.layout import LINEAR_OUTPUTS
    from linerr.propagate.cep import cep_coefficients

    r, cov = budget.responses, budget.covariance
    rows = [LINEAR_OUTPUTS.index(o) for o in WHATIF_OUTPUTS]
    det, cols, noise, nidx = _sources(budget)
    t = np.asarray(r.time, dtype=float)
    pick = _picks(len(t))
    # responses at the signed tolerance, (S, outputs, time), report units
    signed = np.asarray(r.linear)[:, :, cols] * np.asarray(r.value)[cols]  # (K, 11, S)
    Y = _to_report(np.transpose(signed, (2, 1, 0)), rows, squared=False)  # (S, O, K)
    noise_var = np.asarray(cov.noise_variance)[nidx]  # (N, K, 11)
    V = _to_report(np.transpose(noise_var, (0, 2, 1)), rows, squared=True)  # (N, O, K)
    f_nmi = float(1.0 / 1852.0)
    C = np.asarray(cov.noise_cross)[nidx] * f_nmi * f_nmi
    return {
        "scenario": name,
        "outputs": list(WHATIF_OUTPUTS),
        "units": {o: _unit(o) for o in WHATIF_OUTPUTS},
        "t": t[pick].tolist(),
        "t_end": float(t[-1] - t[0]),
        "det": {"names": det, "Y": _b64(Y[:, :, pick]), "Yend": Y[:, :, -1].tolist()},
        "noise": {
            "names": noise,
            "V": _b64(V[:, :, pick]),
            "C": _b64(C[:, pick]),
            "Vend": V[:, :, -1].tolist(),
            "Cend": C[:, -1].tolist(),
        },
        "groups": _groups(sensor_set, r.sources, det + noise),
        "allocated": allocated,
        "limits": _limits(limits),
        "cheb": cep_coefficients().tolist(),
        "reading": _reading(options),
        "panels": [list(p) for p in PANELS],
    }


_PAGE = """<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>linerr what-if: {title}</title>
<style>
body {{ font-family: -apple-system, "Segoe UI", Helvetica, Arial, sans-serif; margin: 0;
       padding: 0.8em 1.5em; color: #1b1b1b; }}
h1 {{ font-size: 1.4em; margin: 0.2em 0; }} .note {{ color: #555; font-size: 0.88em; }}
#wrap {{ display: flex; gap: 1.2em; }} #controls {{ width: 340px; flex: none; font-size: 0.86em; }}
#main {{ flex: 1; min-width: 0; }} .group {{ margin-bottom: 0.5em; }}
.group label {{ display: block; font-weight: 600; }} .val {{ font-weight: normal; color: #333; }}
input[type=range] {{ width: 100%; }} .axis {{ font-size: 0.9em; color: #444; }}
.head {{ display: flex; gap: 2em; font-size: 1.05em; margin: 0.4em 0; flex-wrap: wrap; }}
.head b {{ font-size: 1.2em; }} table {{ border-collapse: collapse; font-size: 0.9em; }}
td, th {{ border: 1px solid #ccc; padding: 0.15em 0.5em; text-align: left; }}
.pass {{ color: #1a7f37; font-weight: 600; }} .fail {{ color: #b42318; font-weight: 600; }}
button {{ margin-right: 0.5em; }}
</style></head><body>
<h1>What if: the error budget of {title} for any tolerance set</h1>
<p class="note">Each slider scales one term group (every axis together; log scale, x0.01 to
x10, the label shows the first axis in data-sheet units); "per axis" scales one axis on top. The
page recomputes the linear budget by superposition, offline, as linerr does (see the script's
header). Headline numbers are exact (float64 end values); histories and margins use the
embedded histories ({n_points} instants, float32). <a href="index.html">Back to the report</a>.
</p>
<div id="wrap"><div id="controls">
<p><button id="nominal">nominal set</button><button id="allocated">allocated set</button></p>
<p>Reading of the spec: <select id="reading">
<option value="statistical">statistical (probabilities)</option>
<option value="worst_case">guaranteed worst case</option>
<option value="signed">thesis's signed run</option></select></p>
<div id="sliders"></div></div>
<div id="main"><div class="head">
<span>CEP rate at the end: <b id="cep-rate"></b> nmi/hr</span>
<span>CEP at the end: <b id="cep-end"></b> nmi</span>
<span>sigma v_north: <b id="sigma-v_north"></b> ft/s</span>
<span>sigma v_east: <b id="sigma-v_east"></b> ft/s</span>
<span class="note">recomputed in <span id="ms"></span> ms</span></div>
<p class="note"><span style="color:#1f77b4">&#9472;&#9472; one sigma (CEP on the
horizontal panel)</span> &nbsp; <span style="color:#e76f51">- - deterministic error (signed
tolerances)</span> &nbsp; <span style="color:#b42318">&middot;&middot;&middot; spec limit</span>
&nbsp; (drag to zoom, double-click to reset)</p>
<table><thead><tr><th>limit</th><th>margin</th><th>value / limit</th><th>at [min]</th></tr>
</thead><tbody id="margins"></tbody></table>
<div id="plot"></div></div></div>
<script>{plotly}</script>
<script type="application/json" id="whatif-data">{data}</script>
<script>{script}</script>
</body></html>
"""


def render_whatif(payload: dict[str, Any]) -> str:
    """The page's HTML for a :func:`whatif_payload`."""
    script = (resources.files("linerr.report") / "whatif.js").read_text(encoding="utf-8")
    data = json.dumps(payload, separators=(",", ":"), allow_nan=False).replace("</", "<\\/")
    return _PAGE.format(
        title=html.escape(payload["scenario"] or "the scenario"),
        n_points=len(payload["t"]),
        plotly=plotly_js(),
        data=data,
        script=script,
    )


def write_whatif(ctx: Context, path: Path) -> Path:
    """Write the report's what-if page (the allocated set from the allocation section, if any).

    Parameters
    ----------
    ctx : Context
    path : Path

    Returns
    -------
    Path
    """
    from linerr.fileio import write_text

    alloc = ctx.cache.get("allocation")
    allocated = options = None
    if alloc is not None:
        options = alloc["options"]
        res = alloc["main"].result
        if res.feasible:
            allocated = {g: float(x) for g, x in res.ratios.items()}
    payload = whatif_payload(
        ctx.budget,
        ctx.sensor_set,
        ctx.scenario.limits,
        options=options,
        allocated=allocated,
        name=ctx.scenario.name,
    )
    write_text(path, render_whatif(payload))
    return Path(path)
