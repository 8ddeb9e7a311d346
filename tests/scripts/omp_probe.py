# A settling box run for a fixed number of steps; writes positions and contact forces (YADE script).
import json
import sys

from yade import O, geom, pack
import yade

from extrudem.model import hcss

out = sys.argv[1]
core, shell = 2e-3, 0.5e-3
mat = yade.HcssMat(**hcss.contact_parameters(hcss.Rheology(1118.7, 338.8, 139.0), core, shell, density=2300.0))
O.materials.append(mat)
cloud = pack.SpherePack()
cloud.makeCloud((0, 0, 0), (0.03, 0.03, 0.05), rMean=core + shell, num=150, seed=3)
O.bodies.append([hcss.particle(c, r - shell, mat) for c, r in cloud])
O.bodies.append(geom.facetBox((0.015, 0.015, 0.05), (0.015, 0.015, 0.05), wallMask=31))
O.engines, law = hcss.engines(damping=0.2, effects=[yade.HcssRollingResistance(), yade.HcssIncompressibility()])
O.dt = hcss.critical_timestep(mat, core)
O.run(3000, True)
json.dump({"threads": yade.O.numThreads,
           "pos": [list(b.state.pos) for b in O.bodies],
           "forces": sorted([i.id1, i.id2, i.phys.normalForce.norm()] for i in O.interactions),
           "pressures": list(law.effects[1].pressure)},
          open(out, "w"))
