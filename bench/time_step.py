# The observables against the numerical choices that set the time step: the safety factor of
# hcss.critical_timestep (dt = safety sqrt(m / k_core) on the lightest particle) and the core's stiffness
# ratio (k_core = core_ratio x the elastic shell's), and against the contact law's other choices the paper leaves
# open (--set NAME=VALUE: a keyword of hcss.contact_parameters such as unloading_ratio or shear_ratio, an HcssMat
# attribute such as normalDampingRatio, or core_friction=V for frictionAngle = atan V; docs/contact-law.md).
# Whole runs (packing and test), several packings each, so that a change is read against the packing scatter.
#
#   bin/yade-extrudem -j1 -n -x bench/time_step.py --scenario slump --preset test --safety 0.2 0.4 --seeds 1 2 3
#   bin/yade-extrudem -j1 -n -x bench/time_step.py --scenario extrusion --preset test --nozzle 20 --safety 0.2 0.4
#       [--core-ratio 10 3] [--set shear_ratio=0.25] [--effects wall-slip=338.8] [--json out.json]
#
# Prints one line per run (observables, steps, wall seconds, or the watchdog's message when it blew up) and writes
# them to --json; the mean, the scatter over the packings and Welch's t per setting: bench/time_step_table.py
# (--vary setting --reference defaults for --set).
import argparse
import inspect
import json
import math
import sys
import time

from yade import O

from extrudem.model import effects, hcss
from extrudem.experiments import extrusion, scenario_io, slump

parser = argparse.ArgumentParser(prog="time_step.py")
parser.add_argument("--scenario", choices=("slump", "extrusion"), default="slump")
parser.add_argument("--preset", choices=("test", "quick", "paper"), default="test")
parser.add_argument("--mix", default="M1")
parser.add_argument("--nozzle", type=int, default=20)
parser.add_argument("--comp-factor", type=float, default=13.7, help="F_max,comp factor (default: M1's at `test`)")
parser.add_argument("--safety", type=float, nargs="+", default=[0.2])
parser.add_argument("--core-ratio", type=float, nargs="+", default=[10.0])
parser.add_argument("--set", dest="settings", nargs="*", default=[], metavar="NAME=VALUE")
parser.add_argument("--effects", default="", help='effects switched on for the test, as scenarios take them: "wall-slip=338.8"')
parser.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
parser.add_argument("--scale", type=float, default=0.0, help="slump: a coarse-graining factor instead of the preset's (0: its own)")
parser.add_argument("--json", help="write every run's figures here")
args = parser.parse_args(sys.argv[1:])

original_parameters = hcss.contact_parameters
keywords, attributes = {}, {}
for text in args.settings:
    name, _, value = text.partition("=")
    if name in inspect.signature(original_parameters).parameters:
        keywords[name] = float(value)
    elif name == "core_friction":
        attributes["frictionAngle"] = math.atan(float(value))
    else:
        attributes[name] = float(value)
effect_spec = effects.parse(args.effects)  # refused before any run
setting = " ".join(args.settings + ([args.effects] if args.effects else [])) or "defaults"


def with_settings(core_ratio):
    return lambda *a, **kw: {**original_parameters(*a, **{**kw, "core_ratio": core_ratio, **keywords}), **attributes}
OBSERVABLES = {"slump": ("slump_m", "slump_flow_m"),
               "extrusion": ("final_force_N", "extruded_g", "filament_mean_width_m", "clogged", "compaction")}


def one_run(safety, core_ratio, seed):
    O.reset()
    hcss.TIME_STEP_SAFETY = safety
    hcss.contact_parameters = with_settings(core_ratio)
    t0 = time.time()
    try:
        if args.scenario == "slump":
            handle = scenario_io.in_body_order(O, slump.build(O, args.mix, args.preset, seed=seed, comp_factor=args.comp_factor,
                                                                    scale=args.scale or None))
            result = slump.run(O, handle, effects=effect_spec)
        else:
            handle = scenario_io.in_body_order(O, extrusion.build(O, args.mix, args.nozzle, args.preset, seed=seed,
                                                                    comp_factor=args.comp_factor))
            result = extrusion.run(O, handle, effects=effect_spec)
            result["final_force_N"] = result["piston_force_N"][-1]
            result["extruded_g"] = 1e3 * result["extruded_mass_kg"][-1]
            density = result.get("column_density_kg_m3") or [math.nan]
            result["compaction"] = density[-1] / density[0]  # the column's density, end over start
    except RuntimeError as e:  # the watchdog stopped it
        return dict(safety=safety, core_ratio=core_ratio, setting=setting, seed=seed, blew_up=str(e),
                    wall_s=time.time() - t0)
    row = dict(safety=safety, core_ratio=core_ratio, setting=setting, seed=seed, dt_s=O.dt, steps=O.iter, wall_s=time.time() - t0,
               particles=result["particles"], **{k: None if result[k] is None else float(result[k]) for k in OBSERVABLES[args.scenario]})
    return row


rows = []
for core_ratio in args.core_ratio:
    for safety in args.safety:
        for seed in args.seeds:
            row = one_run(safety, core_ratio, seed)
            rows.append(row)
            print("RUN " + json.dumps(row), flush=True)
if args.json:
    from extrudem.results import write_json
    write_json(args.json, rows)
sys.exit(0)
