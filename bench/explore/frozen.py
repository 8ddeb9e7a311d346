"""Exploratory: where do fits go when the signature's own variance (and its scale) is left out of the likelihood?

    python3 bench/explore/frozen.py OUT 1,2,3      (the probe packings)
"""
import sys

import numpy as np

from common import coverage_report, hidden_cases, seeds_argument, signatures
from extrudem.diagnosis import statistics, ensemble

bench = signatures(sys.argv[1], seeds_argument(sys.argv[2]))
rows, names, keys = [], [], ("as_is", "no_sig_var", "no_scale")
for label, name, x, *_, c in hidden_cases(bench):
    r = c.responses[name]
    variants = (r, ensemble.Response(r.effect, r.strengths, r.deltas, np.zeros_like(r.variances), np.zeros_like(r.scales),
                                     np.inf),
                ensemble.Response(r.effect, r.strengths, r.deltas, r.variances, np.zeros_like(r.scales), np.inf))
    fits = {k: statistics.fit_one(c.likelihood, v) for k, v in zip(keys, variants)}
    rows.append((x, fits))
    names.append(f"{name} {x:g}")
    print(label, " ".join(f"{k} {f.strengths[0]:.3g} [{f.interval[0]:.3g},{f.interval[1]:.3g}]" for k, f in fits.items()),
          flush=True)
coverage_report(rows, keys)
for key in keys:
    for case in sorted(set(names)):
        mine = [(x, f[key]) for (x, f), n in zip(rows, names) if n == case]
        print(f"    {key} {case}: fitted above the truth in {sum(f.strengths[0] > x for x, f in mine)} of {len(mine)}, "
              f"median fit {np.median([f.strengths[0] for _, f in mine]):.4g}")
