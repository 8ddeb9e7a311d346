# Cost per interaction of Law2_ScGeom_HcssPhys_HardCoreSoftShell against YADE's
# Law2_ScGeom_FrictPhys_CundallStrack on the same packing, in the same run (YADE script).
#
#   bin/yade-extrudem -n -x bench/law_cost.py [--side 12] [--steps 300] [--repeats 3]
#   valgrind --tool=callgrind bin/yade-extrudem ... bench/law_cost.py --steps 50 --repeats 1
#       then: callgrind_annotate --inclusive=yes callgrind.out.* | grep '::go('
#
# The packing: a jittered cubic lattice of overlapping spheres (every sphere has ~6 contacts),
# all bodies held still, so both laws evaluate identical geometry at every step; what differs
# is only the contact law. Reports InteractionLoop time per interaction and step, and the ratio.
import argparse
import sys
import time

import numpy as np
from yade import O
import yade

from extrudem.model import hcss

parser = argparse.ArgumentParser(prog="law_cost.py")
parser.add_argument("--side", type=int, default=12, help="particles per lattice edge")
parser.add_argument("--steps", type=int, default=300)
parser.add_argument("--repeats", type=int, default=3)
parser.add_argument("--json", help="write the figures here")
args = parser.parse_args(sys.argv[1:])

core, shell = 2e-3, 0.5e-3
radius = core + shell
spacing = 2 * radius - 0.2e-3  # shells overlap by 0.2 mm
rng = np.random.default_rng(7)
centers = [tuple(np.array((i, j, k)) * spacing + rng.uniform(-2e-5, 2e-5, 3))
           for i in range(args.side) for j in range(args.side) for k in range(args.side)]


def scene(law_name):
    O.reset()
    if law_name == "hcss":
        mat = yade.HcssMat(**hcss.contact_parameters(hcss.Rheology(1118.7, 338.8, 139.0), core, shell, 2300.0))
        engines, _ = hcss.engines(gravity=(0, 0, 0))
        dt = hcss.critical_timestep(mat, core)
    else:
        mat = yade.FrictMat(young=1e7, density=2300.0)
        engines = [yade.ForceResetter(), yade.InsertionSortCollider([yade.Bo1_Sphere_Aabb()]),
                   yade.InteractionLoop([yade.Ig2_Sphere_Sphere_ScGeom()], [yade.Ip2_FrictMat_FrictMat_FrictPhys()],
                                        [yade.Law2_ScGeom_FrictPhys_CundallStrack()]),
                   yade.NewtonIntegrator(gravity=(0, 0, 0))]
        dt = 1e-6
    O.materials.append(mat)
    O.bodies.append([yade.utils.sphere(c, radius, material=mat, fixed=True) for c in centers])
    O.engines = engines
    O.dt = dt
    O.run(5, True)  # create the interactions before timing
    return next(e for e in O.engines if isinstance(e, yade.InteractionLoop))


def cost(law_name):
    loop = scene(law_name)
    n = sum(1 for i in O.interactions if i.isReal)
    O.timingEnabled = True
    loop.execTime = 0
    t0 = time.perf_counter()
    O.run(args.steps, True)
    wall = time.perf_counter() - t0
    per = loop.execTime * 1e-9 / (n * args.steps)
    return per, n, wall


results = {"hcss": [], "cundall": []}
for r in range(args.repeats):  # alternate, so drifts of the machine hit both alike
    for name in ("cundall", "hcss"):
        per, n, wall = cost(name)
        results[name].append(per)
        print(f"{name:8s} repeat {r}: {per * 1e9:8.1f} ns per interaction and step ({n} interactions)")
best = {k: min(v) for k, v in results.items()}
ratio = best["hcss"] / best["cundall"]
print(f"InteractionLoop cost per interaction: hcss {best['hcss'] * 1e9:.1f} ns, "
      f"CundallStrack {best['cundall'] * 1e9:.1f} ns, ratio {ratio:.2f} (target <= 1.3)")
if args.json:
    from extrudem import results as res
    res.write_json(args.json, {"ns_per_interaction_step": {k: v * 1e9 for k, v in best.items()},
                               "ratio": ratio, "interactions": n, "steps": args.steps})
