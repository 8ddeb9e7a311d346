"""Exploratory (not a rule): does a packing respond to an effect as to a scaled signature (a Δ̄(x)) or as to a
scaled strength (Δ̄(b x))? On the probes at the catalogue strengths on packings 1-9 (runs of the probe-draw rule).

    python3 bench/explore/shape.py OUT   (the probes on packings 1-9 made by the probe-draw rule's runs)
"""
import sys

import numpy as np
from scipy import optimize

from common import signatures
from extrudem.diagnosis import statistics

bench = signatures(sys.argv[1], [1, 2, 3])
label = "wall-slip=100-301"
c = bench.diagnosed(label, 0, "explore-shape")
P = range(1, 10)
done = bench.done
done([(c, c.model(s)) for s in P] + [(c, c.model(s, bench.catalogue[n].spec(n, x))) for n in bench.catalogue
                                      for x in bench.catalogue[n].strengths for s in P])
base = {s: done.get(c, c.model(s))[c.keep] for s in P}
mean = np.abs(np.mean(list(base.values()), axis=0))
groups = np.array([statistics.group(o) for o in c.obs])
sig = c.likelihood.sigma() / mean     # one observation's relative σ: the weights
for n in sorted(bench.catalogue):
    xs = sorted(bench.catalogue[n].strengths)
    U = {x: np.array([(done.get(c, c.model(s, bench.catalogue[n].spec(n, x)))[c.keep] - base[s]) / mean for s in P]) for x in xs}
    grid = np.array([x for x in xs if x < 0] + [0.0] + [x for x in xs if x > 0])
    D = np.array([U[x].mean(axis=0) if x != 0 else np.zeros(len(mean)) for x in grid])
    def dbar(x):
        x = np.clip(x, grid[0], grid[-1]); k = min(max(int(np.searchsorted(grid, x)) - 1, 0), len(grid) - 2)
        w = (x - grid[k]) / (grid[k + 1] - grid[k]); return D[k] + w * (D[k + 1] - D[k])
    for x in xs:
        rss_a = rss_b = rss_0 = 0.0
        for u in U[x]:
            d = dbar(x)
            for g in np.unique(groups):            # one factor per run, as the scale is
                i = groups == g
                wd, wu = d[i] / sig[i], u[i] / sig[i]
                rss_0 += float(((wu - wd) ** 2).sum())
                aa = float(wu @ wd) / max(float(wd @ wd), 1e-300)
                rss_a += float(((wu - aa * wd) ** 2).sum())
                f = lambda b: float((((u[i] - dbar(b * x)[i]) / sig[i]) ** 2).sum())
                bs = np.linspace(0.2, 3.0, 57); b0 = bs[np.argmin([f(b) for b in bs])]
                rss_b += min(f(b0), optimize.minimize_scalar(f, bounds=(max(b0 - 0.05, 0.01), b0 + 0.05), method="bounded").fun)
        print(f"{n} {x:g}: |Δ̄|/σ {np.sqrt(np.mean((dbar(x) / sig) ** 2)):.2f}; RSS none {rss_0:.1f}, signature scale {rss_a:.1f}, strength scale {rss_b:.1f}", flush=True)
