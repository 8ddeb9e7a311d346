"""Calibrate the diagnosis's 68 / 95 % intervals on hidden datasets of known strength (extrudem.diagnosis.coverage), and
measure what the calibration gives on other datasets.

The hidden datasets of bench/hidden_coverage.py under OUT (its blocks of eight cases × ``--replicates``, each
diagnosed against its rotation's ensemble, no refinement, the runs that exist): each dataset's scores (the least
factors on the deviance rise whose intervals hold its hidden strength) for the hidden effect's fit. The blocks of
``--calibrate`` make the calibration (written to ``--write``, the format diagnose reads); on the blocks of
``--judge``, reported: the uncalibrated and the calibrated coverage, overall and per case, and a leave-one-case-out
transfer (each case's judgement datasets with factors from the calibration set's other cases).

    python3 bench/interval_calibration.py --out OUT --calibrate 301 325 349 --judge 397 429 461 --write FILE
"""
import collections
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "py"))
sys.path.insert(0, str(Path(__file__).resolve().parent))
from extrudem.diagnosis import coverage, diagnose, statistics  # noqa: E402
from extrudem.results import write_atomic, write_json  # noqa: E402
from hidden_coverage import binomial_range, hidden_datasets  # noqa: E402
from interpolation_check import Signatures, arguments  # noqa: E402


def scored(bench, first, replicates):
    """[(case name, strength, label, s68, s95, design)] of one block."""
    out = []
    for label, name, x, _, _, rotation in hidden_datasets(first, replicates):
        c = bench.diagnosed(label, rotation, "calibration")
        s68, s95 = statistics.coverage_scores(c.likelihood, c.responses[name], x)
        out.append((f"{name}={x:g}", x, label, s68, s95, sorted(diagnose.design_key(o) for o in c.used)))
        print(f"{label}: scores {s68:.3g} (68 %), {s95:.3g} (95 %)", flush=True)
    return out


def count(rows, q68, q95):
    """(held at 68 %, held at 95 %) of the rows' truths by intervals with these factors (IntervalCalibration.held)."""
    held = coverage.IntervalCalibration(q68, q95).held([r[3] for r in rows], [r[4] for r in rows])
    return held["held68"], held["held95"]


def main():
    ap = arguments(__doc__.split("\n\n")[0])
    ap.add_argument("--replicates", type=int, default=3)
    ap.add_argument("--calibrate", type=int, nargs="+", required=True, help="first seeds of the calibration blocks")
    ap.add_argument("--judge", type=int, nargs="*", default=[], help="first seeds of the judgement blocks")
    ap.add_argument("--write", help="the calibration file to write")
    a = ap.parse_args()
    bench = Signatures(a, progress=None)
    cal = [r for first in a.calibrate for r in scored(bench, first, a.replicates)]
    designs = {tuple(r[5]) for r in cal}
    if len(designs) != 1:
        ap.error(f"the calibration datasets are of {len(designs)} designs; one calibration needs one")
    source = (f"bench/interval_calibration.py: bench/hidden_coverage.py's eight cases × {a.replicates} on the "
              f"packings from {', '.join(map(str, a.calibrate))}, {a.packings} base packings, probes on "
              f"{', '.join(map(str, a.probe_seeds))}, no refinement")
    calibration = coverage.IntervalCalibration.from_scores([r[3] for r in cal], [r[4] for r in cal], a.preset,
                                                           list(designs.pop()), source,
                                                           {"refine": 0, "packings": a.packings,
                                                            "probe_seeds": list(a.probe_seeds)})
    print(f"calibration on {len(cal)}: q68 {calibration.q68:.3g}, q95 {calibration.q95:.3g}; uncalibrated coverage "
          f"there {count(cal, 1, 1)}")
    if a.write:
        write_atomic(Path(a.write), calibration.to_json())
    report = {"calibration": {"blocks": a.calibrate, "datasets": len(cal), "q68": calibration.q68,
                              "q95": calibration.q95, "rows": [r[:5] for r in cal]}}
    judge = [r for first in a.judge for r in scored(bench, first, a.replicates)]
    if judge:
        n = len(judge)
        by_case = collections.defaultdict(list)
        for r in judge:
            by_case[r[0]].append(r)
        loo = {}
        for case, rows in by_case.items():
            rest = [r for r in cal if r[0] != case]
            q68 = coverage.conformal_factor([r[3] for r in rest], coverage.LEVELS[0])
            q95 = coverage.conformal_factor([r[4] for r in rest], coverage.LEVELS[1])
            loo[case] = (q68, q95, *count(rows, q68, q95))
        plain, calibrated = count(judge, 1, 1), count(judge, calibration.q68, calibration.q95)
        held_out = (sum(v[2] for v in loo.values()), sum(v[3] for v in loo.values()))
        report["judgement"] = {"blocks": a.judge, "datasets": n, "rows": [r[:5] for r in judge],
                               "uncalibrated": plain, "calibrated": calibrated, "leave_one_case_out": held_out,
                               "per_case": {k: {"datasets": len(v), "uncalibrated": count(v, 1, 1),
                                                "calibrated": count(v, calibration.q68, calibration.q95),
                                                "leave_one_case_out": loo[k]} for k, v in by_case.items()}}
        print("| case | datasets | in 68 / 95 % uncalibrated | calibrated | leave-one-case-out (its q68, q95) |")
        print("|---|---|---|---|---|")
        for k, v in report["judgement"]["per_case"].items():
            q68, q95, k68, k95 = v["leave_one_case_out"]
            print(f"| {k} | {v['datasets']} | {v['uncalibrated'][0]} / {v['uncalibrated'][1]} | "
                  f"{v['calibrated'][0]} / {v['calibrated'][1]} | {k68} / {k95} ({q68:.3g}, {q95:.3g}) |")
        for key, (k68, k95) in (("uncalibrated", plain), ("calibrated", calibrated), ("leave one case out", held_out)):
            r68, r95 = binomial_range(k68, n), binomial_range(k95, n)
            print(f"| all, {key} | {n} | 68 %: {k68} ({r68[0]:.0%}-{r68[1]:.0%}); 95 %: {k95} "
                  f"({r95[0]:.0%}-{r95[1]:.0%}) |")
    write_json(Path(a.out) / f"interval-calibration-{'-'.join(map(str, a.calibrate))}.json", report)


if __name__ == "__main__":
    main()
