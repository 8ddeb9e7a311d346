"""Exploratory: the hidden effect's fit with each reading's stated uncertainty taken relative to the prediction
(σ_i / |y_i| × |ȳ_i|, ȳ the base ensemble's mean) instead of to the noisy reading itself, against the fit as it is.

    python3 bench/explore/relative_sigma.py OUT 1,2,3

Exploratory (session 29): written after the probe-draw rule's runs to read them, not a rule; its figures are in
docs/diagnosis.md, "Other probe packings, measured".
"""
import sys
import types
ROOT = __import__("pathlib").Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "py"))
sys.path.insert(0, str(ROOT / "bench"))
OUT = sys.argv[1]
import numpy as np  # noqa: E402
from extrudem import diagnose, diagnosis, ensemble  # noqa: E402
from hidden_campaign import HIDDEN  # noqa: E402
from interpolation_check import Signatures  # noqa: E402
seeds = [int(s) for s in sys.argv[2].split(",")]
a = types.SimpleNamespace(out=OUT, preset="test", pool=40, packings=8, workers=2, probe_seeds=seeds)
bench = Signatures(a, progress=None)
counts = {"as_is": [0, 0], "relative_to_prediction": [0, 0]}
n = 0
for first in (301, 325, 349):
    for i, (name, x, _) in enumerate(HIDDEN):
        for j in range(3):
            label = f"{name}={x:g}-{first + 3 * i + j}"
            c = diagnose.Case(bench.root / "hidden" / label, bench.root / ("explore" + bench.tag) / label, bench.preset,
                              bench.rotations[(i + j) % len(bench.rotations)][1])
            diagnose._diagnose([c], bench.done, bench.probe_seeds, sorted(bench.catalogue), bench.catalogue, 0.1, 0, None)
            values = np.array([abs(o.value) for o in c.obs])
            relative = c.sigma_meas / np.where(values > 0, values, 1.0) * np.abs(c.p0)
            lik = ensemble.Likelihood(diagnosis.Measured(c.obs), relative, c.p0, c.scatter,
                                      deviations=c.likelihood.deviations)
            line = [label]
            for key, likelihood in (("as_is", c.likelihood), ("relative_to_prediction", lik)):
                f = diagnosis.fit_one(likelihood, c.responses[name])
                counts[key][0] += f.interval[0] <= x <= f.interval[1]
                counts[key][1] += f.interval95[0] <= x <= f.interval95[1]
                line.append(f"{key} {f.strengths[0]:.3g} [{f.interval[0]:.3g}, {f.interval[1]:.3g}]")
            n += 1
            print(" ".join(line), flush=True)
for key, (k68, k95) in counts.items():
    print(f"{key}: in 68 % {k68} of {n}, in 95 % {k95}")
