"""Exploratory: the hidden effect's fit with the response's spread across packings estimated per reading instead of
pooled over the run's readings (ensemble.Response.from_runs pools it), the scale along Δ kept as it is.

    python3 bench/explore/per_reading_variance.py OUT PACKINGS 1,2,...   (probe packings; PACKINGS the ensemble's)

With probes on 9 packings a reading's own variance has 8 degrees of freedom, so whether the pooling is what the
68 % intervals lack shows without the noise of a 3-packing estimate. Exploratory (session 29), not a rule; its
figures are in docs/diagnosis.md, "Other probe packings, measured".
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
seeds = [int(s) for s in sys.argv[3].split(",")]
a = types.SimpleNamespace(out=OUT, preset="test", pool=40, packings=int(sys.argv[2]), workers=2, probe_seeds=seeds)
bench = Signatures(a, progress=None)


def per_reading(c, name, response):
    """The response with each reading's own spread of the paired differences about their scaled mean."""
    base = {s: bench.done.get(c, c.model(s))[c.keep] for s in c.seeds}
    mean = np.abs(np.mean(list(base.values()), axis=0))
    mean = np.where(mean > 0, mean, 1.0)
    labels = np.array([diagnosis.group(o) for o in c.obs])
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


counts = {"pooled": [0, 0], "per_reading": [0, 0]}
n = 0
for first in (301, 325, 349):
    for i, (name, x, _) in enumerate(HIDDEN):
        for j in range(3):
            label = f"{name}={x:g}-{first + 3 * i + j}"
            c = diagnose.Case(bench.root / "hidden" / label, bench.root / ("explore" + bench.tag) / label, bench.preset,
                              bench.rotations[(i + j) % len(bench.rotations)][1])
            diagnose._diagnose([c], bench.done, bench.probe_seeds, sorted(bench.catalogue), bench.catalogue, 0.1, 0, None)
            line = [label]
            for key, response in (("pooled", c.responses[name]), ("per_reading", per_reading(c, name, c.responses[name]))):
                f = diagnosis.fit_one(c.likelihood, response)
                counts[key][0] += f.interval[0] <= x <= f.interval[1]
                counts[key][1] += f.interval95[0] <= x <= f.interval95[1]
                line.append(f"{key} {f.strengths[0]:.3g} [{f.interval[0]:.3g}, {f.interval[1]:.3g}]")
            n += 1
            print(" ".join(line), flush=True)
for key, (k68, k95) in counts.items():
    print(f"{key}: in 68 % {k68} of {n}, in 95 % {k95}")
