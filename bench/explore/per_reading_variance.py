"""Exploratory: the hidden effect's fit with the response's spread across packings estimated per reading instead of
pooled over the run's readings (ensemble.Response.from_runs pools it), the scale along Δ kept as it is.

    python3 bench/explore/per_reading_variance.py OUT PACKINGS 1,2,...   (probe packings; PACKINGS the ensemble's)

With probes on 9 packings a reading's own variance has 8 degrees of freedom, so whether the pooling is what the
68 % intervals lack shows without the noise of a 3-packing estimate. """
import sys

import numpy as np

from common import coverage_report, hidden_cases, seeds_argument, signatures
from extrudem.diagnosis import statistics, ensemble

bench = signatures(sys.argv[1], seeds_argument(sys.argv[3]), packings=int(sys.argv[2]))


def per_reading(c, name, response):
    """The response with each reading's own spread of the paired differences about their scaled mean."""
    base = {s: bench.done.get(c, c.model(s))[c.keep] for s in c.seeds}
    mean = np.abs(np.mean(list(base.values()), axis=0))
    mean = np.where(mean > 0, mean, 1.0)
    labels = np.array([statistics.group(o) for o in c.obs])
    variances = []
    for x in response.strengths:
        spec = bench.catalogue[name].spec(name, x)
        U = np.array([(bench.done.get(c, c.model(s, spec))[c.keep] - base[s]) / mean for s in bench.probe_seeds])
        P = len(U)
        v = np.zeros(U.shape[1])
        for g in np.unique(labels):
            idx = np.flatnonzero(labels == g)
            d = U[:, idx].mean(axis=0)
            dd = float(d @ d)
            rest = U[:, idx] - (np.outer(U[:, idx] @ d / dd, d) if dd > 0 and len(idx) > 1 else d)
            v[idx] = (rest ** 2).sum(axis=0) / (P - 1)
        variances.append(v * mean ** 2 * (1.0 + 1.0 / P))
    return ensemble.Response(name, response.strengths, response.deltas, np.array(variances), response.scales,
                             response.scale_dof)


rows = []
for label, name, x, *_, c in hidden_cases(bench):
    fits = {key: statistics.fit_one(c.likelihood, response) for key, response in
            (("pooled", c.responses[name]), ("per_reading", per_reading(c, name, c.responses[name])))}
    rows.append((x, fits))
    print(label, " ".join(f"{k} {f.strengths[0]:.3g} [{f.interval[0]:.3g}, {f.interval[1]:.3g}]" for k, f in fits.items()),
          flush=True)
coverage_report(rows, ("pooled", "per_reading"))
