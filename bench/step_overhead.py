# What a call of O.run(n, True) costs beyond its n steps, against scene.advance (O.step() in a loop).
#
#   bin/yade-extrudem -n -x bench/step_overhead.py [--calls 50]
#
# A scene of five free spheres (a step costs a few microseconds), so what is timed is the call itself.
# Our scenario loops run in chunks of 30-500 steps between readings; a late return adds to every chunk.
import argparse
import sys
import time

from yade import O, utils
import yade

from extrudem.model import scene

parser = argparse.ArgumentParser(prog="step_overhead.py")
parser.add_argument("--calls", type=int, default=50)
args = parser.parse_args(sys.argv[1:])

O.bodies.append([utils.sphere((0.01 * i, 0, 0), 0.004) for i in range(5)])
O.engines = [yade.ForceResetter(), yade.InsertionSortCollider([yade.Bo1_Sphere_Aabb()]),
             yade.InteractionLoop([yade.Ig2_Sphere_Sphere_ScGeom()], [yade.Ip2_FrictMat_FrictMat_FrictPhys()],
                                  [yade.Law2_ScGeom_FrictPhys_CundallStrack()]),
             yade.NewtonIntegrator()]
O.dt = 1e-5
for steps in (1, 100, 500):
    for name, call in (("O.run(n, True)", lambda: O.run(steps, True)), ("scene.advance", lambda: scene.advance(O, steps))):
        t0 = time.time()
        for _ in range(args.calls):
            call()
        print(f"{name:15s} n = {steps:3d}: {1e3 * (time.time() - t0) / args.calls:7.2f} ms per call")
sys.exit(0)
