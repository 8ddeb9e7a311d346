# Does the slump test's end at the shape's rest (slump.at_rest, rule Z) read the shape the test would end on
# anyway? One run per packing with the paper's settling after the lift (unbalanced force 1e-5, 10 s cap, or
# --tolerance / --flow-time), the shape's rest on or off (--no-rest); the two compared by their slump and spread.
#
#   bin/yade-extrudem -j1 -n -x bench/slump_rest.py --preset quick --seed 1 --comp-factor 16.50 --json rest.json
#   bin/yade-extrudem -j1 -n -x bench/slump_rest.py --preset quick --seed 1 --comp-factor 16.50 --no-rest --json cap.json
#
# Writes the run's slump, slump flow, what ended it, its steps and its history (JSON).
import argparse
import sys

from yade import O

from extrudem import results
from extrudem.experiments import slump

parser = argparse.ArgumentParser(prog="slump_rest.py")
parser.add_argument("--preset", choices=("test", "quick", "paper"), default="quick")
parser.add_argument("--mix", default="M1")
parser.add_argument("--seed", type=int, default=1)
parser.add_argument("--comp-factor", type=float, required=True)
parser.add_argument("--tolerance", type=float, default=1e-5, help="unbalanced-force ratio that ends the flow")
parser.add_argument("--flow-time", type=float, default=10.0, help="[s] the flow's cap after the lift")
parser.add_argument("--no-rest", action="store_true", help="the shape's rest does not end the test")
parser.add_argument("--json", required=True)
args = parser.parse_args(sys.argv[1:])

if args.no_rest:
    slump.at_rest = lambda history, lift_end: False  # the module's own test loop reads it from the module
handle = slump.build(O, args.mix, args.preset, seed=args.seed, comp_factor=args.comp_factor)
handle.settings.update(tolerance=args.tolerance, flow_time=args.flow_time)  # after the packing: the test's only
r = slump.run(O, handle)
out = dict(vars(args), slump_m=r["slump_m"], slump_flow_m=r["slump_flow_m"], ended_by=r["ended_by"],
           steps=r["steps"], simulated_time_s=r["simulated_time_s"], wall_time_s=r["wall_time_s"],
           particles=r["particles"], history=r["history"])
results.write_json(args.json, out)
print(f"slump {1e3 * r['slump_m']:.1f} mm, flow {1e3 * r['slump_flow_m']:.1f} mm, ended by {r['ended_by']} at "
      f"{r['simulated_time_s']:.2f} s ({r['steps']} steps, {r['wall_time_s']:.0f} s wall)")
