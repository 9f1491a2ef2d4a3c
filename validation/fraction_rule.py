"""Why the Monte Carlo verdict is a simultaneous band: a right model that the old rule fails.

Run::

    python validation/fraction_rule.py [--runs 1000] [--seeds 1 2]

The gravity disturbance alone (thesis-aligned's [gravity] table and alignment, ideal sensors),
30 min: per seed and per output, the fraction of tested times inside the pointwise 99 %
chi-square band (the rule used before issue 19's Monte Carlo change required >= 95 %) beside the
simultaneous test's ``max |z|`` and critical value ``c`` (:mod:`linerr.validate.montecarlo`).
The field is slow (correlated over 20 nmi, constant during the alignment), so the sample sigma of
N runs wanders over long stretches of the profile at once; with 1,000 runs, seeds 1 and 2, the
fraction rule fails a model that matches (measured: seed 1 v_north 94.6 %, lat
87.2 %; seed 2 pitch 88.4 %, v_up 90.5 %) while every output stays inside the simultaneous band.
"""

from __future__ import annotations

import argparse
import re


def scenario_text() -> str:
    """thesis-aligned with ideal sensors: only its gravity disturbance and its alignment."""
    from linerr.scenario import bundled_scenario_text

    text = bundled_scenario_text("thesis-aligned")
    text = text.replace('set = "thesis-laser"', 'set = "ideal"')
    for table in ("sensors.gyro.bias_instability", "sensors.accel.bias_instability", "baro"):
        text = re.sub(rf"\[{re.escape(table)}\]\n(?:[^\[\n].*\n|\n)*?(?=\n*\[|\Z)", "", text)
    return text.replace('anomaly = "30 mGal"', 'anomaly = "0 mGal"')


def main(argv: list[str] | None = None) -> int:
    """Run the Monte Carlos and print both verdicts per seed."""
    import tempfile
    from pathlib import Path

    from linerr.nav import monte_carlo
    from linerr.scenario import load_scenario
    from linerr.validate import compare_monte_carlo
    from linerr.validate.metrics import noise_floors

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--runs", type=int, default=1000)
    p.add_argument("--seeds", type=int, nargs="+", default=[1, 2])
    p.add_argument("--workers", type=int, default=2)
    args = p.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "gravity-only.toml"
        path.write_text(scenario_text(), encoding="utf-8")
        sc = load_scenario(path)
    tr = sc.trajectory()
    bud = sc.budget(trajectory=tr)
    floors = noise_floors(sc.sensors(), sc.earth())
    for seed in args.seeds:
        mc = monte_carlo(
            tr, sc.sensors(), args.runs, seed=seed, workers=args.workers, **sc.simulator_options()
        )
        outs, _ = compare_monte_carlo(mc, bud.covariance, floors)
        print(
            f"seed {seed}, N = {args.runs}: output, fraction inside (old rule >= 95 %), "
            "max |z| / c (simultaneous)"
        )
        for o, c in outs.items():
            if not c.n_tested:
                continue
            old = "fails" if c.fraction_inside < 0.95 else "passes"
            new = "passes" if c.passed else "fails"
            print(
                f"  {o:8s} {100 * c.fraction_inside:5.1f} % ({old})   "
                f"{c.max_statistic:.2f} / {c.critical:.2f} ({new})"
            )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
