"""Is the diagnosis's refinement calibrated? Stage 1 of change C (docs/diagnosis.md): ``diagnose.diagnose_many``
itself, its probes and refinement rounds included, run on a closed-form random specimen (no YADE), its false-claim
rate on null data and, on hidden effects, how often the right effect is claimed first and how often the 68 / 95 %
intervals hold the hidden strength.

The world, fixed before its first run (2026-12-21): the specimen of bench/diagnosis_calibration.py — 16
observations in three runs (a slump test's four heights and four spreads, two extrusions of three piston forces and
an extruded mass), a packing moving each run by a common relative shift (8 %) and each observation by its own
(4 %) — plus what YADE's packings show and that bench lacks: each packing scales each run's response to an effect
by its own 1 + 0.3 z. Effects a, b (range 0-5) and c (-3 to 3), default 1, each a tanh response along its own
pattern; 8 base packings, the first 3 the probe packings; the diagnosis's default probes and refinement; 3 % noise;
every dataset with its own ensemble and a data packing no ensemble uses. Hidden: a 0.3, a 1.5, b 0.4, b 2.5,
c -1.2, c 0.6 in turn.

    python3 bench/refinement_calibration.py --datasets 300 --out /tmp/refinement

A rerun resumes: each dataset's verdict is kept under OUT/verdicts.
"""
import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from scipy import stats

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "py"))
sys.path.insert(0, str(Path(__file__).resolve().parent))
from diagnosis_calibration import PATTERN  # noqa: E402  (the older bench's effect patterns, the same 16 readings)
from extrudem.diagnosis import diagnose, synth  # noqa: E402
from extrudem.model.effects import Candidate  # noqa: E402
from extrudem.experiments import OBSERVABLES  # noqa: E402
from extrudem.results import write_json  # noqa: E402

# (experiment, mix, nozzle [mm], time [s], base value, unit): the rows of the three runs
ROWS = ([("slump", "M3", "", t, v, "mm") for t, v in zip(("0.5", "1", "1.5", ""), (150, 160, 170, 180))] +
        [("slump_flow", "M3", "", t, v, "mm") for t, v in zip(("0.5", "1", "1.5", ""), (380, 370, 360, 350))] +
        [("extrusion_force", "M2", "30", t, v, "N") for t, v in zip(("0.4", "0.8", "1.2"), (20, 35, 50))] +
        [("extruded_mass", "M2", "30", "1.2", 0.09, "kg")] +
        [("extrusion_force", "M3", "25", t, v, "N") for t, v in zip(("0.4", "0.8", "1.2"), (10, 18, 26))] +
        [("extruded_mass", "M3", "25", "1.2", 0.05, "kg")])
INDEX = {(e, mix, nozzle, t): k for k, (e, mix, nozzle, t, _, _) in enumerate(ROWS)}
RUN = np.array([0] * 8 + [1] * 4 + [2] * 4)
SI = np.array([OBSERVABLES[e].units[unit] for e, *_, unit in ROWS])  # specimen()'s units (the rows') in SI
CATALOGUE = {"a": Candidate("a", "HcssA", "k", 1.0, 0.0, 5.0), "b": Candidate("b", "HcssB", "k", 1.0, 0.0, 5.0),
             "c": Candidate("c", "HcssC", "k", 1.0, -3.0, 3.0)}
HIDDEN = [("a", 0.3), ("a", 1.5), ("b", 0.4), ("b", 2.5), ("c", -1.2), ("c", 0.6)]
COMMON, OWN, SCALE, NOISE, PACKINGS, PROBE_PACKINGS = 0.08, 0.04, 0.3, 0.03, 8, 3


def specimen(seed, spec=None):
    """The predictions (rows' units) of packing ``seed`` with effects ``spec`` {name: {"k": strength}}: the draws
    in a fixed order, so a packing is the same specimen whatever its effects (common random numbers)."""
    rng = np.random.default_rng(seed)
    common, own, scale = rng.standard_normal(3), rng.standard_normal(len(ROWS)), rng.standard_normal(3)
    base = np.array([r[4] for r in ROWS], float) * (1 + COMMON * common[RUN] + OWN * own)
    response = sum(PATTERN[n] * np.tanh(attrs["k"]) for n, attrs in (spec or {}).items())
    return base * (1 + (1 + SCALE * scale[RUN]) * response)


def simulate(pairs):
    out = []
    for case, model in pairs:
        values = SI * specimen(model.seed, model.effects)  # the simulator answers in SI, as YADE's runs do
        out.append(np.array([values[INDEX[o.experiment, o.mix, "" if o.nozzle != o.nozzle else f"{o.nozzle * 1e3:g}",
                                          "" if o.time != o.time else f"{o.time:g}"]] for o in case.used]))
    return out


