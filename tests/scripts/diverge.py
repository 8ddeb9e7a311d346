# A settling box of our particles with the time step ``--dt-factor`` times the stable one, through the
# scenarios' own settle loop and watchdog (YADE script for tests/test_divergence.py). At a large factor the
# explicit integration diverges; a PyRunner notes the first step whose rms speed is no longer finite or
# beyond the watchdog's limit, so the test can tell how late the watchdog stopped the run.
import sys

from yade import O, geom, pack
import yade

from extrudem.model import hcss, scene
from extrudem import results

out, factor = sys.argv[1], float(sys.argv[2])
core, shell = 2e-3, 0.5e-3
mat = yade.HcssMat(**hcss.contact_parameters(hcss.Rheology(1118.7, 338.8, 139.0), core, shell, density=2300.0))
O.materials.append(mat)
cloud = pack.SpherePack()
cloud.makeCloud((0, 0, 0), (0.03, 0.03, 0.05), rMean=core + shell, num=150, seed=3)
O.bodies.append([hcss.particle(c, r - shell, mat) for c, r in cloud])
O.bodies.append(geom.facetBox((0.015, 0.015, 0.05), (0.015, 0.015, 0.05), wallMask=31))
O.engines, law = hcss.engines(damping=0.2)
O.dt = factor * hcss.critical_timestep(mat, core)
watchdog = scene.Watchdog("diverge")


def note_first_blow_up():
    if not runner.dead and not watchdog.sane(watchdog.rms_speed(O)):
        print(f"first non-physical step {O.iter}", flush=True)
        runner.dead = True


runner = yade.PyRunner(command="note_first_blow_up()", iterPeriod=1)
O.engines = O.engines + [runner]
scene.settle(O, watchdog, tolerance=1e-9, max_time=4000 * O.dt, chunk=scene.CHECK_STEPS)
results.write_json(f"{out}/r.json", {"steps": O.iter, "rms_speed_m_s": watchdog.rms_speed(O)})
