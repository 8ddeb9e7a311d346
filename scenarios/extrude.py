# Piston extrusion through a 45-degree nozzle onto a conveyor (paper Secs. 2.4, 3.3.2), as a YADE script.
#
#   bin/yade-extrudem -n -x scenarios/extrude.py --mix M1 --nozzle 20 --preset quick --out results/extrude-M1-D20
#   bin/yade-extrudem-batch nozzles.table scenarios/extrude.py   (columns: mix nozzle preset seed out vtk
#   piston_speed conveyor_speed data comp_factor effects packings; strings quoted: 'M1')
#
# --data, --comp-factor, --effects, --packings, --checkpoint-every: as in slump.py. --barrel-height H [m],
# --duration T [s]: the preset's barrel and run length replaced (a longer run at the preset's particles, to reach the
# steady state; the stroke must stay within 90 % of the barrel), its other settings kept. --nozzle-spheres D [m]: the
# nozzle's cone made of fixed spheres of diameter D, a rough wall, as the paper's (0: facets, a smooth one).
# --core-ratio R: the core's stiffness R times the elastic shell's, from the packing on (0: the model's 10); the
# time step shortens as 1 / sqrt(R).
# Writes OUT/extrusion.json (clogging verdict and its numbers, run data) and OUT/force.csv
# (time [s], piston force [N], extruded mass [kg], every 0.1 s).
import sys

from yade import O

from extrudem import presets, results
from extrudem.experiments import checkpoint, extrusion, scenario_io

args = scenario_io.arguments("extrude.py", dict(mix="M1", nozzle=20, preset="test", seed=1, out="results/extrude", vtk=0,
                                                piston_speed=presets.PISTON_SPEED,
                                                conveyor_speed=presets.CONVEYOR_SPEED, checkpoint_every=-1.0,
                                                barrel_height=0.0, duration=0.0, nozzle_spheres=0.0, core_ratio=0.0),
                              sys.argv[1:])
if scenario_io.finished(args.out, "extrusion.json"):
    print(f"extrude: {args.out}/extrusion.json exists; nothing to do")
    checkpoint.Checkpoint(args.out, 0).clear()  # a run killed between its result and its clean-up
    sys.exit(0)
saves = scenario_io.checkpoints(args, extrusion.PRESETS[presets.check(args.preset)]["checkpoint_every"])
handle = scenario_io.resumed_or_packed(O, "extrude", args, saves, lambda resumed: extrusion.build(
    O, args.mix, args.nozzle, args.preset, piston_speed=args.piston_speed, conveyor_speed=args.conveyor_speed,
    seed=args.seed, data_dir=args.data_dir, comp_factor=args.comp_factor, checkpoint=saves, resumed=resumed,
    barrel_height=args.barrel_height, duration=args.duration, nozzle_spheres=args.nozzle_spheres,
    core_ratio=args.core_ratio))
result = extrusion.run(O, handle, effects=args.effect_spec, checkpoint=saves)
result.update(mix=args.mix, nozzle_mm=args.nozzle, preset=args.preset, seed=args.seed, comp_factor=args.comp_factor,
              max_comp_force_N=handle.concrete.material.maxCompForce, effects=args.effects, units="SI (m, kg, s, N)",
              barrel_height_m=handle.settings["barrel_height"], duration_s=handle.settings["duration"],
              nozzle_spheres_m=handle.settings["nozzle_spheres"],
              core_ratio=handle.settings["core_ratio"],
              **saves.provenance())
scenario_io.write_csv(f"{args.out}/force.csv", ["time_s", "piston_force_N", "extruded_mass_kg"],
                      zip(result["time_s"], result["piston_force_N"], result["extruded_mass_kg"]))
results.write_json(f"{args.out}/extrusion.json", result)
saves.clear()
print(f"extrude {args.mix} D{args.nozzle} ({args.preset}): final piston force {result['piston_force_N'][-1]:.2f} N, "
      f"extruded {1e3 * result['extruded_mass_kg'][-1]:.1f} g, {result.get('state', '?')} ({result.get('why', '')}), "
      f"clogged={result['clogged']}, "
      f"{result['wall_time_s']:.0f} s; wrote {args.out}/extrusion.json")
