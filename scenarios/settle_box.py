# Settle a box of hard-core/soft-shell concrete particles under gravity (YADE script).
#
#   bin/yade-extrudem -n -x scenarios/settle_box.py --out results/demo [--particles 400]
#
# Physical check written with the result: at rest, the vertical forces of all walls
# together carry the particles' weight (static equilibrium), whatever the contact law.
import argparse
import sys
import time

import numpy as np
from yade import O, geom, pack, utils
import yade

from extrudem.model import hcss, scene
from extrudem import results
from extrudem.validate import require

parser = argparse.ArgumentParser(prog="settle_box.py")
parser.add_argument("--out", required=True, help="result folder")
parser.add_argument("--particles", type=int, default=400)
parser.add_argument("--seed", type=int, default=1)
args = parser.parse_args(sys.argv[1:])
require("--particles", args.particles, 10 <= args.particles <= 20000, "in [10, 20000]")

# Mix M1's rheology (paper Table 2), 2 mm cores with 0.5 mm paste shells.
core, shell = 2e-3, 0.5e-3
rheology = hcss.Rheology(1118.7, 338.8, 139.0)
mat = O.materials.append(yade.HcssMat(label="concrete",
                                      **hcss.contact_parameters(rheology, core, shell, density=2300.0)))
wall_mat = O.materials.append(yade.FrictMat(label="wall", density=7800.0))

side = 0.04
cloud = pack.SpherePack()
height = 0.04 * max(1.0, args.particles / 150.0)
n = cloud.makeCloud((0, 0, 0), (side, side, height), rMean=core + shell, rRelFuzz=0.0,
                    num=args.particles, seed=args.seed)
material = O.materials[mat]
ids = O.bodies.append([hcss.particle(c, r - shell, material) for c, r in cloud])
walls = O.bodies.append(geom.facetBox((side / 2, side / 2, height), (side / 2, side / 2, height),
                                      wallMask=31, material=O.materials[wall_mat]))

O.engines, law = hcss.engines(damping=0.2)
O.dt = hcss.critical_timestep(material, core)

start = time.time()
while True:
    scene.advance(O, 500)
    unbalanced = utils.unbalancedForce()
    kinetic = utils.kineticEnergy()
    if not (np.isfinite(unbalanced) and np.isfinite(kinetic)):
        raise SystemExit(f"settle_box: the run blew up at t={O.time:.4g} s (unbalanced force {unbalanced}, "
                         f"kinetic energy {kinetic}); reduce the time step")
    if (O.time > 0.2 and unbalanced < 0.01) or O.time > 3.0:
        break

weight = sum(O.bodies[i].state.mass for i in ids) * 9.81
wall_force = sum(O.forces.f(i)[2] for i in walls)  # forces of the particles on the walls
phys = [i.phys for i in O.interactions if isinstance(i.phys, yade.HcssPhys)]
stages = {}
for p in phys:
    stages[p.stageName()] = stages.get(p.stageName(), 0) + 1
result = {
    "scenario": "settle_box",
    "yade_version": yade.config.version,
    "particles": len(ids),
    "time_step_s": O.dt,
    "simulated_time_s": O.time,
    "steps": O.iter,
    "wall_time_s": time.time() - start,
    "unbalanced_force": unbalanced,
    "weight_N": weight,
    "wall_vertical_force_N": -wall_force,
    "equilibrium_ratio": -wall_force / weight,
    "contacts": len(phys),
    "contact_stages": stages,
}
results.write_json(f"{args.out}/result.json", result)
print(f"settle_box: {len(ids)} particles at rest after {O.time:.3f} s ({O.iter} steps, "
      f"{result['wall_time_s']:.1f} s); walls carry {result['equilibrium_ratio']:.4f} of the weight; "
      f"wrote {args.out}/result.json")
