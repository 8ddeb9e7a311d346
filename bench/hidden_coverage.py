"""How often do the diagnosis's 68 / 95 % intervals hold the hidden strength, and is the hidden effect named first,
on YADE's data made on packings the diagnosing ensemble never uses?

The design, fixed before its first run (2026-12-17): the eight hidden cases of bench/hidden_campaign.py (each
effect at a weak and a strong physical value, fixed 2026-12-15 with their reasons there), each on ``--replicates``
data packings 41, 42, ... (beyond the null bench's pool 1..40, so in no ensemble), with the case's noise; case i,
replicate j is diagnosed against the null bench's ensemble rotation 1 + (i + j) mod 4 (bench/null_calibration.py:
the probe seeds 1-3 and five drawn from its pool), with the default probes and ``--refine`` rounds. Reported per
dataset: top-1 (claimed first), ranked first (the best BIC, claimed or not), claimed, the hidden effect's fit and
intervals; overall: top-1 rate and the coverage of the 68 and
95 % intervals with their binomial 95 % ranges. The same OUT as the null bench shares its runs.

    python3 bench/hidden_coverage.py --preset test --replicates 3 --refine 0 --out /tmp/null-calibration

``--first-seed S`` puts the hidden data on packings S, S + 1, ... (fresh data for a change chosen on 41..64), and
``--nulls K`` adds K null sets (no effect) on the packings after them, noise 2, 3, 4, 5 % in turn, each diagnosed
against rotation 1 + (seed mod 4): their claims are the false-claim count on the same fresh packings.

``--default-ensemble`` diagnoses every dataset as a user's ``extrudem diagnose`` does: the base packings 1, 2, ...
as many as the data's uncertainty asks for (at most 10), no rotation; with ``--refine 2`` (diagnose's default) it
is diagnose at its defaults. Its results are written beside the rotations', never over them.
"""
import argparse
import sys
import time
from pathlib import Path

from scipy import stats

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "py"))
sys.path.insert(0, str(Path(__file__).resolve().parent))
from extrudem.diagnosis import diagnose, synth
from extrudem.model import effects  # noqa: E402
from extrudem.results import write_json  # noqa: E402
from hidden_campaign import HIDDEN  # noqa: E402
from null_calibration import NOISES, PACKINGS, add_probe_seeds, ensembles, probe_tag, size_tag  # noqa: E402

FIRST_DATA_SEED = 41


def ensemble_tag(packings, probe_seeds, default_ensemble=False, refine=0):
    """The part of a result's name that tells its ensemble and refinement."""
    return ("-defaults" if default_ensemble else size_tag(packings)) + probe_tag(probe_seeds) + \
        (f"-refine{refine}" if refine else "")


def summary_path(root, first_seed, packings, probe_seeds=diagnose.PROBE_SEEDS, default_ensemble=False, refine=0):
    return Path(root) / (f"hidden-coverage{'' if first_seed == FIRST_DATA_SEED else f'-from{first_seed}'}"
                         f"{ensemble_tag(packings, probe_seeds, default_ensemble, refine)}.json")


def hidden_datasets(first_seed, replicates):
    """(label, effect, strength, noise, data seed, rotation number) of every hidden dataset of the block from
    ``first_seed``: case i's replicate j on packing first_seed + i × replicates + j, against rotation i + j (mod the
    rotations)."""
    for i, (name, x, noise) in enumerate(HIDDEN):
        for j in range(replicates):
            seed = first_seed + i * replicates + j
            yield f"{name}={x:g}-{seed}", name, x, noise, seed, i + j


