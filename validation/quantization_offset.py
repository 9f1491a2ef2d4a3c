"""Quantization alone on the thesis mission: the simulator against the linear model.

Run::

    python validation/quantization_offset.py [gyro|accel] [n_runs]

With only the gyro (or accelerometer) quantization on, prints at the end of the 30-min mission
(each run minus the ideal-sensor run):

* the simulator with the quantizer's remainder started at 0 (the thesis read literally, and
  linerr before issue 19): a -1/2 pulse mean offset of every accumulated output;
* the linear model's response to that -1/2 pulse offset (:mod:`linerr.propagate.quantization`),
  which explains the figure;
* the simulator with the centred start 1/2 (the deterministic default now: rounding);
* the linear one sigma of the random-start quantizer;
* with ``n_runs`` > 0, the Monte Carlo (random start drawn per run) sample deviation and the
  fraction of output times whose ratio ``sigma_lin / s`` lies in the 99 % chi-square band.
"""

from __future__ import annotations

import sys

import numpy as np

from linerr.errormodel.layout import LINEAR_OUTPUTS
from linerr.nav import monte_carlo, simulate
from linerr.propagate.quantization import quantization_offset
from linerr.scenario import load_scenario
from linerr.sensors import Draw
from linerr.validate.cases import difference, nonlinear_outputs
from linerr.validate.montecarlo import chi2_sigma_band, mc_histories

_ROW = {n: i for i, n in enumerate(LINEAR_OUTPUTS)}


def _line(label: str, north: float, east: float, vn: float, ve: float) -> str:
    speed = float(np.hypot(vn, ve))
    return f"  {label:<38s} north {north:+8.2f} m  east {east:+8.2f} m  speed {speed:.4f} m/s"


def main() -> None:
    """Print the figures (see the module docstring)."""
    which = sys.argv[1] if len(sys.argv) > 1 else "gyro"
    n_runs = int(sys.argv[2]) if len(sys.argv) > 2 else 0
    sc = load_scenario("thesis")
    tr = sc.trajectory()
    ss = sc.sensors()
    opts = sc.simulator_options()
    quant = [s for s in ss.sources if s.prefix == f"{which}.quantization"]
    ideal = nonlinear_outputs(simulate(tr, None, **opts))
    values = {s.name: s.tolerance for s in quant}
    bud = sc.budget(trajectory=tr)
    _, Y = quantization_offset(bud.model, [s.sensor for s in quant], [s.axis for s in quant])
    y = Y[-1] @ (-0.5 * np.array([s.tolerance for s in quant]))
    print(f"{which}.quantization alone, thesis mission, {tr.time[-1]:g} s (run minus ideal run):")
    for label, phase in (("simulator, remainder starts at 0", 0.0), ("centred start 1/2", 0.5)):
        draw = Draw(ss.name, values, phases={s.name: phase for s in quant})
        d = difference(nonlinear_outputs(simulate(tr, ss, draw, **opts)), ideal)
        print(_line(label, d["lat"][-1], d["lon"][-1], d["v_north"][-1], d["v_east"][-1]))
        if phase == 0.0:
            vals = (y[_ROW["north"]], y[_ROW["east"]], y[_ROW["v_north"]], y[_ROW["v_east"]])
            print(_line("linear, -1/2 pulse offset", *vals))
    sig = bud.covariance.sigma(f"{which}.quantization")
    print(
        f"  linear one sigma, random start:        north {sig['north'][-1]:8.2f} m  east "
        f"{sig['east'][-1]:8.2f} m  v_N {sig['v_north'][-1]:.4f} v_E {sig['v_east'][-1]:.4f} m/s"
    )
    if not n_runs:
        return
    mc = monte_carlo(tr, ss, n_runs, seed=1, only=f"{which}.quantization", **opts)
    h = mc_histories(mc)
    lo, hi = chi2_sigma_band(n_runs, 0.99)
    print(f"  Monte Carlo, {n_runs} runs; 99 % band of sigma_lin / s [{lo:.3f}, {hi:.3f}]:")
    lin = {**sig, "lat": sig["north"], "lon": sig["east"]}
    for o in ("v_north", "v_east", "v_up", "lat", "lon", "alt"):
        s = h[o].std(axis=0, ddof=1)
        ok = (np.asarray(mc.time_s) > 0) & (s > 0)
        r = np.asarray(lin[o])[: s.size][ok] / s[ok]
        inside = float(np.mean((r >= lo) & (r <= hi)))
        print(
            f"    {o:<8s} end: s {s[-1]:.4g}, linear {np.asarray(lin[o])[s.size - 1]:.4g}; "
            f"inside {inside:6.1%}, ratio median {np.median(r):.3f} [{r.min():.3f}, {r.max():.3f}]"
        )


if __name__ == "__main__":
    main()
