"""How many readings of the hidden datasets sit at their observable's range's end (an instrument's reading of a value
outside it, extrudem.diagnosis.synth), and how many of the model's own values at the data packings (the answer keys'
noise-free values) lie outside the range: per case, for change K's rule (docs/diagnosis.md).

    python3 bench/readings_at_range_end.py --out OUT [--first-seed 301 --first-seed 325 --first-seed 349]

OUT: the folder of bench/hidden_coverage.py (its hidden/ datasets and keys/).
"""
import argparse
import json
import sys
from collections import defaultdict
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "py"))
sys.path.insert(0, str(Path(__file__).resolve().parent))
from extrudem.evidence import data
from extrudem import experiments  # noqa: E402
from hidden_coverage import hidden_datasets  # noqa: E402


def at_end(experiment, value):
    o = experiments.OBSERVABLES[experiment]
    return not o.flag and (value == o.low or value == o.high)


def outside(experiment, value):
    o = experiments.OBSERVABLES[experiment]
    return not o.flag and not o.low <= value <= o.high


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", required=True)
    ap.add_argument("--first-seed", type=int, action="append", default=None)
    ap.add_argument("--replicates", type=int, default=3)
    a = ap.parse_args()
    root = Path(a.out)
    by_case = defaultdict(lambda: [0, 0, 0, 0])   # datasets, with a reading at the end, readings at the end, outside
    where = defaultdict(int)
    for first in a.first_seed or [301, 325, 349]:
        for label, name, x, *_ in hidden_datasets(first, a.replicates):
            obs = data.load_observations(root / "hidden" / label / "observations.csv")
            key = json.loads((root / "keys" / f"{label}.json").read_text())
            ends = [o for o in obs if at_end(o.experiment, o.value)]
            c = by_case[f"{name}={x:g}"]
            c[0] += 1
            c[1] += bool(ends)
            c[2] += len(ends)
            c[3] += sum(outside(k["experiment"], k["value_SI"]) for k in key["noise_free"])
            for o in ends:
                where[f"{o.experiment} {o.mix} t={o.time:g} s"] += 1
    print("| case | datasets | with a reading at its range's end | readings at the end | model values outside |")
    print("|---|---|---|---|---|")
    for case, (n, w, r, m) in by_case.items():
        print(f"| {case} | {n} | {w} | {r} | {m} |")
    total = [sum(c[k] for c in by_case.values()) for k in range(4)]
    print(f"| all | {total[0]} | {total[1]} | {total[2]} | {total[3]} |")
    print("readings at the end, by observation:", dict(sorted(where.items())))


if __name__ == "__main__":
    main()
