# The slump test of the paper (ASTM C143 cone lifted at 0.06 m/s for 5 s), as a YADE script.
#
#   bin/yade-extrudem -n -x scenarios/slump.py --mix M1 --preset quick --out results/slump-M1
#   bin/yade-extrudem-batch slump.table scenarios/slump.py     (columns: mix preset seed out vtk
#   data comp_factor effects packings; strings quoted, as YADE tables hold Python expressions: 'M1')
#
# --data DIR: a dataset's mixes (default: the paper's); --comp-factor: F_max,comp as a multiple of the
# von Mises starting value (the calibration's result); --effects "wall-slip=20,...": effects on;
# --packings DIR: reuse the packing made with the same arguments (effects aside) from DIR, or save it there;
# --scale F: the coarse-graining factor instead of the preset's (1: real sizes, up to 6; a resolution study), the
# preset's other settings kept; --checkpoint-every S: save the run every S simulated seconds into OUT, and a rerun
# resumes from the last save (-1: the preset's, 0.5 s at `paper`, none at `test` and `quick`; 0: none;
# extrudem.experiments.checkpoint).
# Writes OUT/slump.json (slump, slump flow [m], mass, porosity, run data) and
# OUT/contact_forces.csv (height [m], normal force [N] of every contact before the lift).
import sys

from yade import O

from extrudem import results
from extrudem.experiments import checkpoint, scenario_io, slump

args = scenario_io.arguments("slump.py", dict(mix="M1", preset="test", seed=1, out="results/slump", vtk=0,
                                                            checkpoint_every=-1.0, scale=0.0), sys.argv[1:])
if scenario_io.finished(args.out, "slump.json"):
    print(f"slump: {args.out}/slump.json exists; nothing to do")
    checkpoint.Checkpoint(args.out, 0).clear()  # a run killed between its result and its clean-up
    sys.exit(0)
saves = scenario_io.checkpoints(args, slump.preset(args.preset, args.scale)["checkpoint_every"])
handle = scenario_io.resumed_or_packed(O, "slump", args, saves, lambda resumed: slump.build(
    O, args.mix, args.preset, seed=args.seed, data_dir=args.data_dir, comp_factor=args.comp_factor,
    checkpoint=saves, resumed=resumed, scale=args.scale))
result = slump.run(O, handle, effects=args.effect_spec, checkpoint=saves)
result.update(mix=args.mix, preset=args.preset, seed=args.seed, comp_factor=args.comp_factor,
              max_comp_force_N=handle.concrete.material.maxCompForce, effects=args.effects, units="SI (m, kg, s, N)",
              **saves.provenance())
scenario_io.write_csv(f"{args.out}/contact_forces.csv", ["height_m", "normal_force_N"], handle.forces_before_lift)
results.write_json(f"{args.out}/slump.json", result)
saves.clear()
print(f"slump {args.mix} ({args.preset}): slump {1e3 * result['slump_m']:.0f} mm, "
      f"slump flow {1e3 * result['slump_flow_m']:.0f} mm, {result['particles']} particles, "
      f"{result['wall_time_s']:.0f} s; wrote {args.out}/slump.json")
