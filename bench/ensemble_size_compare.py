"""Two base-ensemble sizes on the same YADE data (docs/diagnosis.md, "Stage 2 for D1"): the null bench's verdicts
paired on the null datasets both diagnosed, and the hidden coverage's per case.

    python3 bench/ensemble_size_compare.py OUT [--first-seed 301] [--packings 16]

OUT: the folder of bench/null_calibration.py and bench/hidden_coverage.py, run with their default ensemble size
(8) and with the other.
"""
import argparse
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import hidden_coverage  # noqa: E402
import null_calibration  # noqa: E402

SMALL = null_calibration.PACKINGS


def load(path):
    return json.loads(Path(path).read_text())


def claim(row):
    return ", ".join(f"{e} {v:.3g}" for e, v in zip(row["claimed"], row["strengths"])) or "none"


def coverage(row):
    return f"{'y' if row['in68'] else 'n'}/{'y' if row['in95'] else 'n'}"


def fit(row):
    return f"{row['fit']:.3g} ({row['interval95'][0]:.3g}–{row['interval95'][1]:.3g})"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("out", type=Path)
    ap.add_argument("--first-seed", type=int, default=301)
    ap.add_argument("--packings", type=int, default=16)
    a = ap.parse_args()
    big = a.packings
    small = load(null_calibration.summary_path(a.out, SMALL))
    large = load(null_calibration.summary_path(a.out, big))
    pairs = {(r["rotation"], r["data_seed"]): r for r in small["rows"]}
    both = [(pairs[(r["rotation"], r["data_seed"])], r) for r in large["rows"] if (r["rotation"], r["data_seed"]) in pairs]
    print(f"null: {SMALL} packings {sum(bool(r['claimed']) for r in small['rows'])} claims in {len(small['rows'])}; "
          f"on the {len(both)} both diagnosed: {SMALL} {sum(bool(s['claimed']) for s, _ in both)}, "
          f"{big} {sum(bool(r['claimed']) for _, r in both)}")
    for lv in (0.05, 0.01, 0.0025):
        ns = sum(p < lv for s, _ in both for p in s["p"].values())
        nl = sum(p < lv for _, r in both for p in r["p"].values())
        print(f"  single p < {lv}: {SMALL} {ns} / {big} {nl} of {sum(len(r['p']) for _, r in both)}")
    print(f"  smallest p: {SMALL} {min(min(s['p'].values()) for s, _ in both):.3g}, "
          f"{big} {min(min(r['p'].values()) for _, r in both):.3g}")
    hs = load(hidden_coverage.summary_path(a.out, a.first_seed, SMALL))
    hl = load(hidden_coverage.summary_path(a.out, a.first_seed, big))
    rows_small = {r["case"]: r for r in hs["rows"]}
    arrow = f"{SMALL} → {big}"
    print(f"\n| case | claimed {arrow} | fit {arrow} (95 %) | p {arrow} | in 68 / 95 {arrow} |")
    print("|---|---|---|---|---|")
    for r in hl["rows"]:
        s = rows_small[r["case"]]
        print(f"| {r['case']} | {claim(s)} → {claim(r)} | {fit(s)} → {fit(r)} | {s['p']:.2g} → {r['p']:.2g} | "
              f"{coverage(s)} → {coverage(r)} |")
    for key in ("top1", "ranked_first", "in68", "in95"):
        print(f"{key}: {SMALL} {hs[key]['count']} → {big} {hl[key]['count']} of {hl['datasets']}")
    print(f"time: synth {hl['synth_s']} s, diagnoses {SMALL} {hs['diagnose_s']} s, {big} {hl['diagnose_s']} s")


if __name__ == "__main__":
    main()
