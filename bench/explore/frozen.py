"""Exploratory (not a rule): where do fits go when the signature's own variance is left out of the likelihood?

    python3 bench/explore/frozen.py OUT 1,2,3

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
from extrudem import diagnose, diagnosis, ensemble
from hidden_campaign import HIDDEN
from interpolation_check import Signatures
seeds = tuple(int(s) for s in sys.argv[2].split(","))
a = types.SimpleNamespace(out=OUT, preset="test", pool=40, packings=8, workers=2, probe_seeds=list(seeds))
bench = Signatures(a, progress=None)
rows = []
for first in (301, 325, 349):
    for i, (name, x, _) in enumerate(HIDDEN):
        for j in range(3):
            label = f"{name}={x:g}-{first + 3 * i + j}"
            c = diagnose.Case(bench.root / "hidden" / label, bench.root / ("explore" + bench.tag) / label, bench.preset,
                              bench.rotations[(i + j) % len(bench.rotations)][1])
            diagnose._diagnose([c], bench.done, bench.probe_seeds, sorted(bench.catalogue), bench.catalogue, 0.1, 0, None)
            r = c.responses[name]
            out = {"case": label, "effect": name, "x": x}
            for key, resp in (("as_is", r), ("no_sig_var", ensemble.Response(r.effect, r.strengths, r.deltas, np.zeros_like(r.variances), np.zeros_like(r.scales), np.inf)),
                              ("no_scale", ensemble.Response(r.effect, r.strengths, r.deltas, r.variances, np.zeros_like(r.scales), np.inf))):
                f = diagnosis.fit_one(c.likelihood, resp)
                out[key] = (f.strengths[0], f.interval, f.interval95, f.p_value())
            rows.append(out)
            print(label, " ".join(f"{k} {out[k][0]:.3g} [{out[k][1][0]:.3g},{out[k][1][1]:.3g}]" for k in ("as_is", "no_sig_var", "no_scale")), flush=True)
for key in ("as_is", "no_sig_var", "no_scale"):
    in68 = sum(r[key][1][0] <= r["x"] <= r[key][1][1] for r in rows)
    in95 = sum(r[key][2][0] <= r["x"] <= r[key][2][1] for r in rows)
    above = sum(r[key][0] > r["x"] for r in rows)
    print(key, "in68", in68, "in95", in95, "above", above, "of", len(rows))
    for e in sorted({r["effect"] + " " + str(r["x"]) for r in rows}):
        sub = [r for r in rows if r["effect"] + " " + str(r["x"]) == e]
        print("   ", e, "in68", sum(r[key][1][0] <= r["x"] <= r[key][1][1] for r in sub), "above", sum(r[key][0] > r["x"] for r in sub), "median fit", np.median([r[key][0] for r in sub]))
