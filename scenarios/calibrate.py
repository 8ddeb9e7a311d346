# The paper's slump calibration of F_max,comp (Sec. 3.3.1, Eq. 5), as a YADE script.
#
#   bin/yade-extrudem -n -x scenarios/calibrate.py --mix M1 --preset quick --out results/calibration-M1
#
# Packs the slump cone with the starting F_max,comp (von Mises: sqrt(3) tau_0 pi R^2), takes the
# normal contact forces against height, finds the height where Eq. 5's stress in the specimen equals
# the dynamic yield stress, and averages the largest forces of the 10 mm band there (10 mm x the
# preset's coarse-graining factor). Writes
# OUT/calibration.json: F_max,comp [N], the factor over the starting value (what other scenarios and
# presets take as --comp-factor), the yield height [m], the band profile; OUT/contact_forces.csv: height [m] and
# normal force [N] of every contact of the packing (the paper's Fig. 7). --checkpoint-every S: the packing saved
# every S simulated seconds into OUT, a rerun resumes it (as in slump.py; -1: the preset's, 0.5 s at `paper`).
# --scale F: the coarse-graining factor instead of the preset's (1: real sizes, up to 6; a resolution study), the
# preset's other settings kept.
import sys

from yade import O

from extrudem import results
from extrudem.experiments import calibration, checkpoint, scenario_io, slump

args = scenario_io.arguments("calibrate.py", dict(mix="M1", preset="test", seed=1, out="results/calibration",
                                                                checkpoint_every=-1.0, scale=0.0), sys.argv[1:])
if scenario_io.finished(args.out, "calibration.json"):
    print(f"calibrate: {args.out}/calibration.json exists; nothing to do")
    checkpoint.Checkpoint(args.out, 0).clear()  # a run killed between its result and its clean-up
    sys.exit(0)
saves = scenario_io.checkpoints(args, slump.preset(args.preset, args.scale)["checkpoint_every"])
handle = slump.build(O, args.mix, args.preset, seed=args.seed, data_dir=args.data_dir, comp_factor=args.comp_factor,
                     checkpoint=saves, resumed=saves.resume(O), scale=args.scale)
c = handle.concrete
specimen = handle.region.below(c.fill_height)
forces = handle.forces_before_lift
# the paper's 10 mm band, widened with the coarse-graining so that a band holds as many contacts
band = 0.010 * c.sizes.scale
result = calibration.calibrate(c.mix, lambda mix: (forces[:, 0], forces[:, 1]), band=band, height=specimen.z_top,
                               r_bottom=specimen.r_bottom, r_top=specimen.r_top)
start = c.material.maxCompForce
result.update(mix=args.mix, preset=args.preset, seed=args.seed, starting_force_N=start,
              comp_factor=args.comp_factor * result["max_comp_force_N"] / start,
              specimen_height_m=specimen.z_top, band_m=band, scale=c.sizes.scale, pfc_porosity=c.pfc_porosity, particles=len(c.ids),
              density_kg_m3=c.mix.density, units="SI (m, kg, s, N)", **saves.provenance())
scenario_io.write_csv(f"{args.out}/contact_forces.csv", ["height_m", "normal_force_N"], forces)
results.write_json(f"{args.out}/calibration.json", result)
saves.clear()
print(f"calibrate {args.mix} ({args.preset}): yield height {result['yield_height_m']:.3f} m, F_max,comp "
      f"{result['max_comp_force_N']:.4g} N = {result['comp_factor']:.3g} x the starting value; wrote {args.out}/calibration.json")
