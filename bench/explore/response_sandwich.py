"""Exploratory (session 31): along w = C(x)^-1 Δ(x) at the hidden strength, the variance parts the likelihood
predicts (measurement, base packings, signature's rest and scale) against what the ensemble's own packings show:
the 8 base packings' deviations (the existing sandwich) and the 3 probe packings' paired differences about their
mean (interpolated per packing between probes, as Response interpolates the mean).

    python3 response_sandwich.py OUT 1,2,3
"""
import sys
import numpy as np
sys.path.insert(0, str(__import__("pathlib").Path(__file__).resolve().parent))
from common import hidden_labels, seeds_argument, signatures  # noqa
from residual_along_signature import covariance_at  # noqa
from extrudem.evidence import misfit

bench = signatures(sys.argv[1], seeds_argument(sys.argv[2]))
probe_seeds = seeds_argument(sys.argv[2])
rows = []
for label, name, x, seed, rotation in hidden_labels():
    c = bench.diagnosed(label, rotation, "explore")
    cat = bench.catalogue[name]
    resp = c.responses[name]
    delta, variance, scale, _ = resp(x)
    C = covariance_at(c, name, x, delta)
    w = np.linalg.solve(C, delta)
    lik = c.likelihood
    total = float(w @ C @ w)
    meas = float(w @ (lik.var_meas * w))
    base_model = float(w @ (lik.inflate * lik.scatter.absolute(lik.mean)) @ w)
    base_sample = lik.inflate * sum(float((lik.deviations[:, r.index] @ w[r.index]).var(ddof=1)) for r in lik.scatter.runs)
    rest_model = float(w @ (variance * w))
    scale_model = sum(scale[r.index][0] * float(w[r.index] @ delta[r.index]) ** 2 for r in lik.scatter.runs)
    # per probe packing: its paired difference at x, interpolated between probes through (0, 0)
    xs = np.array(sorted(c.probes[name]))
    per = []
    for s in probe_seeds:
        b = bench.done.get(c, c.model(s))[c.keep]
        d = np.array([bench.done.get(c, c.model(s, cat.spec(name, xj)))[c.keep] - b for xj in xs])
        nodes = np.concatenate([xs[xs < 0], [0.0], xs[xs > 0]])
        vals = np.vstack([d[xs < 0], np.zeros((1, d.shape[1])), d[xs > 0]])
        per.append(np.array([np.interp(x, nodes, vals[:, i]) for i in range(d.shape[1])]))
    per = np.array(per)
    P = len(per)
    resp_sample = (1 + 1 / P) * float(((per - per.mean(axis=0)) @ w).var(ddof=1))
    r = misfit.Measured(c.obs).residuals(c.p0 + delta)
    z = float(w @ r) / np.sqrt(total)
    rows.append((name, x, total, meas, base_model, base_sample, rest_model, scale_model, resp_sample, z))
    print(f"{label}: z {z:+.2f}; shares of wCw: meas {meas/total:.2f} base {base_model/total:.2f} (sample {base_sample/total:.2f})"
          f" rest {rest_model/total:.2f} scale {scale_model/total:.2f} (probes' sample {resp_sample/total:.2f})", flush=True)
import collections
by = collections.defaultdict(list)
for row in rows:
    by[(row[0], row[1])].append(row)
for k, v in by.items():
    v = np.array([r[2:] for r in v])
    t = v[:, 0]
    print(k, "mean shares: meas %.2f base %.2f (sample %.2f) rest %.2f scale %.2f (probe sample %.2f); mean z2 %.2f" % (
        *(np.mean(v[:, i] / t) for i in range(1, 7)), np.mean(v[:, 7] ** 2)))
