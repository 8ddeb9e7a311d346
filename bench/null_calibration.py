"""Does the diagnosis invent effects on YADE's own packing scatter? Its false-claim rate and the calibration of
its p-values, measured on null data (the base model, no effect, plus noise) made on packings that the
diagnosing ensemble never uses.

The closed-form bench (bench/diagnosis_calibration.py) knows the specimen's scatter by construction; this one
takes it from YADE: a pool of base runs at packing seeds 1..K at one preset. The design, fixed before its first
run (2026-12-17):

* every pool seed above the probe seeds (1, 2, 3) is a null dataset, its noise 2, 3, 4, 5 % in turn
  (``extrudem synth`` with no effect; its noise draw seeded by its packing seed, as synth does);
* rotation r = 1..R draws its base ensemble: the probe seeds and P − 3 seeds drawn from the rest of the pool
  (numpy's generator seeded with r); every null dataset outside that ensemble is diagnosed against it with the
  default probes and refinement (``diagnose_many`` with ``seeds`` fixed at the ensemble): a dataset is never
  diagnosed by an ensemble holding its own packing, and one specimen meets several ensembles;
* reported: claims / diagnoses (and over distinct data packings), the Clopper-Pearson 95 % upper bound, and the
  share of single-candidate p-values below 0.05, 0.01 and 0.0025 (a calibrated likelihood-ratio test gives at
  most those shares; an effect bounded at 0 gives about half: its statistic is 0 half the time);
* a change of the statistics is chosen on the odd data seeds only and judged on the even ones.

    python3 bench/null_calibration.py --preset test --pool 40 --rotations 4 --out /tmp/null-calibration

A rerun resumes: the runs are kept under OUT/runs and the diagnoses are cheap once the runs exist.
"""
import argparse
import sys
import time
from pathlib import Path

import numpy as np
from scipy import stats

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "py"))
from extrudem.diagnosis import diagnose, synth
from extrudem.model import effects  # noqa: E402
from extrudem.results import write_json  # noqa: E402

NOISES = (0.02, 0.03, 0.04, 0.05)
LEVELS = (0.05, 0.01, 0.0025)


NESTED = 8   # an ensemble larger than this holds rotation r's ensemble of 8, so the two compare dataset by dataset
PACKINGS = 8  # the base ensemble's size by default; another size's results are written beside its, never over them


def size_tag(packings):
    """The part of a result's name that tells an ensemble size other than PACKINGS."""
    return "" if packings == PACKINGS else f"-P{packings}"


def probe_tag(probe_seeds):
    """The part of a result's name that tells probe packings other than the diagnosis's default ones."""
    return "" if tuple(probe_seeds) == tuple(diagnose.PROBE_SEEDS) else "-probes" + "-".join(map(str, probe_seeds))


def add_probe_seeds(ap):
    """--probe-seeds: the packings every probe runs on (default: the diagnosis's); another draw of them tells a
    property of the method from one of its probe packings."""
    ap.add_argument("--probe-seeds", type=int, nargs="+", default=list(diagnose.PROBE_SEEDS),
                    help=f"the probe packings (default {' '.join(map(str, diagnose.PROBE_SEEDS))})")


def summary_path(root, packings):
    return Path(root) / f"null-calibration{size_tag(packings)}.json"


def ensembles(pool, packings, rotations, probe_seeds):
    """[(r, ensemble seeds)]: the probe seeds plus packings − len(probe_seeds) drawn from the rest of the pool (none
    when the probe seeds are as many: then every rotation's ensemble is the same).

    Above NESTED packings, rotation r's ensemble is its ensemble of NESTED (the draw of 2026-12-17, unchanged) plus
    packings − NESTED more drawn from what is left (generator seeded with (r, packings))."""
    rest = [s for s in range(1, pool + 1) if s not in probe_seeds]
    out = []
    for r in range(1, rotations + 1):
        first = min(packings, NESTED)
        drawn = [int(s) for s in np.random.default_rng(r).choice(rest, max(first - len(probe_seeds), 0), replace=False)]
        if packings > NESTED:
            left = [s for s in rest if s not in drawn]
            if packings - first > len(left):
                raise ValueError(f"--packings {packings}: the pool 1..{pool} holds only {first + len(left)} packings")
            drawn += [int(s) for s in np.random.default_rng((r, packings)).choice(left, packings - first, replace=False)]
        out.append((r, sorted(probe_seeds) + sorted(drawn)))
    return out


