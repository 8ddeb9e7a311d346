# Where a run's time goes: YADE's per-engine timing of a slump or an extrusion, and particle-steps per second.
#
#   bin/yade-extrudem -j1 -n -x bench/scene_cost.py --scenario slump --preset quick [--test-time 1.0]
#   bin/yade-extrudem -j2 -n -x bench/scene_cost.py --scenario extrusion --preset paper --nozzle 20
#       [--packings /tmp/bench-packings] [--json out.json]
#
# Builds the scene as the scenario script does (from the packing cache --packings when it holds it: the
# packing is timed once, as wall time, and then reused), switches on O.timingEnabled and runs the real test
# phase (slump.run / extrusion.run) cut to --test-time simulated seconds (0: the preset's full test). Reports
# every engine's share (YADE's execTime; InteractionLoop holds geometry, physics and the law), the Python
# work between the chunks of steps (watchdog, shape, inertial number, load cell: wrapped and timed), what is
# left (the O.step() loop and the sampling inline in run()), and particles x steps / wall seconds.
import argparse
import sys
import time
from types import SimpleNamespace

from yade import O
import yade
import yade.timing

from extrudem.experiments import extrusion, scenario_io, slump
from extrudem.model import scene

parser = argparse.ArgumentParser(prog="scene_cost.py")
parser.add_argument("--scenario", choices=("slump", "extrusion"), default="slump")
parser.add_argument("--preset", choices=("test", "quick", "paper"), default="quick")
parser.add_argument("--mix", default="M1")
parser.add_argument("--nozzle", type=int, default=20, help="outlet diameter [mm] (extrusion)")
parser.add_argument("--seed", type=int, default=1)
parser.add_argument("--comp-factor", type=float, default=17.3,
                    help="F_max,comp factor (default: the calibrated `quick` value of M1)")
parser.add_argument("--test-time", type=float, default=1.0, help="simulated seconds of the test phase; 0: all")
parser.add_argument("--packings", default="/tmp/extrudem-bench-packings")
parser.add_argument("--verlet", type=float, default=0.0,
                    help="the collider's verletDist as a fraction of the smallest radius (0: as the scene has it)")
parser.add_argument("--json", help="write the figures here")
args = parser.parse_args(sys.argv[1:])

# What the Python side does between chunks of steps, wrapped so that its time is counted.
python_time = {}


def timed(owner, name, label):
    original = getattr(owner, name)

    def wrapper(*a, **kw):
        t0 = time.perf_counter()
        try:
            return original(*a, **kw)
        finally:
            calls, seconds = python_time.get(label, (0, 0.0))
            python_time[label] = (calls + 1, seconds + time.perf_counter() - t0)
    setattr(owner, name, wrapper)


timed(scene.Watchdog, "check", "watchdog (rms speed, progress)")
timed(scene, "inertial_number", "inertial number")
timed(slump, "shape", "slump shape (history)")
from yade import utils
timed(utils, "unbalancedForce", "unbalanced force (settling)")

key = SimpleNamespace(mix=args.mix, preset=args.preset, seed=args.seed, comp_factor=args.comp_factor,
                      nozzle=args.nozzle if args.scenario == "extrusion" else 0, data_dir=None)
t_build = time.time()
if args.scenario == "slump":
    build = lambda: slump.build(O, args.mix, args.preset, seed=args.seed, comp_factor=args.comp_factor)
else:
    build = lambda: extrusion.build(O, args.mix, args.nozzle, args.preset, seed=args.seed, comp_factor=args.comp_factor)
handle = scenario_io.packed(O, f"bench-{args.scenario}", SimpleNamespace(packings=args.packings, **vars(key)), build)
build_s = time.time() - t_build
python_time.clear()  # the packing's settle calls are not the test phase

if args.test_time > 0:
    if args.scenario == "slump":
        handle.settings.update(lift_time=min(args.test_time, handle.settings["lift_time"]), flow_time=0.0)
    else:
        handle.settings["duration"] = min(args.test_time, handle.settings["duration"])
particles = len(handle.concrete.ids)
if args.verlet:
    collider = next(e for e in O.engines if isinstance(e, yade.InsertionSortCollider))
    collider.verletDist = -args.verlet
O.timingEnabled = True
yade.timing.reset()
step0, t0 = O.iter, time.time()
(slump.run if args.scenario == "slump" else extrusion.run)(O, handle)
wall = time.time() - t0
steps = O.iter - step0

rows = [(e.label or type(e).__name__, e.execCount, e.execTime * 1e-9) for e in O.engines]
engines_s = sum(r[2] for r in rows)
python_s = sum(s for c, s in python_time.values())
rows += [(f"Python: {label}", c, s) for label, (c, s) in python_time.items()]
rows.append(("rest (O.step loop, inline sampling)", -1, max(wall - engines_s - python_s, 0.0)))
figures = dict(scenario=args.scenario, preset=args.preset, mix=args.mix, nozzle_mm=key.nozzle, threads=O.numThreads,
               particles=particles, steps=steps, dt_s=O.dt, wall_s=wall, build_s=build_s,
               particle_steps_per_s=particles * steps / wall,
               interaction_loop_particle_steps_per_s=particles * steps / max(
                   sum(r[2] for r in rows if r[0] == "InteractionLoop"), 1e-12),
               interactions=len([i for i in O.interactions if i.isReal]),
               rows=[dict(name=n, count=c, seconds=s, share=s / wall) for n, c, s in rows])
print(f"\n{args.scenario} {args.mix} {args.preset}" + (f" D{key.nozzle}" if key.nozzle else "")
      + f": {particles} particles, {steps} steps (dt {O.dt:.3g} s), {O.numThreads} thread(s), "
      f"{wall:.1f} s wall (packing/loading {build_s:.0f} s)")
print(f"{'engine':42s} {'calls':>8s} {'seconds':>9s} {'share':>7s}")
for r in figures["rows"]:
    print(f"{r['name']:42s} {r['count'] if r['count'] >= 0 else '':>8} {r['seconds']:9.2f} {100 * r['share']:6.1f}%")
print(f"particle-steps/s: {figures['particle_steps_per_s']:.3g} "
      f"(InteractionLoop alone: {figures['interaction_loop_particle_steps_per_s']:.3g}); "
      f"{figures['interactions']} interactions at the end")
if args.json:
    from extrudem.results import write_json
    write_json(args.json, figures)
sys.exit(0)
