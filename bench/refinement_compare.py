"""Change C's stage 1 (docs/diagnosis.md): before against C on the datasets both diagnosed, from the verdicts of
bench/refinement_calibration.py gathered in one JSON-lines file (a field ``variant``: before or C).

    python3 bench/refinement_compare.py bench/results/refinement-calibration-stage1.jsonl
"""
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from refinement_calibration import HIDDEN, summary  # noqa: E402

verdicts = {"before": {}, "C": {}}
for line in open(sys.argv[1]):
    r = json.loads(line)
    verdicts[r.pop("variant")][f"{r['kind']}-{r['k']}"] = r
common = sorted(set(verdicts["before"]) & set(verdicts["C"]))
t = {v: summary([verdicts[v][k] for k in common]) for v in verdicts}
print(len(common), "datasets in both")
print("| | null claims (rate, 95 % upper) | null single p < 0.05 / 0.01 / 0.0025 | top-1 right | a wrong claim | "
      "inside 68 % | inside 95 % | runs per diagnosis |")
print("|---|---|---|---|---|---|---|---|")
for v, s in t.items():
    print(f"| {v} | {s['null_claims']} of {s['nulls']} ({s['null_claims'] / s['nulls']:.1%}, ≤ {s['null_claims_upper95']:.1%}) | "
          + " / ".join(f"{q:.1%}" for q in s["null_single_p_below"])
          + f" | {s['top1']} of {s['hidden']} | {s['wrong']} | {s['in68']} | {s['in95']} | {s['runs']:.1f} |")
print("")
print("| hidden | top-1 before → C | in 68 % before → C | in 95 % before → C | median ν at the fit before → C |\n"
      "|---|---|---|---|---|")
for (e, x), b, a in zip(HIDDEN, t["before"]["cases"], t["C"]["cases"]):
    print(f"| {e} {x:g} ({b['n']}) | {b['top1']} → {a['top1']} | {b['in68']} → {a['in68']} | {b['in95']} → {a['in95']} | "
          f"{b['median_dof']:.1f} → {a['median_dof']:.1f} |")
