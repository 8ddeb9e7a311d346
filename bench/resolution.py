"""The slump against the coarse-graining factor (issue 15's resolution study): each mix calibrated (Sec. 3.3.1)
and slumped at several factors and packings, so that a trend with the resolution is read against the packing
scatter.

Every run is ``extrudem slump --scale F`` (its calibration on the same packing seed, then the test with that
factor), with the ``quick`` preset's other settings (settling tolerance, fill and flow times): only the sizes move.
The presets' own factors are 4 (``test``) and 3 (``quick``); 1 is the paper's real sizes.

    python3 bench/resolution.py --mix M1 --scales 4 3 2.5 2 --seeds 1 2 3 --out /tmp/resolution
    python3 bench/resolution.py --table --out /tmp/resolution        # the table of what has finished

Runs go through extrudem.runs.campaign (two at a time here, one OpenMP thread each; on a Dask cluster with
EXTRUDEM_SCHEDULER); a rerun skips what is done and resumes nothing half-done (a slump at these sizes has no
checkpoints). Per factor: the calibrated F_max,comp factor, the slump and the slump flow (mean, sd and each
packing), the particles, the steps and the wall time of each run (a time is clean only when nothing else ran).
"""
import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "py"))
from extrudem.runs import campaign
from extrudem import runtime  # noqa: E402
from extrudem.results import write_json  # noqa: E402
from extrudem.experiments import slump  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
# Table 2 and Sec. 4.2: measured slump / slump flow, and the paper's model's [mm]
PAPER = {"M1": ((140, 230), (163, 238)), "M2": ((155, 270), None), "M3": ((160, 275), None)}


def folder(out, mix, scale, seed):
    return Path(out) / mix / f"scale-{scale:g}" / f"seed-{seed}"


def jobs(out, mixes, scales, seeds):
    made = []
    for mix in mixes:
        for scale in scales:
            slump.preset("quick", scale)  # refused before anything runs
            for seed in seeds:
                where = folder(out, mix, scale, seed)
                argv = [ROOT / "bin" / "extrudem", "slump", "--mix", mix, "--preset", "quick", "--seed", seed,
                        "--scale", scale, "--out", where]
                made.append(campaign.Job(f"{mix}-scale{scale:g}-seed{seed}", "", [], str(where), "slump.json",
                                         argv=argv, estimate=60 * (3.0 / scale) ** 4))
    return made


def _read_times(out):
    f = Path(out) / "times.json"
    return json.loads(f.read_text()) if f.is_file() else {}


def band_population(seed_dir, calibration, scale):
    """(contacts in the calibration's band at Z_y, top-10 mean / band mean) from the calibration packing's contact
    forces (calibrate.py writes them since session 17) or else the slump's packing (made at the calibrated factor: the
    same band, another packing state); marked "s" when from the slump's."""
    for f, mark in ((seed_dir / "calibration" / "contact_forces.csv", ""), (seed_dir / "contact_forces.csv", "s")):
        if f.is_file():
            z, F = np.loadtxt(f, delimiter=",", skiprows=1, ndmin=2).T
            band = 0.010 * scale
            k = np.floor(z / band)
            F = np.sort(F[k == math.floor(calibration["yield_height_m"] / band)])[::-1]
            return len(F), (F[:10].mean() / F.mean() if len(F) else math.nan), mark
    return 0, math.nan, "?"


def _welch(a, b):
    """Welch's t of the means of a and b (nan with fewer than 2 in either)."""
    if len(a) < 2 or len(b) < 2:
        return math.nan
    return float((a.mean() - b.mean()) / math.sqrt(a.var(ddof=1) / len(a) + b.var(ddof=1) / len(b)))


