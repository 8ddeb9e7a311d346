"""Is a coverage or a shift the method's or its probe packings'? bench/hidden_coverage.py's and
bench/residual_along_signature.py's results for several draws of the probe packings, side by side and pooled.

    python3 bench/probe_draws.py --out /tmp/null-calibration --draw 1 2 3 --draw 4 5 6 --draw 7 8 9 \
        [--first-seed 301 --first-seed 325 --first-seed 349]

OUT holds the benches' results (their names tell the draw: null_calibration.probe_tag). Per draw: the hidden effect
named first and ranked first, the 68 / 95 % intervals holding it, and the mean z along the signature; pooled: the
same counts with their binomial 95 % ranges (a range that treats the diagnoses as independent: datasets that share a
draw are not). The rule this answers: docs/diagnosis.md, "Other probe packings".
"""
import argparse
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from hidden_coverage import binomial_range, summary_path  # noqa: E402
from null_calibration import PACKINGS, probe_tag  # noqa: E402

KEYS = ("top1", "ranked_first", "in68", "in95")
# the residual bench's figures and how each is printed (a mean with its sign)
ZKEYS = (("mean_z", "+.2f"), ("var_z", ".2f"), ("mean_z_tangent", "+.2f"), ("mean_z2_tangent", ".2f"),
         ("inside_1_tangent", ".0%"))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", required=True)
    ap.add_argument("--draw", type=int, nargs="+", action="append", required=True, help="one draw's probe packings")
    ap.add_argument("--first-seed", type=int, action="append", help="the hidden data's blocks (default 301 325 349)")
    ap.add_argument("--packings", type=int, default=PACKINGS)
    a = ap.parse_args()
    firsts = a.first_seed or [301, 325, 349]
    root = Path(a.out)
    pooled = {k: 0 for k in KEYS}
    n_all, by_case, table = 0, {}, []
    for draw in a.draw:
        rows = [r for f in firsts for r in json.loads(summary_path(root, f, a.packings, draw).read_text())["rows"]]
        found = root / f"residual-along-signature-{'-'.join(map(str, firsts))}{probe_tag(draw)}.json"
        residual = json.loads(found.read_text()) if found.is_file() else {}
        counts = {k: sum(r[k] for r in rows) for k in KEYS}
        for k in KEYS:
            pooled[k] += counts[k]
        n_all += len(rows)
        for r in rows:
            by_case.setdefault(f"{r['effect']} {r['strength']:g}", []).append(r["in68"])
        table.append((draw, len(rows), counts, [residual.get(k) for k, _ in ZKEYS]))
    print("| probe packings | datasets | named first | ranked first | in 68 % | in 95 % | mean z | mean z² "
          "| along the slope: mean z | mean z² | abs(z) <= 1 |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for draw, n, c, z in table:
        print(f"| {', '.join(map(str, draw))} | {n} | " + " | ".join(str(c[k]) for k in KEYS) + " | "
              + " | ".join("—" if v is None else format(v, f) for (_, f), v in zip(ZKEYS, z)) + " |")
    ranges = {k: binomial_range(pooled[k], n_all) for k in KEYS}
    print(f"| pooled | {n_all} | " + " | ".join(f"{pooled[k]} ({100 * ranges[k][0]:.0f}-{100 * ranges[k][1]:.0f} %)"
                                          for k in KEYS) + " | | | | | |")
    print("in 68 % by case, over the draws: " + "; ".join(f"{c} {sum(v)}/{len(v)}" for c, v in sorted(by_case.items())))


if __name__ == "__main__":
    main()
