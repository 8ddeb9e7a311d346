# The observables against the contact law's choices the paper leaves open (docs/contact-law.md, "The choices the
# paper leaves open"): whole runs (packing and test) on several packings, so that a change is read against the
# packing scatter. A setting is NAME=VALUE: a keyword of hcss.contact_parameters (unloading_ratio, shear_ratio,
# core_ratio, coordination) or an HcssMat attribute (normalDampingRatio; core_friction=V sets frictionAngle to
# atan V). No --set: the defaults, the reference.
#
#   bin/yade-extrudem -j1 -n -x bench/sensitivity.py --scenario slump --preset test --set shear_ratio=0.25 --json out.json
#   bin/yade-extrudem -j1 -n -x bench/sensitivity.py --scenario extrusion --nozzle 15 --set core_friction=1.0
#
# One line per run (observables, steps, wall seconds, or the watchdog's message when it blew up), also into --json;
# the table: python3 bench/time_step_table.py --vary setting --reference defaults FILE...
import argparse
import inspect
import json
import math
import sys
import time

from yade import O

from extrudem import hcss, scenario_io
from extrudem.experiments import extrusion, slump

parser = argparse.ArgumentParser(prog="sensitivity.py")
parser.add_argument("--scenario", choices=("slump", "extrusion"), default="slump")
parser.add_argument("--preset", choices=("test", "quick", "paper"), default="test")
parser.add_argument("--mix", default="M1")
parser.add_argument("--nozzle", type=int, default=15)
parser.add_argument("--comp-factor", type=float, default=13.69, help="F_max,comp factor (default: M1's at `test`)")
parser.add_argument("--set", dest="settings", nargs="*", default=[], metavar="NAME=VALUE")
parser.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
parser.add_argument("--json", help="write every run's figures here")
args = parser.parse_args(sys.argv[1:])

OBSERVABLES = {"slump": ("slump_m", "slump_flow_m"),
               "extrusion": ("final_force_N", "extruded_g", "filament_mean_width_m", "clogged")}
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


def with_settings(*a, **kw):
    return {**original_parameters(*a, **{**kw, **keywords}), **attributes}


hcss.contact_parameters = with_settings
setting = " ".join(args.settings) or "defaults"


def one_run(seed):
    O.reset()
    t0 = time.time()
    try:
        if args.scenario == "slump":
            handle = scenario_io.in_body_order(O, slump.build(O, args.mix, args.preset, seed=seed, comp_factor=args.comp_factor))
            result = slump.run(O, handle)
        else:
            handle = scenario_io.in_body_order(O, extrusion.build(O, args.mix, args.nozzle, args.preset, seed=seed,
                                                                    comp_factor=args.comp_factor))
            result = extrusion.run(O, handle)
            result["final_force_N"] = result["piston_force_N"][-1]
            result["extruded_g"] = 1e3 * result["extruded_mass_kg"][-1]
    except RuntimeError as e:  # the watchdog stopped it
        return dict(setting=setting, seed=seed, blew_up=str(e), wall_s=time.time() - t0)
    return dict(setting=setting, seed=seed, dt_s=O.dt, steps=O.iter, wall_s=time.time() - t0,
                particles=result["particles"],
                **{k: None if result[k] is None else float(result[k]) for k in OBSERVABLES[args.scenario]})


rows = []
for seed in args.seeds:
    rows.append(one_run(seed))
    print("RUN " + json.dumps(rows[-1]), flush=True)
if args.json:
    from extrudem.results import write_json
    write_json(args.json, rows)
sys.exit(0)
