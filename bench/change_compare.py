"""A change of the diagnosis against main on the same YADE data: bench/hidden_coverage.py's results of two OUT folders
(the same hidden datasets and runs, diagnosed by main's code and by the change's), side by side by case and in all,
with the null sets' claims.

    python3 bench/change_compare.py --main OUT_MAIN --change OUT_CHANGE [--first-seed 301 --first-seed 325 ...]

``--change-default-ensemble --change-refine 2`` reads the change's side from hidden_coverage's
``--default-ensemble --refine 2`` results (diagnose at its defaults), which may lie in the same OUT as main's.

Used for change K's rule (docs/diagnosis.md); the rule's readings are stated there, not decided here.
"""
import argparse
import json
import sys
from collections import defaultdict
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "py"))
sys.path.insert(0, str(Path(__file__).resolve().parent))
from extrudem.diagnosis.diagnose import PROBE_SEEDS  # noqa: E402
from hidden_coverage import binomial_range, summary_path  # noqa: E402
from null_calibration import PACKINGS  # noqa: E402

KEYS = ("top1", "ranked_first", "in68", "in95", "wrong")


def with_wrong(rows):
    """Each row with ``wrong``: a claim that does not name the hidden effect."""
    return [dict(r, wrong=bool(r["claimed"]) and r["effect"] not in r["claimed"]) for r in rows]


def load(out, firsts, packings, probes, default_ensemble=False, refine=0):
    summaries = [json.loads(summary_path(Path(out), f, packings, probes, default_ensemble, refine).read_text())
                 for f in firsts]
    return with_wrong([r for s in summaries for r in s["rows"]]), [r for s in summaries for r in s.get("nulls", [])]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--main", required=True)
    ap.add_argument("--change", required=True)
    ap.add_argument("--first-seed", type=int, action="append")
    ap.add_argument("--packings", type=int, default=PACKINGS)
    ap.add_argument("--probe-seeds", type=int, nargs="+", default=list(PROBE_SEEDS))
    ap.add_argument("--change-default-ensemble", action="store_true", help="the change's side: diagnose's own ensemble")
    ap.add_argument("--change-refine", type=int, default=0, help="the change's side: its refinement rounds")
    a = ap.parse_args()
    firsts = a.first_seed or [301, 325, 349]
    rows_m, nulls_m = load(a.main, firsts, a.packings, a.probe_seeds)
    rows_c, nulls_c = load(a.change, firsts, a.packings, a.probe_seeds, a.change_default_ensemble, a.change_refine)
    if sorted(r["case"] for r in rows_m) != sorted(r["case"] for r in rows_c):
        sys.exit("the two folders hold different datasets")
    order = {r["case"]: i for i, r in enumerate(rows_m)}  # the sides may list them in other orders (rotations)
    rows_c = sorted(rows_c, key=lambda r: order[r["case"]])
    nulls_c = sorted(nulls_c, key=lambda r: [m["case"] for m in nulls_m].index(r["case"]))
    cases = defaultdict(lambda: {k: [0, 0] for k in KEYS})
    datasets = defaultdict(int)
    for m, c in zip(rows_m, rows_c):
        case = f"{m['effect']}={m['strength']:g}"
        row = cases[case]
        datasets[case] += 1
        for k in KEYS:
            row[k][0] += bool(m[k])
            row[k][1] += bool(c[k])
    print("| case | datasets | named first main → change | ranked first | in 68 % | in 95 % | wrong claims |")
    print("|---|---|---|---|---|---|---|")
    for case, row in cases.items():
        print(f"| {case} | {datasets[case]} | " + " | ".join(f"{row[k][0]} → {row[k][1]}" for k in KEYS) + " |")
    n = len(rows_m)
    totals = {k: [sum(bool(r[k]) for r in rows) for rows in (rows_m, rows_c)] for k in KEYS}
    print(f"| all | {n} | " + " | ".join(f"{t[0]} → {t[1]}" for t in totals.values()) + " |")
    for k, (tm, tc) in totals.items():
        lo, hi = binomial_range(tc, n)
        print(f"{k}: main {tm} of {n}, change {tc} of {n} (95 % range {lo:.0%}-{hi:.0%})")
    claims = [sum(bool(r["claimed"]) for r in nulls) for nulls in (nulls_m, nulls_c)]
    print(f"null sets: {len(nulls_m)}; claims main {claims[0]}, change {claims[1]}")
    for m, c in zip(nulls_m, nulls_c):
        print(f"  {m['case']}: main {', '.join(m['claimed']) or 'no claim'} (best p {m['best_p']:.3g}); "
              f"change {', '.join(c['claimed']) or 'no claim'} (best p {c['best_p']:.3g})")


if __name__ == "__main__":
    main()
