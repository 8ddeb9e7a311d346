# The vane shear test: static yield stress from the peak torque of a four-bladed vane (extrudem.experiments.vane).
#
#   bin/yade-extrudem -n -x scenarios/vane.py --mix M1 --preset test --comp-factor 13.7 --out results/vane-M1
#   bin/yade-extrudem-batch vanes.table scenarios/vane.py   (columns: mix preset seed out vtk data comp_factor
#   effects packings; strings quoted: 'M1')
#
# --data, --comp-factor, --effects, --packings: as in slump.py.
# Writes OUT/vane.json (peak torque, vane yield stress, run data) and OUT/torque.csv (angle [rad], torque [N m]).
import sys

from yade import O

from extrudem import results
from extrudem.experiments import scenario_io, vane

args = scenario_io.arguments("vane.py", dict(mix="M1", preset="test", seed=1, out="results/vane", vtk=0), sys.argv[1:])
if scenario_io.finished(args.out, "vane.json"):
    print(f"vane: {args.out}/vane.json exists; nothing to do")
    sys.exit(0)
handle = scenario_io.packed(O, "vane", args, lambda: vane.build(O, args.mix, args.preset, seed=args.seed,
                                                               data_dir=args.data_dir, comp_factor=args.comp_factor))
if args.vtk:
    scenario_io.add_vtk(O, args.out, "vane", every=200)
result = vane.run(O, handle, effects=args.effect_spec)
result.update(mix=args.mix, preset=args.preset, seed=args.seed, comp_factor=args.comp_factor,
              max_comp_force_N=handle.concrete.material.maxCompForce, effects=args.effects, units="SI (m, kg, s, N)")
scenario_io.write_csv(f"{args.out}/torque.csv", ["angle_rad", "torque_Nm"], zip(result["angle_rad"], result["torque_Nm"]))
results.write_json(f"{args.out}/vane.json", result)
print(f"vane {args.mix} ({args.preset}): peak torque {result['peak_torque_Nm']:.4g} N m at "
      f"{result['peak_angle_rad']:.3f} rad, yield stress {result['vane_yield_stress_Pa']:.4g} Pa "
      f"(peak reached: {result['peak_reached']}), {result['particles']} particles, {result['wall_time_s']:.0f} s; "
      f"wrote {args.out}/vane.json")
