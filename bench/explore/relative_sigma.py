"""Exploratory: the hidden effect's fit with each reading's stated uncertainty taken relative to the prediction
(σ_i / |y_i| × |ȳ_i|, ȳ the base ensemble's mean) instead of to the noisy reading itself, against the fit as it is.

    python3 bench/explore/relative_sigma.py OUT 1,2,3      (the probe packings)
"""
import sys

import numpy as np

from common import coverage_report, hidden_cases, seeds_argument, signatures
from extrudem.evidence import misfit
from extrudem.diagnosis import statistics, ensemble

bench = signatures(sys.argv[1], seeds_argument(sys.argv[2]))
rows = []
for label, name, x, *_, c in hidden_cases(bench):
    values = np.array([abs(o.value) for o in c.obs])
    relative = c.sigma_meas / np.where(values > 0, values, 1.0) * np.abs(c.p0)
    lik = ensemble.Likelihood(misfit.Measured(c.obs), relative, c.p0, c.scatter, deviations=c.likelihood.deviations)
    fits = {key: statistics.fit_one(likelihood, c.responses[name])
            for key, likelihood in (("as_is", c.likelihood), ("relative_to_prediction", lik))}
    rows.append((x, fits))
    print(label, " ".join(f"{k} {f.strengths[0]:.3g} [{f.interval[0]:.3g}, {f.interval[1]:.3g}]" for k, f in fits.items()),
          flush=True)
coverage_report(rows, ("as_is", "relative_to_prediction"))
