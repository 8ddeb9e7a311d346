"""Exploratory (session 35): are the 68 % intervals too narrow by their construction, or because YADE's data are not
what the likelihood says? Data drawn from the likelihood's own model, on YADE's signatures.

For each of the eight hidden cases of bench/hidden_campaign.py (replicate 0 on packings FIRST.., its rotation's
ensemble, probes on the given packings, no refinement: bench/interpolation_check.py's cases), DRAWS datasets are
drawn as the likelihood itself says data arise: the ensemble's mean plus the interpolated signature at the true
strength, plus a Gaussian draw of the likelihood's covariance at that strength (scales at 1: measurement, packing
scatter, the signature's own variance and its scale; bench/residual_along_signature.covariance_at). Each is fitted
as the diagnosis fits (statistics.fit_one on the same response). Nothing about YADE's own data enters but its
ensemble and signatures, so the coverage measures the interval's construction on YADE-shaped signatures (piecewise
linear between probes, bending in data space) with a model that is right by construction.

Reading, written before the first run: the construction is to blame if the 68 % intervals hold the truth in fewer
than 60 % of the draws in at least 2 of the 8 cases; it is cleared if every case is at 64 % or more; between,
undecided. (Scales drawn at 1 while the fit marginalises them: a right model covers at least as stated.)

    python3 bench/explore/exact_model.py OUT 1,2,3 [--draws 200] [--first-seed 325]
"""
import argparse
import sys

import numpy as np

from common import seeds_argument, signatures
from residual_along_signature import covariance_at
from extrudem.diagnosis import ensemble, statistics
from hidden_campaign import HIDDEN
from interpolation_check import Values  # 'measurements' without bounds: residual = prediction − values


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("out")
    ap.add_argument("probe_seeds", type=seeds_argument)
    ap.add_argument("--draws", type=int, default=200)
    ap.add_argument("--first-seed", type=int, default=325)
    a = ap.parse_args()
    bench = signatures(a.out, a.probe_seeds)
    totals = []
    for i, (name, x, _) in enumerate(HIDDEN):
        label = f"{name}={x:g}-{a.first_seed + 3 * i}"
        c = bench.diagnosed(label, i, "explore")
        response = c.responses[name]
        delta = response(x)[0]
        C = covariance_at(c, name, x, delta)
        L = np.linalg.cholesky(C)
        rng = np.random.default_rng(35_000 + i)
        in68 = in95 = 0
        for _ in range(a.draws):
            data = c.p0 + delta + L @ rng.standard_normal(len(delta))
            lik = ensemble.Likelihood(Values(data), c.sigma_meas, c.p0, c.scatter, deviations=c.likelihood.deviations)
            fit = statistics.fit_one(lik, response)
            in68 += fit.interval[0] <= x <= fit.interval[1]
            in95 += fit.interval95[0] <= x <= fit.interval95[1]
        totals.append((in68, in95))
        print(f"{label}: probes {list(response._x)}; in 68 % {in68}/{a.draws} = {in68 / a.draws:.2f}, "
              f"in 95 % {in95}/{a.draws} = {in95 / a.draws:.2f}", flush=True)
    low = sum(k < 0.60 * a.draws for k, _ in totals)
    print(f"cases below 0.60 at 68 %: {low} of {len(totals)}; all at 0.64 or more: "
          f"{all(k >= 0.64 * a.draws for k, _ in totals)}")


if __name__ == "__main__":
    sys.exit(main())
