"""Exploratory: z along the signature split into the data packing's base (ȳ − y_d(0)), its response
(Δ̄(x) − [y_d(x) − y_d(0)]) and the noise, for the hidden data on 301-324 (base runs made there).

    python3 bench/explore/split.py OUT 1,2,3   (after the base runs: python3 bench/explore/base_at_data.py OUT 301 324)

Exploratory (session 29): written after the rule's runs to read them, not a rule; its figures are in
docs/diagnosis.md, "Other probe packings, measured".
"""
import sys
import types
ROOT = __import__("pathlib").Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "py"))
sys.path.insert(0, str(ROOT / "bench"))
OUT = sys.argv[1]
import numpy as np
from extrudem import diagnosis
from hidden_campaign import HIDDEN
from interpolation_check import Signatures
draw = [int(s) for s in sys.argv[2].split(",")]
a = types.SimpleNamespace(out=OUT, preset="test", pool=40, packings=8, workers=2, probe_seeds=draw)
bench = Signatures(a, progress=None)
parts = []
for i, (name, x, _) in enumerate(HIDDEN):
    for j in range(3):
        seed = 301 + 3 * i + j
        label = f"{name}={x:g}-{seed}"
        c, delta = bench.case(label, i + j, name, x, "along")
        _, variance, scale, _ = c.responses[name](x)
        lik = c.likelihood
        C = np.diag(lik.var_meas + variance) + lik.inflate * lik.scatter.absolute(lik.mean)
        for r in lik.scatter.runs:
            C[np.ix_(r.index, r.index)] += scale[r.index][0] * np.outer(delta[r.index], delta[r.index])
        spec = bench.catalogue[name].spec(name, x)
        bench.done([(c, c.model(seed)), (c, c.model(seed, spec))])
        y0, yx = bench.done.get(c, c.model(seed))[c.keep], bench.done.get(c, c.model(seed, spec))[c.keep]
        w = np.linalg.solve(C, delta); norm = float(np.sqrt(w @ delta))
        total = float(w @ diagnosis.Measured(c.obs).residuals(c.p0 + delta)) / norm
        base = float(w @ (c.p0 - y0)) / norm
        response = float(w @ (delta - (yx - y0))) / norm
        parts.append((name, x, total, base, response, total - base - response))
        print(f"{label}: z {total:+.2f} = base {base:+.2f} + response {response:+.2f} + noise and bounds {total - base - response:+.2f}", flush=True)
P = np.array([p[2:] for p in parts])
print("mean over", len(P), ": z %+.2f, base %+.2f, response %+.2f, rest %+.2f" % tuple(P.mean(axis=0)))
print("mean square: z %.2f, base %.2f, response %.2f, rest %.2f" % tuple((P ** 2).mean(axis=0)))
