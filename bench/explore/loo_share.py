"""Exploratory (session 31): the signature mean's leave-one-probe-out error (each interior probe's mean against the
chord of its neighbours), carried to the hidden strength's segment as 4 w (1 − w) × its RMS, and its share of
w C w along w = C⁻¹Δ at the hidden strength, beside z there.   python3 loo_share.py OUT 1,2,3"""
import collections
import sys
import numpy as np
sys.path.insert(0, str(__import__("pathlib").Path(__file__).resolve().parent))
from common import hidden_labels, seeds_argument, signatures  # noqa
from residual_along_signature import covariance_at  # noqa
from extrudem.evidence import misfit

bench = signatures(sys.argv[1], seeds_argument(sys.argv[2]))
by = collections.defaultdict(list)
for label, name, x, seed, rotation in hidden_labels():
    c = bench.diagnosed(label, rotation, "explore")
    resp = c.responses[name]
    nodes, vals = resp._x, resp._y
    loo = {}
    for j in range(1, len(nodes) - 1):
        if nodes[j] == 0:
            continue
        t = (nodes[j] - nodes[j - 1]) / (nodes[j + 1] - nodes[j - 1])
        loo[j] = vals[j] - ((1 - t) * vals[j - 1] + t * vals[j + 1])
    k = min(max(int(np.searchsorted(nodes, x)) - 1, 0), len(nodes) - 2)
    w = (x - nodes[k]) / (nodes[k + 1] - nodes[k])
    have = [loo[j] for j in (k, k + 1) if j in loo]
    e = 4 * w * (1 - w) * (np.sqrt(np.mean(np.square(have), axis=0)) if have else np.zeros(len(nodes)))
    delta = resp(x)[0]
    C = covariance_at(c, name, x, delta)
    wv = np.linalg.solve(C, delta)
    tot = float(wv @ C @ wv)
    z = float(wv @ misfit.Measured(c.obs).residuals(c.p0 + delta)) / np.sqrt(tot)
    by[(name, x)].append((z, float(wv @ e) ** 2 / tot, float(wv @ (e * e * wv)) / tot, w))
for key, v in by.items():
    v = np.array(v)
    print(key, "segment w %.2f; mean z %+.2f, mean z2 %.2f; LOO share along w: rank-one %.2f, diag %.2f" % (
        v[0, 3], v[:, 0].mean(), (v[:, 0] ** 2).mean(), v[:, 1].mean(), v[:, 2].mean()))
