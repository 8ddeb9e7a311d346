"""Two variants of the diagnosis on the same YADE data (docs/diagnosis.md: "Stage 2 for D1", "Design (b)"): the null
bench's verdicts paired on the null datasets both diagnosed, and the hidden coverage's per case.

    python3 bench/paired_compare.py BEFORE [AFTER] [--first-seed 301] [--packings 8] [--after-packings 16]

BEFORE, AFTER: folders of bench/null_calibration.py and bench/hidden_coverage.py (AFTER defaults to BEFORE: two
ensemble sizes in one folder, as stage 2 for D1 ran them; two folders: two designs or two codes, one size each).
"""
import argparse
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import hidden_coverage  # noqa: E402
import null_calibration  # noqa: E402


def load(path):
    return json.loads(Path(path).read_text())


def claim(row):
    return ", ".join(f"{e} {v:.3g}" for e, v in zip(row["claimed"], row["strengths"])) or "none"


def coverage(row):
    return f"{'y' if row['in68'] else 'n'}/{'y' if row['in95'] else 'n'}"


def fit(row):
    return f"{row['fit']:.3g} ({row['interval95'][0]:.3g}–{row['interval95'][1]:.3g})"


def compare_nulls(before, after, names):
    first, second = names
    pairs = {(r["rotation"], r["data_seed"]): r for r in before["rows"]}
    both = [(pairs[(r["rotation"], r["data_seed"])], r) for r in after["rows"] if (r["rotation"], r["data_seed"]) in pairs]
    print(f"null: {first} {sum(bool(r['claimed']) for r in before['rows'])} claims in {len(before['rows'])}, "
          f"{second} {sum(bool(r['claimed']) for r in after['rows'])} in {len(after['rows'])}; on the {len(both)} both "
          f"diagnosed: {first} {sum(bool(s['claimed']) for s, _ in both)}, {second} {sum(bool(r['claimed']) for _, r in both)}")
    for lv in null_calibration.LEVELS:
        ns = sum(p < lv for s, _ in both for p in s["p"].values())
        nl = sum(p < lv for _, r in both for p in r["p"].values())
        print(f"  single p < {lv}: {first} {ns} / {second} {nl} of {sum(len(r['p']) for _, r in both)}")
    print(f"  smallest p: {first} {min(min(s['p'].values()) for s, _ in both):.3g}, "
          f"{second} {min(min(r['p'].values()) for _, r in both):.3g}")


def compare_hidden(hs, hl, names):
    rows_before = {r["case"]: r for r in hs["rows"]}
    arrow = " → ".join(names)
    print(f"\n| case | claimed {arrow} | fit {arrow} (95 %) | p {arrow} | in 68 / 95 {arrow} |")
    print("|---|---|---|---|---|")
    for r in hl["rows"]:
        s = rows_before[r["case"]]
        print(f"| {r['case']} | {claim(s)} → {claim(r)} | {fit(s)} → {fit(r)} | {s['p']:.2g} → {r['p']:.2g} | "
              f"{coverage(s)} → {coverage(r)} |")
    for key in ("top1", "ranked_first", "in68", "in95"):
        print(f"{key}: {names[0]} {hs[key]['count']} → {names[1]} {hl[key]['count']} of {hl['datasets']}")
    print(f"time: synth {hs['synth_s']} / {hl['synth_s']} s, diagnoses {hs['diagnose_s']} / {hl['diagnose_s']} s")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("before", type=Path)
    ap.add_argument("after", type=Path, nargs="?")
    ap.add_argument("--first-seed", type=int, default=301)
    ap.add_argument("--packings", type=int, default=null_calibration.PACKINGS, help="BEFORE's ensemble size")
    ap.add_argument("--after-packings", type=int, help="AFTER's (default: 16 in one folder, --packings in two)")
    a = ap.parse_args()
    after = a.after or a.before
    after_packings = a.after_packings or (a.packings if a.after else 16)
    names = ((f"{a.packings} packings", f"{after_packings} packings") if after == a.before
             else (a.before.name, after.name))
    compare_nulls(load(null_calibration.summary_path(a.before, a.packings)),
                  load(null_calibration.summary_path(after, after_packings)), names)
    compare_hidden(load(hidden_coverage.summary_path(a.before, a.first_seed, a.packings)),
                   load(hidden_coverage.summary_path(after, a.first_seed, after_packings)), names)


if __name__ == "__main__":
    main()
