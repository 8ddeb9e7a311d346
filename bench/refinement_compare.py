"""Variants of the diagnosis on the closed-form world (docs/diagnosis.md: change C's stage 1, study D), compared on the
datasets every variant diagnosed, from the verdicts of bench/refinement_calibration.py gathered in one JSON-lines
file (a field ``variant``; the first variant in the file is the reference the others are read against).

    python3 bench/refinement_compare.py bench/results/refinement-calibration-stage1.jsonl
"""
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from refinement_calibration import HIDDEN, summary  # noqa: E402

verdicts = {}
for line in open(sys.argv[1]):
    r = json.loads(line)
    verdicts.setdefault(r.pop("variant"), {})[f"{r['kind']}-{r['k']}"] = r
common = sorted(set.intersection(*(set(v) for v in verdicts.values())))
t = {v: summary([verdicts[v][k] for k in common]) for v in verdicts}
names = list(t)
print(len(common), "datasets in all of", ", ".join(names))
print("| | null claims (rate, 95 % upper) | null single p < 0.05 / 0.01 / 0.0025 | top-1 right | a wrong claim | "
      "inside 68 % | inside 95 % | runs per diagnosis |")
print("|---|---|---|---|---|---|---|---|")
for v, s in t.items():
    print(f"| {v} | {s['null_claims']} of {s['nulls']} ({s['null_claims'] / s['nulls']:.1%}, ≤ {s['null_claims_upper95']:.1%}) | "
          + " / ".join(f"{q:.1%}" for q in s["null_single_p_below"])
          + f" | {s['top1']} of {s['hidden']} | {s['wrong']} | {s['in68']} | {s['in95']} | {s['runs']:.1f} |")
print("")
arrow = " → ".join(names)
print(f"| hidden | top-1 {arrow} | in 68 % {arrow} | in 95 % {arrow} | median ν at the fit {arrow} |\n|---|---|---|---|---|")
for i, (e, x) in enumerate(HIDDEN):
    cs = [t[v]["cases"][i] for v in names]
    print(f"| {e} {x:g} ({cs[0]['n']}) | " + " | ".join(" → ".join(f"{c[q]}" for c in cs) for q in ("top1", "in68", "in95"))
          + " | " + " → ".join(f"{c['median_dof']:.1f}" for c in cs) + " |")