def table(out):
    runs = runs_of(out)
    times = _read_times(out)
    groups = {}
    for r in runs:
        groups.setdefault((r["mix"], r["scale"]), []).append(r)
    rows = sorted(groups.items(), key=lambda g: (g[0][0], -g[0][1]))
    print("| mix | factor | packings | F_max,comp factor | contacts in the band at Z_y | its top 10 / its mean | "
          "slump [mm] | slump flow [mm] | particles | steps (slump) | wall s (the slump test; the whole job) |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for (mix, scale), mine in rows:
        def stat(key, digits=0, unit=1.0):
            v = unit * np.array([r[key] for r in mine], float)
            sd = f" ± {v.std(ddof=1):.{digits}f}" if len(v) > 1 else ""
            return f"{v.mean():.{digits}f}{sd} ({' / '.join(f'{x:.{digits}f}' for x in v)})"
        marks = "".join(sorted({"s" if r["band_counted_in"] == "slump" else "" for r in mine}))
        whole = [times.get(str(folder(out, mix, scale, r["seed"]))) for r in mine]
        print(f"| {mix} | {scale:g} | {len(mine)} (seeds {', '.join(str(r['seed']) for r in mine)}) | "
              f"{stat('comp_factor', 2)} | {stat('band_contacts')}{marks} | {stat('band_top10_over_mean', 2)} | "
              f"{stat('slump_m', unit=1e3)} | {stat('slump_flow_m', unit=1e3)} | {stat('particles')} | {stat('steps')} | "
              + " / ".join(f"{r['wall_time_s']:.0f}; " + (f"{w:.0f}" if w else "?") for r, w in zip(mine, whole)) + " |")
    for mix in sorted({m for (m, _), _ in rows}):
        mine = [(scale, group) for (m, scale), group in rows if m == mix]
        for (coarse, a), (fine, b) in zip(mine, mine[1:]):
            parts = []
            for key, label in (("slump_m", "slump"), ("slump_flow_m", "flow")):
                x, y = (np.array([1e3 * r[key] for r in group]) for group in (a, b))
                parts.append(f"{label} {y.mean() - x.mean():+.0f} mm (Welch t {_welch(y, x):+.2f})")
            print(f"{mix}: factor {coarse:g} -> {fine:g}: " + ", ".join(parts))
    print("\n(s: the band counted in the slump's packing, made at the calibrated factor; the calibration's own packing "
          "is counted where calibrate.py saved its forces)")
    for mix, (measured, model) in PAPER.items():
        if any(m == mix for (m, _), _ in rows):
            print(f"\n{mix}: measured slump / flow {measured[0]} / {measured[1]} mm (Table 2)"
                  + (f"; the paper's model {model[0]} / {model[1]} mm (Sec. 4.2)" if model else ""))


def main(argv=None):
    parser = argparse.ArgumentParser(prog="resolution.py")
    parser.add_argument("--mix", nargs="+", default=["M1"])
    parser.add_argument("--scales", type=float, nargs="+", default=[4.0, 3.0, 2.5, 2.0])
    parser.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--out", required=True)
    parser.add_argument("--table", action="store_true", help="only print the table of the finished runs")
    parser.add_argument("--json", help="also write every finished run's figures here (bench/results/resolution-*.json)")
    args = parser.parse_args(argv)
    if not args.table:
        env = dict(runtime.yade_environment(), OMP_NUM_THREADS="1")
        plan = jobs(args.out, args.mix, args.scales, args.seeds)
        # the finest first: the longest runs start while the others fill the second core
        plan.sort(key=lambda j: -j.estimate)
        try:
            outcomes = campaign.run(plan, workers=args.workers, env=env, progress=lambda line: print(line, flush=True))
        except campaign.CampaignError as e:
            print(e, file=sys.stderr)
            outcomes = []
        times = _read_times(args.out)
        times.update({o.job.out: o.seconds for o in outcomes if o.status == "done"})
        write_json(Path(args.out) / "times.json", times)
    table(args.out)
    if args.json:
        write_json(args.json, runs_of(args.out))


def runs_of(out):
    """Every finished run's figures (its slump and its calibration written), a row each."""
    rows = []
    for f in sorted(Path(out).glob("M*/scale-*/seed-*/slump.json")):
        calibrated = f.parent / "calibration" / "calibration.json"
        if not calibrated.is_file():
            continue
        r, c = json.loads(f.read_text()), json.loads(calibrated.read_text())
        scale = float(f.parent.parent.name[6:])
        band, ratio, mark = band_population(f.parent, c, scale)
        rows.append(dict(mix=r["mix"], scale=scale, seed=r["seed"], comp_factor=c["comp_factor"],
                         band_contacts=band, band_top10_over_mean=ratio, band_counted_in="slump" if mark else "calibration",
                         slump_m=r["slump_m"], slump_flow_m=r["slump_flow_m"], particles=r["particles"],
                         steps=r["steps"], time_step_s=r["time_step_s"], wall_time_s=r["wall_time_s"],
                         preset=r["preset"]))
    return rows


if __name__ == "__main__":
    main()
