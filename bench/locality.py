# Does the order of the bodies in memory set the price of an interaction? The same packing rebuilt twice, its
# particles added in their packing order (RSA: largest first, anywhere) or in the order of a Morton (Z-order)
# curve through their positions, then the same steps timed (YADE script).
#
#   bin/yade-extrudem -j1 -n -x bench/locality.py PACKING.yade.gz [--steps 600] [--warm 200]
#
# PACKING: a scene saved by the packing cache (scenario_io.packed; bench/scene_cost.py leaves its own in
# /tmp/extrudem-bench-packings). In both, the particles are erased and appended anew (walls kept), so both start
# without interactions: contacts and bridges form again in the --warm steps, and the next --steps are timed.
import argparse
import sys
import time

import numpy as np
from yade import O, utils
import yade
import yade.timing

from extrudem.model import hcss, packing

parser = argparse.ArgumentParser(prog="locality.py")
parser.add_argument("packing")
parser.add_argument("--steps", type=int, default=600)
parser.add_argument("--warm", type=int, default=200)
args = parser.parse_args(sys.argv[1:])

O.load(args.packing)
dt = O.dt
spheres = [b for b in O.bodies if b is not None and isinstance(b.shape, yade.Sphere)]
others = [b for b in O.bodies if b is not None and not isinstance(b.shape, yade.Sphere)]
rows = [(tuple(b.state.pos), b.shape.radius, b.material.label) for b in spheres]
print(f"{len(spheres)} particles, {len(others)} walls and facets")


def rebuild(order):
    """The packing again, its particles erased and appended anew in ``order`` (walls and facets kept)."""
    O.load(args.packing)
    for b in spheres:
        O.bodies.erase(b.id)
    O.interactions.clear()
    O.bodies.append([utils.sphere(rows[k][0], rows[k][1], material=rows[k][2]) for k in order])
    O.engines, _ = hcss.engines()
    O.dt = dt


results = {}
for name, order in (("packing order", np.arange(len(rows))), ("Morton order", packing.morton_order([r[0] for r in rows]))):
    rebuild(order)
    for _ in range(args.warm):
        O.step()
    O.timingEnabled = True
    yade.timing.reset()
    t0 = time.time()
    for _ in range(args.steps):
        O.step()
    wall = time.time() - t0
    loop = next(e for e in O.engines if isinstance(e, yade.InteractionLoop)).execTime * 1e-9
    n = len(O.interactions)
    real = sum(1 for i in O.interactions if i.isReal)
    results[name] = loop
    print(f"{name:14s}: {wall:6.2f} s wall, InteractionLoop {loop:6.2f} s, {n} interactions ({real} real), "
          f"{1e9 * loop / args.steps / n:5.0f} ns per interaction and step, "
          f"{len(rows) * args.steps / wall:.3g} particle-steps/s")
print(f"InteractionLoop, packing order / Morton order: {results['packing order'] / results['Morton order']:.2f}")
sys.exit(0)