def dataset(kind, k):
    """(hidden effect or None, its strength, the measured values in the rows' units) of dataset ``k`` of ``kind``
    ('null' or 'hidden'): a data packing no ensemble uses, and 3 % noise."""
    rng = np.random.default_rng(10 ** 7 + k + (0 if kind == "null" else 5 * 10 ** 6))
    effect, x = HIDDEN[k % len(HIDDEN)] if kind == "hidden" else (None, 0.0)
    truth = specimen((10 if kind == "null" else 20) * 10 ** 5 + k, {effect: {"k": x}} if effect else None)
    return effect, x, truth * (1 + NOISE * rng.standard_normal(len(ROWS)))


def ensemble_seeds(k, packings):
    """Dataset k's base packings: its own, never another dataset's or a data packing (k < 1000)."""
    return list(range(1000 * k + 1, 1000 * k + packings + 1))


def verdict(kind, k, work, packings=PACKINGS, probe_packings=PROBE_PACKINGS):
    """One dataset diagnosed: kind 'null' or 'hidden', index k, against ``packings`` base packings of which the first
    ``probe_packings`` carry the probes (the data are the same whatever the ensemble)."""
    effect, x, measured = dataset(kind, k)
    folder = work / f"{kind}-{k}"
    synth.write_dataset(folder, synth.constructed_rows([r[:4] for r in ROWS], SI * measured, NOISE,
                                                       "constructed (closed-form bench)"))
    seeds = ensemble_seeds(k, packings)
    s, = diagnose.diagnose_many([(folder, work / f"{kind}-{k}-d")], "test", seeds=seeds,
                                probe_seeds=seeds[:probe_packings], simulator=simulate, catalogue=CATALOGUE,
                                reports=False, progress=lambda *a: None)
    best = {tuple(c["effects"]): c for c in s["candidates"]}
    row = {"kind": kind, "k": k, "effect": effect, "strength": x, "claimed": s["claimed"], "runs": s["runs"],
           "p_values": {"/".join(e): c["p_value"] for e, c in best.items()}}
    if effect:
        f = best[(effect,)]
        row.update(fit=f["strengths"][0], interval=f["interval"], interval95=f["interval95"],
                   top1=s["claimed"][:1] == [effect], in68=f["interval"][0] <= x <= f["interval"][1],
                   in95=f["interval95"][0] <= x <= f["interval95"][1], dof=f["reference_dof"])
    return row


def summary(rows):
    """The statistics of a set of verdicts: null claims with their Clopper-Pearson 95 % upper bound, the share of
    single-candidate p-values below 0.05 / 0.01 / 0.0025 on null data; on hidden data top-1, wrong claims and the
    coverage of both intervals, overall and per hidden case (HIDDEN's order)."""
    nulls = [r for r in rows if r["kind"] == "null"]
    hidden = [r for r in rows if r["kind"] == "hidden"]
    n, claims = len(nulls), sum(bool(r["claimed"]) for r in nulls)
    singles = np.array([p for r in nulls for p in r["p_values"].values()])
    cases = []
    for e, x in HIDDEN:
        rs = [r for r in hidden if (r["effect"], r["strength"]) == (e, x)]
        dof = [r["dof"] for r in rs if r["dof"] is not None]
        cases.append({"n": len(rs), "top1": sum(r["top1"] for r in rs), "in68": sum(r["in68"] for r in rs),
                      "in95": sum(r["in95"] for r in rs),
                      "median_fit": float(np.median([r["fit"] for r in rs])) if rs else float("nan"),
                      "median_dof": float(np.median(dof)) if dof else float("nan")})
    return {"nulls": n, "null_claims": claims,
            "null_claims_upper95": float(stats.beta.ppf(0.975, claims + 1, n - claims)) if claims < n else 1.0,
            "null_single_p_below": [float(np.mean(singles < q)) for q in (0.05, 0.01, 0.0025)],
            "hidden": len(hidden), "top1": sum(r["top1"] for r in hidden),
            "wrong": sum(bool(r["claimed"]) and not r["top1"] for r in hidden),
            "in68": sum(r["in68"] for r in hidden), "in95": sum(r["in95"] for r in hidden),
            "runs": float(np.mean([r["runs"] for r in rows])), "cases": cases}