def upper95(k, n):
    """Clopper-Pearson upper 95 % bound of a rate with k events in n trials (one-sided)."""
    return 1.0 if k >= n else float(stats.beta.ppf(0.95, k + 1, n - k))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--preset", default="test")
    ap.add_argument("--pool", type=int, default=40, help="packing seeds 1..POOL")
    ap.add_argument("--packings", type=int, default=PACKINGS, help="base packings of each ensemble")
    ap.add_argument("--rotations", type=int, default=4)
    ap.add_argument("--refine", type=int, default=2)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    root = Path(a.out).resolve()
    tag = size_tag(a.packings)
    probe_seeds = diagnose.PROBE_SEEDS
    catalogue = effects.catalogue_via_yade()
    nulls = [(s, NOISES[i % len(NOISES)]) for i, s in enumerate(s for s in range(1, a.pool + 1) if s not in probe_seeds)]
    t0 = time.time()
    made = dict(zip([s for s, _ in nulls], synth.synth_many(
        [({}, root / "data" / f"null-{s}", root / "keys" / f"null-{s}.json", s, noise) for s, noise in nulls],
        0.0, 1, a.preset, work=root / "runs", workers=a.workers)))
    t1 = time.time()
    rows = []
    for r, seeds in ensembles(a.pool, a.packings, a.rotations, probe_seeds):
        todo = [(s, noise) for s, noise in nulls if s not in seeds]
        found = diagnose.diagnose_many([(made[s][0], root / f"diagnosis{tag}" / f"r{r}" / f"null-{s}") for s, _ in todo],
                                       a.preset, seeds=seeds, probe_seeds=probe_seeds, refine=a.refine,
                                       runs=root / "runs", workers=a.workers, reports=False, catalogue=catalogue,
                                       progress=None)
        for (s, noise), d in zip(todo, found):
            rows.append({"rotation": r, "ensemble": seeds, "data_seed": s, "noise": noise, "claimed": d["claimed"],
                         "strengths": d["strengths"], "best": d["candidates"][0]["effects"][0],
                         "p": {c["effects"][0]: c["p_value"] for c in d["candidates"]},
                         "chi2_before": d["chi2_before"], "n": d["observations"], "verdict": d["verdict"]})
        print(f"rotation {r} (ensemble {seeds}): {sum(bool(x['claimed']) for x in rows if x['rotation'] == r)} "
              f"claims in {len(todo)} null sets", flush=True)
    t2 = time.time()

    def tally(part):
        claims = [x for x in part if x["claimed"]]
        ps = np.array([p for x in part for p in x["p"].values()])
        return {"diagnoses": len(part), "claims": len(claims), "claim_rate_upper95": upper95(len(claims), len(part)),
                "data_packings": len({x["data_seed"] for x in part}),
                "data_packings_claimed": len({x["data_seed"] for x in claims}),
                "p_values": len(ps), "p_below": {str(lv): float(np.mean(ps < lv)) for lv in LEVELS},
                "claimed_effects": sorted({e for x in claims for e in x["claimed"]}),
                "chi2_before_over_n": float(np.mean([x["chi2_before"] / x["n"] for x in part]))}
    summary = {"preset": a.preset, "pool": a.pool, "packings": a.packings, "rotations": a.rotations,
               "refine": a.refine, "synth_s": round(t1 - t0), "diagnose_s": round(t2 - t1), "all": tally(rows),
               "odd_data_seeds": tally([x for x in rows if x["data_seed"] % 2]),
               "even_data_seeds": tally([x for x in rows if not x["data_seed"] % 2]), "rows": rows}
    write_json(summary_path(root, a.packings), summary)
    for part in ("all", "odd_data_seeds", "even_data_seeds"):
        t = summary[part]
        print(f"{part}: {t['claims']} claims in {t['diagnoses']} diagnoses ({t['data_packings_claimed']} of "
              f"{t['data_packings']} data packings; 95 % upper bound {t['claim_rate_upper95']:.1%}); single p below "
              + ", ".join(f"{lv}: {v:.1%}" for lv, v in t["p_below"].items())
              + f"; mean chi2/N before {t['chi2_before_over_n']:.2f}")


if __name__ == "__main__":
    main()
