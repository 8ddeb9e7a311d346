"""Exploratory: z along the signature split into the data packing's base (ȳ − y_d(0)), its response
(Δ̄(x) − [y_d(x) − y_d(0)]) and the noise, for the hidden data on 301-324 (base runs made there).

    python3 bench/explore/split.py OUT 1,2,3   (after the base runs: python3 bench/explore/base_at_data.py OUT 301 324)
"""
import sys

import numpy as np

from common import hidden_labels, seeds_argument, signatures
from residual_along_signature import covariance_at
from extrudem.evidence import misfit

bench = signatures(sys.argv[1], seeds_argument(sys.argv[2]))
parts = []
for label, name, x, seed, rotation in hidden_labels(blocks=(301,)):
    c, delta = bench.case(label, rotation, name, x, "explore")   # delta: the signature at x on the probe packings
    C = covariance_at(c, name, x, delta)
    spec = bench.catalogue[name].spec(name, x)
    bench.done([(c, c.model(seed)), (c, c.model(seed, spec))])
    y0, yx = bench.done.get(c, c.model(seed))[c.keep], bench.done.get(c, c.model(seed, spec))[c.keep]
    w = np.linalg.solve(C, delta)
    norm = float(np.sqrt(w @ delta))
    total = float(w @ misfit.Measured(c.obs).residuals(c.p0 + delta)) / norm
    base = float(w @ (c.p0 - y0)) / norm
    response = float(w @ (delta - (yx - y0))) / norm
    parts.append((total, base, response, total - base - response))
    print(f"{label}: z {total:+.2f} = base {base:+.2f} + response {response:+.2f} + noise and bounds "
          f"{total - base - response:+.2f}", flush=True)
P = np.array(parts)
print("mean over", len(P), ": z %+.2f, base %+.2f, response %+.2f, rest %+.2f" % tuple(P.mean(axis=0)))
print("mean square: z %.2f, base %.2f, response %.2f, rest %.2f" % tuple((P ** 2).mean(axis=0)))
