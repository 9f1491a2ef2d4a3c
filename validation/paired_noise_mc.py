"""Monte Carlo of the noise terms alone, paired against the linear response to the same draws.

    python validation/paired_noise_mc.py [SCENARIO] [--runs 1000] [--seed 2]

``linerr validate`` compares the Monte Carlo's sample sigma with the covariance of every source.
The constant terms' draws then bring their own sampling error (about 1/sqrt(2N) per sigma). This
script removes it. Every run's constant draw is replayed: the Monte Carlo engine draws it first
from the run's generator, ``make_draw(mode="random", rng=default_rng(run_seed(seed, i)))``. The
linear response to those exact values is subtracted from the nonlinear run. What is left is the
noise terms' response (random walks, quantization and their alignment residuals), plus the
nonlinearity. Its sample sigma is held to the same pointwise 99 % chi-square band against the
noise-only covariance. The script prints the fraction of times inside the band (of linear /
sample sigma) per position and velocity output, over the times after the first minute, where the
position sigma passes its noise floor.
"""

from __future__ import annotations

import argparse
import sys


def main(argv: list[str] | None = None) -> int:
    """Run the paired Monte Carlo and print the fraction of times inside the band."""
    import numpy as np

    from linerr.errormodel.layout import LINEAR_OUTPUTS
    from linerr.nav import monte_carlo, run_seed
    from linerr.scenario import load_scenario
    from linerr.sensors import make_draw
    from linerr.validate.montecarlo import chi2_sigma_band, mc_histories

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("scenario", nargs="?", default="thesis-aligned")
    p.add_argument("--runs", type=int, default=1000)
    p.add_argument("--seed", type=int, default=2)
    p.add_argument("--workers", type=int, default=2)
    args = p.parse_args(argv)

    sc = load_scenario(args.scenario)
    tr = sc.trajectory()
    budget = sc.budget(trajectory=tr)
    ss = sc.sensors()
    r = budget.responses
    const = [n for n in r.names if r.sources.kinds[r.sources.index(n)] == "constant"]
    noise = [
        n for n, k in zip(r.sources.names, r.sources.kinds, strict=True) if k not in ("constant",)
    ]
    opts = sc.simulator_options()
    mc = monte_carlo(tr, ss, args.runs, seed=args.seed, workers=args.workers, **opts)
    hist = mc_histories(mc)
    W = np.zeros((args.runs, len(r.names)))
    for i in range(args.runs):
        draw = make_draw(ss, mode="random", rng=np.random.default_rng(run_seed(args.seed, i)))
        for n in const:
            W[i, r.names.index(n)] = draw.value(n)
    lo, hi = chi2_sigma_band(args.runs, 0.99)
    sig = budget.covariance.sigma(noise)
    print(
        f"{sc.name}, seed {args.seed}, N = {args.runs}: band of linear / sample sigma "
        f"[{lo:.4f}, {hi:.4f}]"
    )
    worst = 1.0
    pairs = (("v_north", "v_north"), ("v_east", "v_east"), ("lat", "north"), ("lon", "east"))
    for out, key in pairs:
        pred = W @ r.linear[:, LINEAR_OUTPUTS.index(key), :].T
        n = min(pred.shape[1], hist[out].shape[1])
        res = hist[out][:, :n] - pred[:, :n]
        s = np.asarray(sig[key])[:n]
        ratio = s[60:] / res.std(axis=0, ddof=1)[60:]
        inside = float(np.mean((ratio > lo) & (ratio < hi)))
        worst = min(worst, inside)
        print(f"  {out:8s} inside {100 * inside:5.1f} %  (ratio at end {ratio[-1]:.3f})")
    return 0 if worst >= 0.95 else 1


if __name__ == "__main__":
    sys.exit(main())
