# Piston extrusion through a 45-degree nozzle onto a conveyor (paper Secs. 2.4, 3.3.2), as a YADE script.
#
#   bin/yade-extrudem -n -x scenarios/extrude.py --mix M1 --nozzle 20 --preset quick --out results/extrude-M1-D20
#   bin/yade-extrudem-batch nozzles.table scenarios/extrude.py   (columns: mix nozzle preset seed out vtk ...;
#   strings quoted, as YADE tables hold Python expressions: 'M1')
#
# Writes OUT/extrusion.json (clogging verdict and its numbers, run data) and OUT/force.csv
# (time [s], piston force [N], extruded mass [kg], every 0.1 s).
import argparse
import sys

from yade import O, utils

from extrudem import extrusion, results, scenario_io

defaults = dict(mix="M1", nozzle=20, preset="test", seed=1, out="results/extrude", vtk=0,
                piston_speed=0.015, conveyor_speed=0.020)
utils.readParamsFromTable(noTableOk=True, **defaults)
from yade.params import table

parser = argparse.ArgumentParser(prog="extrude.py")
for key, value in defaults.items():
    parser.add_argument(f"--{key.replace('_', '-')}", dest=key, type=type(value), default=getattr(table, key))
args = parser.parse_args(sys.argv[1:])

if scenario_io.finished(args.out, "extrusion.json"):
    print(f"extrude: {args.out}/extrusion.json exists; nothing to do")
    sys.exit(0)
handle = extrusion.build(O, args.mix, args.nozzle, args.preset, piston_speed=args.piston_speed,
                         conveyor_speed=args.conveyor_speed, seed=args.seed)
if args.vtk:
    scenario_io.add_vtk(O, args.out, "extrude")
result = extrusion.run(O, handle)
result.update(mix=args.mix, nozzle_mm=args.nozzle, preset=args.preset, seed=args.seed, units="SI (m, kg, s, N)")
scenario_io.write_csv(f"{args.out}/force.csv", ["time_s", "piston_force_N", "extruded_mass_kg"],
                      zip(result["time_s"], result["piston_force_N"], result["extruded_mass_kg"]))
results.write_json(f"{args.out}/extrusion.json", result)
print(f"extrude {args.mix} D{args.nozzle} ({args.preset}): final piston force {result['piston_force_N'][-1]:.2f} N, "
      f"extruded {1e3 * result['extruded_mass_kg'][-1]:.1f} g, clogged={result['clogged']}, "
      f"{result['wall_time_s']:.0f} s; wrote {args.out}/extrusion.json")
