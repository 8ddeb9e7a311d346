"""Two base-ensemble sizes on the same YADE data (docs/diagnosis.md, "Stage 2 for D1"): the null bench's verdicts
paired on the null datasets both diagnosed, and the hidden coverage's per case.

    python3 bench/ensemble_size_compare.py OUT [--first-seed 301] [--packings 16]

OUT: the folder of bench/null_calibration.py and bench/hidden_coverage.py, run with --packings 8 and with the other.
"""
import argparse
import json
from pathlib import Path


def load(path):
    return json.loads(Path(path).read_text())


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("out", type=Path)
    ap.add_argument("--first-seed", type=int, default=301)
    ap.add_argument("--packings", type=int, default=16)
    a = ap.parse_args()
    tag = f"-P{a.packings}"
    small, large = load(a.out / "null-calibration.json"), load(a.out / f"null-calibration{tag}.json")
    pairs = {(r["rotation"], r["data_seed"]): r for r in small["rows"]}
    both = [(pairs[(r["rotation"], r["data_seed"])], r) for r in large["rows"] if (r["rotation"], r["data_seed"]) in pairs]
    print(f"null: 8 packings {sum(bool(r['claimed']) for r in small['rows'])} claims in {len(small['rows'])}; "
          f"on the {len(both)} both diagnosed: 8 {sum(bool(s['claimed']) for s, _ in both)}, "
          f"{a.packings} {sum(bool(l['claimed']) for _, l in both)}")
    for lv in (0.05, 0.01, 0.0025):
        n8 = sum(p < lv for s, _ in both for p in s["p"].values())
        nl = sum(p < lv for _, r in both for p in r["p"].values())
        print(f"  single p < {lv}: 8 {n8} / {a.packings} {nl} of {sum(len(r['p']) for _, r in both)}")
    print(f"  smallest p: 8 {min(min(s['p'].values()) for s, _ in both):.3g}, "
          f"{a.packings} {min(min(r['p'].values()) for _, r in both):.3g}")
    suffix = "" if a.first_seed == 41 else f"-from{a.first_seed}"
    h8, hl = load(a.out / f"hidden-coverage{suffix}.json"), load(a.out / f"hidden-coverage{suffix}{tag}.json")
    rows8 = {r["case"]: r for r in h8["rows"]}
    print(f"\n| case | claimed 8 → {a.packings} | fit 8 → {a.packings} (95 %) | p 8 → {a.packings} | in 68 / 95 8 → {a.packings} |")
    print("|---|---|---|---|---|")
    for r in hl["rows"]:
        s = rows8[r["case"]]

        def claim(x):
            return ", ".join(f"{e} {v:.3g}" for e, v in zip(x["claimed"], x["strengths"])) or "none"

        def yn(x):
            return f"{'y' if x['in68'] else 'n'}/{'y' if x['in95'] else 'n'}"
        print(f"| {r['case']} | {claim(s)} → {claim(r)} | {s['fit']:.3g} ({s['interval95'][0]:.3g}–{s['interval95'][1]:.3g}) → "
              f"{r['fit']:.3g} ({r['interval95'][0]:.3g}–{r['interval95'][1]:.3g}) | {s['p']:.2g} → {r['p']:.2g} | {yn(s)} → {yn(r)} |")
    for key in ("top1", "ranked_first", "in68", "in95"):
        print(f"{key}: 8 {h8[key]['count']} → {a.packings} {hl[key]['count']} of {hl['datasets']}")
    print(f"time: synth {hl['synth_s']} s, diagnoses 8 {h8['diagnose_s']} s, {a.packings} {hl['diagnose_s']} s")


if __name__ == "__main__":
    main()
