"""The diagnosis on held-out synthetic data: hidden effects and null sets, every dataset on a packing the
diagnosis never uses, at one preset; prints the table of issue 14 (case -> claimed, fitted strength with its
68 / 95 % intervals, chi2 before -> after with N) and the false-claim count, and writes it as JSON.

The cases, fixed before the first run (strengths from the physics, not from the probes): each effect at a weak and
a strong physical value — wall slip 100 and 1500 Pa (interface yield stress below and far above the paste's
~250 Pa default); thixotropy 0.5 Pa/s (Roussel's upper value for self-compacting concrete) and 5 Pa/s (printable
mixes: several Pa/s); rolling resistance 0.05 and 0.3; Herschel-Bulkley n - 1 = -0.4 (shear thinning, n = 0.6,
the usual cement paste) and +0.5 (shear thickening, de Larrard's n ~ 1.5) — noise 2-5 %, data packings 101-108;
five null sets on packings 201-205.

    python3 bench/hidden_campaign.py --preset test --out /tmp/hidden-campaign
"""
import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "py"))
from extrudem.diagnosis import diagnose, synth
from extrudem.model import effects  # noqa: E402
from extrudem.results import write_json  # noqa: E402

HIDDEN = [("wall-slip", 100.0, 0.03), ("wall-slip", 1500.0, 0.05), ("thixotropy", 0.5, 0.02),
          ("thixotropy", 5.0, 0.04), ("rolling-resistance", 0.05, 0.03), ("rolling-resistance", 0.3, 0.02),
          ("herschel-bulkley", -0.4, 0.04), ("herschel-bulkley", 0.5, 0.05)]
NULLS = [(0.02, 201), (0.03, 202), (0.04, 203), (0.05, 204), (0.03, 205)]


def cases(catalogue):
    out = []
    for k, (name, x, noise) in enumerate(HIDDEN):
        out.append((f"{name}={x:g}", {name: {catalogue[name].attribute: x}}, 101 + k, noise))
    for noise, seed in NULLS:
        out.append((f"null-{seed}", {}, seed, noise))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--preset", default="test")
    ap.add_argument("--out", required=True)
    ap.add_argument("--refine", type=int, default=2)
    ap.add_argument("--workers", type=int, default=2)
    a = ap.parse_args()
    root = Path(a.out).resolve()
    catalogue = effects.catalogue_via_yade()
    todo = cases(catalogue)
    t0 = time.time()
    made = synth.synth_many([(spec, root / "data" / label, root / "keys" / f"{label}.json", seed, noise)
                             for label, spec, seed, noise in todo], 0.0, 1, a.preset, work=root / "runs",
                            workers=a.workers)
    t1 = time.time()
    found = diagnose.diagnose_many([(d, root / "diagnosis" / label) for (d, _), (label, *_) in zip(made, todo)],
                                   a.preset, runs=root / "runs", refine=a.refine, workers=a.workers, reports=False,
                                   catalogue=catalogue)
    t2 = time.time()
    rows = []
    for (label, spec, seed, noise), d in zip(todo, found):
        hidden = next(iter(spec), None)
        fit = next((c for c in d["candidates"] if c["effects"] == [hidden]), None) if hidden else None
        x = spec[hidden][catalogue[hidden].attribute] if hidden else None
        rows.append({"case": label, "noise": noise, "data_seed": seed, "claimed": d["claimed"],
                     "strengths": d["strengths"], "hidden_fit": fit and fit["strengths"][0],
                     "interval68": fit and fit["interval"], "interval95": fit and fit["interval95"],
                     "in68": bool(fit and fit["interval"][0] <= x <= fit["interval"][1]),
                     "in95": bool(fit and fit["interval95"][0] <= x <= fit["interval95"][1]),
                     "top1": bool(hidden and d["claimed"][:1] == [hidden]), "p_best": d["candidates"][0]["p_value"],
                     "best": d["candidates"][0]["effects"][0], "chi2_before": d["chi2_before"],
                     "chi2_after": d["chi2_after"], "n": d["observations"], "band95": d["chi2_band_95"],
                     "packings": len(d["seeds"]), "verdict": d["verdict"]})
    summary = {"preset": a.preset, "synth_s": round(t1 - t0), "diagnose_s": round(t2 - t1), "runs": found[0]["runs"],
               "rows": rows, "false_claims": sum(bool(r["claimed"]) for r in rows if r["case"].startswith("null")),
               "nulls": len(NULLS)}
    write_json(root / "campaign.json", summary)
    print("| case | noise | data seed | claimed | fitted (68 % / 95 %) | chi2 before -> after (N) | packings |")
    print("|---|---|---|---|---|---|---|")
    for r in rows:
        fit = "" if r["hidden_fit"] is None else (f"{r['hidden_fit']:.3g} ({r['interval68'][0]:.3g}-{r['interval68'][1]:.3g}"
                                                   f" / {r['interval95'][0]:.3g}-{r['interval95'][1]:.3g})")
        after = "" if r["chi2_after"] is None else f"{r['chi2_after']:.1f}"
        print(f"| {r['case']} | {r['noise']:.0%} | {r['data_seed']} | {', '.join(r['claimed']) or 'none'} "
              f"{' '.join(f'{x:.3g}' for x in r['strengths'])} | {fit} | {r['chi2_before']:.1f} -> {after} ({r['n']}) | "
              f"{r['packings']} |")
    print(f"false claims: {summary['false_claims']} of {summary['nulls']} null sets; synth {summary['synth_s']} s, "
          f"diagnosis {summary['diagnose_s']} s, {summary['runs']} runs asked")


if __name__ == "__main__":
    main()