def oracle(datasets, packings=PACKINGS):
    """The power's ceiling on the same datasets: the likelihood-ratio test that knows the world — the true covariance
    of data − ensemble mean ((1 + 1/P) the packing scatter, the noise, the data specimen's scale along the signature)
    and the exact signatures; one-sided χ̄² for a and b (strength >= 0), χ²(1) for c, the same Bonferroni level as
    the diagnosis. Returns (false claims on the null datasets, {hidden case: top-1 right})."""
    from scipy import optimize
    n, level = len(ROWS), diagnose.diagnosis.ALPHA / len(CATALOGUE)
    base = np.zeros((n, n))
    for g in range(3):
        base[np.ix_(RUN == g, RUN == g)] = COMMON ** 2
    base = (1 + 1 / packings) * (base + OWN ** 2 * np.eye(n))
    claims, right = 0, {h: 0 for h in HIDDEN}
    for k in range(datasets):
        for kind in ("null", "hidden"):
            effect, x, y = dataset(kind, k)
            m = np.mean([specimen(s) for s in ensemble_seeds(k, packings)], axis=0)
            C0 = base * np.outer(m, m) + np.diag((NOISE * y) ** 2)

            def deviance(name, t):
                d = m * PATTERN[name] * np.tanh(t)
                C = C0 + SCALE ** 2 * np.outer(d, d)
                r = y - m - d
                return float(r @ np.linalg.solve(C, r) + np.linalg.slogdet(C)[1])

            drops = {c.name: deviance(c.name, 0.0) - optimize.minimize_scalar(
                lambda t: deviance(c.name, t), bounds=(c.low, c.high), method="bounded").fun for c in CATALOGUE.values()}
            top = max(drops, key=drops.get)
            p = stats.chi2.sf(max(drops[top], 0.0), 1) * (0.5 if CATALOGUE[top].low == 0 else 1.0)
            if p < level and kind == "null":
                claims += 1
            elif p < level:
                right[effect, x] += top == effect
    return claims, right


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--datasets", type=int, default=300, help="null datasets, and as many hidden")
    ap.add_argument("--out", type=Path, help="the verdicts' folder (needed unless --oracle)")
    ap.add_argument("--packings", type=int, default=PACKINGS, help="base packings per diagnosis (at most 999)")
    ap.add_argument("--probe-packings", type=int, default=PROBE_PACKINGS, help="of them, those the probes run on")
    ap.add_argument("--oracle", action="store_true", help="only the power's ceiling on these datasets (seconds)")
    a = ap.parse_args()
    if a.oracle:
        claims, right = oracle(a.datasets, a.packings)
        print(f"oracle, {a.packings} packings: null claims {claims}/{a.datasets}; hidden top-1 right "
              f"{sum(right.values())}/{a.datasets}: " + ", ".join(f"{e} {x:g} {v}" for (e, x), v in right.items()))
        return
    if a.out is None:
        ap.error("--out is needed (the verdicts' folder)")
    kept = a.out / "verdicts"
    kept.mkdir(parents=True, exist_ok=True)
    t0 = time.time()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for k in range(a.datasets):
            for kind in ("null", "hidden"):
                path = kept / f"{kind}-{k}.json"
                if not path.exists():
                    write_json(path, verdict(kind, k, Path(tmp), a.packings, a.probe_packings))
                rows.append(json.loads(path.read_text()))
    t = summary(rows)
    print(f"{t['nulls']} null and {t['hidden']} hidden datasets, {time.time() - t0:.0f} s")
    print(f"null: claims {t['null_claims']}/{t['nulls']} = {t['null_claims'] / t['nulls']:.3f} (95 % upper "
          f"{t['null_claims_upper95']:.3f}); single p below 0.05 / 0.01 / 0.0025: "
          + " / ".join(f"{q:.3f}" for q in t["null_single_p_below"]))
    print(f"hidden: top-1 right {t['top1']}, a wrong claim {t['wrong']}, inside 68 % {t['in68']}, inside 95 % "
          f"{t['in95']} (of {t['hidden']}); runs per diagnosis {t['runs']:.1f}")
    print("| hidden | top-1 right | inside 68 % | inside 95 % | median fit | median ν |\n|---|---|---|---|---|---|")
    for (e, x), c in zip(HIDDEN, t["cases"]):
        print(f"| {e} {x:g} | {c['top1']}/{c['n']} | {c['in68']} | {c['in95']} | {c['median_fit']:.3g} | "
              f"{c['median_dof']:.3g} |")
    write_json(a.out / "summary.json", {k: t[k] for k in ("nulls", "null_claims", "null_claims_upper95", "top1", "in68",
                                                          "in95", "hidden")} | {"seconds": round(time.time() - t0, 1),
                                                          "packings": a.packings, "probe_packings": a.probe_packings})

if __name__ == "__main__":
    main()
