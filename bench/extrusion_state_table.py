# The steady-state extrusion tables of docs/resolution.md from the runs' extrusion.json files, by the definitions the
# code uses now (extrudem.experiments.extrusion: the state over the run's last STATE_WINDOW, outflow over the mass the
# piston sweeps at the column's density), whatever definitions the code had when a run was made: its stored column
# density and extruded mass are enough. Groups are compared by Welch's t (scipy).
# Last, the states per group and nozzle (flowing, compacting, jammed), as the verdicts over packings are counted.
#
#   python3 bench/extrusion_state_table.py --group old 'bench/results/steady-extrusion-M1-quick-120mm/long-M1-D35-*.json' \
#       --group real-size 'bench/results/steady-extrusion-M1-real-size-factor/*-D35-*.json'
#   A group takes several globs (Python's glob has no braces): --group M1 'a/*-D15-*.json' 'a/*-D35-*.json'
import argparse
import glob
import sys
from pathlib import Path

import numpy as np
from scipy import stats

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "py"))
from extrudem.experiments import extrusion  # noqa: E402  (pure at import)
from extrudem.results import read_json  # noqa: E402


def summary(result):
    """The observables of one run (a dict from its extrusion.json)."""
    t, force = np.array(result["time_s"]), np.array(result["piston_force_N"])
    extruded, density = np.array(result["extruded_mass_kg"]), np.array(result["column_density_kg_m3"])
    # the state's window ending at every sample once a whole window lies behind it, as the run reads its last one
    full = [k for k in range(2, len(t) + 1) if t[k - 1] - t[0] >= extrusion.STATE_WINDOW - 1e-9]
    windows = [(t[k - 1], *extrusion.flow_over_window(t[:k], extruded[:k], density[:k], extrusion.PISTON_SPEED))
               for k in full]
    first = next((when for when, outflow, _ in windows if outflow >= extrusion.STEADY_FLOW), None)
    _, outflow, rate = windows[-1]
    late = t >= t[-1] - extrusion.STATE_WINDOW - 1e-9
    stroke = extrusion.PISTON_SPEED * t[-1] / result["fill_height_m"]
    state = extrusion.extrusion_state(outflow, rate, stroke)["state"]
    n = int(late.sum())
    return {"seed": result["seed"], "nozzle_mm": result["nozzle_mm"], "factor": result["comp_factor"],
            "particles": result["particles"], "force_N": float(force[late].mean()), "force_sd_N": float(force[late].std(ddof=1)),
            "force_at_2s_N": extrusion.value_at(t, force, 2.0), "outflow_over_swept": outflow,
            "steady_from_s": None if first is None else float(first),
            "density_end_over_start": float(density[-1] / density[0]),
            "core_share": float(np.mean(result["nozzle_core_load_share"][-n:])), "state": state,
            "core_fraction_end": float(result["core_fraction"][-1]) if result.get("core_fraction") else float("nan"),
            "drained_paste_m3": float(result.get("drained_paste_m3", 0.0)),
            "shells": result.get("shell_over_start_quantiles", []),
            "wall_s": result["wall_time_s"]}


def shells(quantiles):
    """min, median, max of the shells over their start (extrusion.SHELL_QUANTILES), or '–' without drainage."""
    return ", ".join(f"{q:.2f}" for q in (quantiles[0], quantiles[2], quantiles[-1])) if quantiles else "–"


parser = argparse.ArgumentParser(prog="extrusion_state_table.py")
parser.add_argument("--group", nargs="+", action="append", metavar="NAME GLOB", required=True,
                    help="a group of runs: its name and one or more globs of their extrusion.json files (repeatable)")
args = parser.parse_args()
for group in args.group:
    if len(group) < 2:
        parser.error(f"--group {group[0]}: give a glob of extrusion.json files after the name")
# a file matched by two globs of a group counts once
groups = {name: [summary(read_json(f)) for f in sorted({f for pattern in patterns for f in glob.glob(pattern)})]
          for name, *patterns in args.group}
for name, rows in groups.items():
    if not rows:
        sys.exit(f"--group {name}: no file matches")
    print(f"## {name}")
    print("| nozzle, packing | factor | particles | force, last second [N] | force at 2 s [N] | outflow / swept, last second "
          "| outflow >= 0.9 from [s] | density end / start | column's core fraction, end | nozzle force on touching cores "
          "| paste drained [cm³] | shell / start: min, median, max | state | wall s |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        steady = "never" if r["steady_from_s"] is None else f"{r['steady_from_s']:.1f}"
        print(f"| {r['nozzle_mm']} mm, {r['seed']} | {r['factor']:.2f} | {r['particles']} | {r['force_N']:.1f} ± "
              f"{r['force_sd_N']:.1f} | {r['force_at_2s_N']:.1f} | {r['outflow_over_swept']:.2f} | {steady} | "
              f"{r['density_end_over_start']:.2f} | {r['core_fraction_end']:.3f} | {r['core_share']:.2f} | "
              f"{r['drained_paste_m3'] * 1e6:.1f} | {shells(r['shells'])} | {r['state']} | {r['wall_s']:.0f} |")
names = list(groups)
nozzles = sorted({r["nozzle_mm"] for rows in groups.values() for r in rows})
for key in ("force_N", "outflow_over_swept", "density_end_over_start", "core_fraction_end", "core_share"):
    for nozzle in nozzles:
        values = {g: [r[key] for r in groups[g] if r["nozzle_mm"] == nozzle] for g in names}
        line = "; ".join(f"{g} {np.mean(v):.3g} ± {np.std(v, ddof=1) if len(v) > 1 else float('nan'):.2g} ({len(v)})"
                         for g, v in values.items() if v)
        if len(names) == 2 and all(len(values[g]) >= 2 for g in names):
            line += f"; Welch t {stats.ttest_ind(values[names[1]], values[names[0]], equal_var=False).statistic:+.2f}"
        print(f"{nozzle} mm {key}: {line}")
for nozzle in nozzles:
    counts = {g: [r["state"] for r in groups[g] if r["nozzle_mm"] == nozzle] for g in names}
    print(f"{nozzle} mm states: " + "; ".join(
        f"{g} " + ", ".join(f"{s} {v.count(s)}" for s in sorted(set(v))) + f" ({len(v)})" for g, v in counts.items() if v))