def binomial_range(k, n):
    """Clopper-Pearson 95 % range of a rate with k of n."""
    return (0.0 if k == 0 else float(stats.beta.ppf(0.025, k, n - k + 1)),
            1.0 if k == n else float(stats.beta.ppf(0.975, k + 1, n - k)))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--preset", default="test")
    ap.add_argument("--replicates", type=int, default=3)
    ap.add_argument("--pool", type=int, default=40, help="the null bench's pool (its ensembles)")
    ap.add_argument("--first-seed", type=int, default=FIRST_DATA_SEED,
                    help="the first data packing (above the pool: in no ensemble)")
    ap.add_argument("--nulls", type=int, default=0, help="null sets on the packings after the hidden ones")
    ap.add_argument("--refine", type=int, default=0)
    ap.add_argument("--packings", type=int, default=PACKINGS,
                    help="base packings of each ensemble (bench/null_calibration.py)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", required=True)
    ap.add_argument("--default-ensemble", action="store_true",
                    help="diagnose's own ensemble (packings 1, 2, ... as the data ask) instead of the rotations")
    ap.add_argument("--interval-calibration", default="default",
                    help="diagnose's: a calibration file, default (the bundled one of the preset) or none")
    add_probe_seeds(ap)
    a = ap.parse_args()
    if a.first_seed <= a.pool:
        ap.error(f"--first-seed {a.first_seed}: the data packings must lie above the pool 1..{a.pool}")
    root = Path(a.out).resolve()
    tag = ensemble_tag(a.packings, a.probe_seeds, a.default_ensemble, a.refine)
    catalogue = effects.catalogue_via_yade()
    rotations = [(0, None)] if a.default_ensemble else ensembles(a.pool, a.packings, 4, a.probe_seeds)
    cases = [(label, name, x, noise, seed, rotations[r % len(rotations)])
             for label, name, x, noise, seed, r in hidden_datasets(a.first_seed, a.replicates)]
    nulls = [(f"null-{seed}", None, 0.0, NOISES[k % len(NOISES)], seed, rotations[seed % len(rotations)])
             for k, seed in enumerate(range(a.first_seed + len(cases), a.first_seed + len(cases) + a.nulls))]
    t0 = time.time()
    made = synth.synth_many([({n: {catalogue[n].attribute: x}} if n else {}, root / ("hidden" if n else "null") / label,
                              root / "keys" / f"{label}.json", seed, noise) for label, n, x, noise, seed, _ in cases + nulls],
                            0.0, 1, a.preset, work=root / "runs", workers=a.workers)
    t1 = time.time()
    rows = []
    for r, seeds in rotations:
        mine = [(c, m) for c, m in zip(cases, made) if c[5][0] == r]
        found = diagnose.diagnose_many([(m[0], root / f"hidden-diagnosis{tag}" / c[0]) for c, m in mine], a.preset,
                                       seeds=seeds, probe_seeds=a.probe_seeds, refine=a.refine,
                                       runs=root / "runs", workers=a.workers,
                                       reports=False, catalogue=catalogue, progress=None, intervals=a.interval_calibration)
        for ((label, name, x, noise, seed, _), _), d in zip(mine, found):
            fit = next(c for c in d["candidates"] if c["effects"] == [name])
            edge = next(e for e in d["reach"] if e["effect"] == name)["negative" if x < 0 else "positive"]
            rows.append({"case": label, "effect": name, "strength": x, "noise": noise, "data_seed": seed,
                         "rotation": r, "seeds": d["seeds"], "intervals": d["intervals"],
                         "claimed": d["claimed"], "strengths": d["strengths"],
                         "top1": d["claimed"][:1] == [name], "ranked_first": d["candidates"][0]["effects"] == [name],
                         "fit": fit["strengths"][0], "interval68": fit["interval"],
                         "interval95": fit["interval95"], "in68": fit["interval"][0] <= x <= fit["interval"][1],
                         "in95": fit["interval95"][0] <= x <= fit["interval95"][1], "p": fit["p_value"],
                         "chi2_before": d["chi2_before"], "chi2_after": d["chi2_after"], "n": d["observations"],
                         # the weakest strength of this effect the data's design would claim (statistics.reach):
                         # a hidden strength inside it is missed by design
                         "reach": edge, "beyond_reach": edge is not None and abs(x) >= abs(edge)})
    null_rows = []
    for r, seeds in rotations:
        mine = [(c, m) for c, m in zip(nulls, made[len(cases):]) if c[5][0] == r]
        found = diagnose.diagnose_many([(m[0], root / f"null-diagnosis{tag}" / c[0]) for c, m in mine], a.preset,
                                       seeds=seeds, probe_seeds=a.probe_seeds, refine=a.refine,
                                       runs=root / "runs", workers=a.workers,
                                       reports=False, catalogue=catalogue, progress=None, intervals=a.interval_calibration)
        for ((label, _, _, noise, seed, _), _), d in zip(mine, found):
            null_rows.append({"case": label, "noise": noise, "data_seed": seed, "rotation": r, "claimed": d["claimed"],
                              "strengths": d["strengths"], "best_p": min(c["p_value"] for c in d["candidates"]),
                              "chi2_before": d["chi2_before"], "n": d["observations"]})
    t2 = time.time()
    n = len(rows)
    summary = {"preset": a.preset, "replicates": a.replicates, "refine": a.refine,
               "packings": "diagnose's own" if a.default_ensemble else a.packings,
               "probe_seeds": list(a.probe_seeds),
               "synth_s": round(t1 - t0), "diagnose_s": round(t2 - t1), "datasets": n, "rows": rows}
    for key in ("top1", "ranked_first", "in68", "in95") if n else ():  # --replicates 0: null sets only
        k = sum(r[key] for r in rows)
        summary[key] = {"count": k, "rate": k / n, "range95": binomial_range(k, n)}
    summary["nulls"] = null_rows
    summary["null_claims"] = sum(bool(r["claimed"]) for r in null_rows)
    write_json(summary_path(root, a.first_seed, a.packings, a.probe_seeds, a.default_ensemble, a.refine), summary)
    print("| case | claimed | fit (68 % / 95 %) | in 68 / 95 |")
    print("|---|---|---|---|")
    for r in rows:
        print(f"| {r['case']} | {', '.join(f'{e} {s:.3g}' for e, s in zip(r['claimed'], r['strengths'])) or 'none'} | "
              f"{r['fit']:.3g} ({r['interval68'][0]:.3g}-{r['interval68'][1]:.3g} / {r['interval95'][0]:.3g}-"
              f"{r['interval95'][1]:.3g}) | {'y' if r['in68'] else 'n'} / {'y' if r['in95'] else 'n'} |")
    for key in ("top1", "ranked_first", "in68", "in95") if n else ():
        s = summary[key]
        print(f"{key}: {s['count']} of {n} ({s['rate']:.0%}; 95 % range {s['range95'][0]:.0%}-{s['range95'][1]:.0%})")
    beyond = [r for r in rows if r["beyond_reach"]]
    if n:
        print(f"hidden strength beyond its reach: {len(beyond)} of {n}, named first in {sum(r['top1'] for r in beyond)} "
              f"of them; within it: named first in {sum(r['top1'] for r in rows if not r['beyond_reach'])} of "
              f"{n - len(beyond)}")
    for r in null_rows:
        print(f"{r['case']}: {', '.join(r['claimed']) or 'no claim'} (best p {r['best_p']:.3g})")
    if null_rows:
        print(f"null claims: {summary['null_claims']} of {len(null_rows)}")


if __name__ == "__main__":
    main()
