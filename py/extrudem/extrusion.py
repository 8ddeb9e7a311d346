"""Piston extrusion through a 45-degree conical nozzle (paper Secs. 2.4, 3.3.2).

Geometry (z up, outlet at z = 0): a conical nozzle from the outlet radius d/2 at z = 0 to the barrel
radius 25 mm at z = 25 mm - d/2 (45 degrees), the barrel above it; a bottom plane at the outlet holds
the material while it is packed and settles, and is then removed; a piston plane on the material
moves down at a set speed (paper: 15 mm/s in simulation, 20 mm/s in the experiment); a conveyor plane
10 mm below the outlet moves along +x (paper: 20 mm/s in simulation, 5 mm/s in the experiment).

Outputs every 0.1 s (the load cell's sampling): the force on the piston [N], the extruded mass [kg]
(particles below the outlet). The force at t is the load cell's reading: the mean of LOAD_CELL_READS
readings spread evenly over the 0.1 s before t. The DEM force on the piston jumps with every contact
made or lost, so a single step's value is a poor reading (a real load cell's output is filtered too). Clogging verdict, stated criterion: over the last ``window`` of the
run the outflow is below ``flow_fraction`` of the flow the piston displaces (bulk density x barrel
area x piston speed) while the piston force grows.
"""
import math
import time
from dataclasses import dataclass, field

import numpy as np

from . import mix as mixes
from . import packing, scanner, scene, walls
from .observables import BARREL_DIAMETER, NOZZLE_RANGE  # [m], Sec. 2.4
from .validate import require

NOZZLES_MM = (15, 20, 25, 30, 35)
CONVEYOR_GAP = 0.010      # [m] below the outlet
SAMPLE_PERIOD = 0.1       # [s], the load cell's interval
LOAD_CELL_READS = 10      # readings averaged into one sample

PRESETS = {
    "test": dict(scale=1.0, d_cut_mm=2.36, barrel_height=0.030, duration=1.2, tolerance=2e-2, fill_time=0.5),
    "quick": dict(scale=1.0, d_cut_mm=2.36, barrel_height=0.060, duration=2.0, tolerance=5e-3, fill_time=1.0),
    "paper": dict(scale=1.0, d_cut_mm=2.36, barrel_height=0.300, duration=15.0, tolerance=1e-5, fill_time=5.0),
}


@dataclass
class Extrusion:
    concrete: scene.Concrete
    nozzle_ids: list
    bottom_id: int
    piston_id: int
    conveyor_id: int
    region: object
    outlet_diameter: float
    settings: dict
    samples: list = field(default_factory=list)


def build(omega, mix_name="M1", nozzle_mm=20, preset_name="test", piston_speed=0.015, conveyor_speed=0.020,
          seed=1, rheology=None, watchdog=None, max_comp_force=None, data_dir=None,
          comp_factor=1.0):
    """Barrel, nozzle, bottom plane, conveyor, settled concrete and piston in ``omega``. ``mix_name``:
    a paper mix, a mix of the dataset in ``data_dir``, or a mix.Mix; ``max_comp_force`` [N]: a
    calibrated F_max,comp, or ``comp_factor`` times the von Mises value
    (scene.concrete_material)."""
    from yade import utils
    require("preset", preset_name, preset_name in PRESETS, f"one of {sorted(PRESETS)}")
    low, high = (1e3 * d for d in NOZZLE_RANGE)
    require("nozzle_mm", nozzle_mm, low <= nozzle_mm < high, f"in [{low:g}, {high:g}) mm")
    require("piston_speed", piston_speed, 0 < piston_speed <= 0.2, "in (0, 0.2] m/s")
    require("conveyor_speed", conveyor_speed, 0 <= conveyor_speed <= 0.2, "in [0, 0.2] m/s")
    settings = dict(PRESETS[preset_name], piston_speed=piston_speed, conveyor_speed=conveyor_speed)
    mix = mixes.get_mix(mix_name, rheology, data_dir)
    d = nozzle_mm * 1e-3
    R = BARREL_DIAMETER / 2
    z_cone = R - d / 2  # 45 degrees
    nozzle = packing.Frustum(0.0, z_cone, d / 2, R)
    barrel = packing.Frustum(z_cone, z_cone + settings["barrel_height"], R, R)
    region = packing.Stack((nozzle, barrel))
    sizes = mixes.core_sizes(mix, region.volume, settings["d_cut_mm"], scale=settings["scale"], seed=seed)
    material = scene.concrete_material(mix, sizes, max_comp_force, comp_factor)
    omega.materials.append(material)
    wall_mat = scene.wall_material(omega)
    top = z_cone + 2.5 * settings["barrel_height"] + 0.05  # the walls reach above the RSA cloud
    nozzle_ids = omega.bodies.append(walls.frustum_facets(0.0, z_cone, d / 2, R, wall_mat)
                                     + walls.frustum_facets(z_cone, top, R, R, wall_mat))
    bottom = omega.bodies.append(utils.wall(0.0, axis=2, sense=1, material=wall_mat))
    conveyor = omega.bodies.append(utils.wall(-CONVEYOR_GAP, axis=2, sense=1, material=wall_mat))
    concrete = scene.Concrete(mix, sizes, material)
    scene.pack(omega, concrete, region, watchdog or scene.Watchdog(f"extrusion {mix_name} D{nozzle_mm}"), settings,
               seed, extension=2.5)
    pos, rad = scene.positions_and_radii(omega, concrete.ids)
    piston = omega.bodies.append(utils.wall(float(np.max(pos[:, 2] + rad)), axis=2, sense=-1, material=wall_mat))
    return Extrusion(concrete, list(nozzle_ids), bottom, piston, conveyor, region, d, settings)


def run(omega, handle, watchdog=None, effects=None):
    """Remove the bottom plane, drive the piston and the conveyor, sample every 0.1 s; ``effects``:
    an effects specification (extrudem.effects) switched on for the run, after the packing."""
    from . import effects as catalogue
    watchdog = watchdog or scene.Watchdog("extrusion")
    catalogue.install(omega, effects or {})
    s, c = handle.settings, handle.concrete
    omega.bodies.erase(handle.bottom_id)
    piston, conveyor = omega.bodies[handle.piston_id], omega.bodies[handle.conveyor_id]
    piston.state.vel = (0, 0, -s["piston_speed"])
    conveyor.state.vel = (s["conveyor_speed"], 0, 0)
    t0, wall0 = omega.time, time.time()
    steps_per_read = max(1, int(round(SAMPLE_PERIOD / LOAD_CELL_READS / omega.dt)))
    handle.samples = []
    inertial = 0.0
    while omega.time - t0 < s["duration"] - 1e-12:
        reads = []
        for _ in range(LOAD_CELL_READS):
            scene.advance(omega, steps_per_read)
            reads.append(omega.forces.f(handle.piston_id)[2])
        inertial = max(inertial, scene.inertial_number(omega, c.ids, handle.region.z_top))
        watchdog.check(omega, f"(piston force {omega.forces.f(handle.piston_id)[2]:.3g} N)")
        pos = np.array([omega.bodies[i].state.pos for i in c.ids])
        mass = np.array([omega.bodies[i].state.mass for i in c.ids])
        handle.samples.append((omega.time - t0, float(np.mean(reads)),
                               float(mass[pos[:, 2] < 0].sum())))
    t, force, extruded = map(np.array, zip(*handle.samples))
    verdict = clogging(t, force, extruded, c.mix.density, s["piston_speed"])
    filament = filament_geometry(omega, c.ids)
    return {
        "outlet_diameter_m": handle.outlet_diameter,
        "ratio_a": handle.outlet_diameter / (mixes.D_MAX_MM * 1e-3),
        "time_s": t.tolist(), "piston_force_N": force.tolist(), "extruded_mass_kg": extruded.tolist(),
        "clogged": verdict["clogged"], "clogging": verdict, **filament,
        "particles": len(c.ids), "porosity": c.porosity, "pfc_porosity": c.pfc_porosity,
        "porosity_reached": c.porosity_reached, "fill_height_m": c.fill_height, "shell_thickness_m": c.sizes.shell_thickness,
        "max_inertial_number": inertial, "density_scaling": 1.0,
        "time_step_s": omega.dt, "wall_time_s": time.time() - wall0,
    }


def filament_geometry(omega, ids):
    """The scanner on the particles below the outlet: width profile, mean width, middle cross-section."""
    profile, width = scanner.scan(omega, ids, z_max=0.0)
    below = [omega.bodies[i] for i in ids if omega.bodies[i].state.pos[2] < 0.0]
    section = {"area": 0.0, "width": 0.0, "height": 0.0}
    if below:
        pos = np.array([b.state.pos for b in below])
        rad = np.array([b.shape.radius for b in below])
        middle = 0.5 * (np.min(pos[:, 0]) + np.max(pos[:, 0]))
        section = scanner.section_contour(pos, rad, middle)
        section.pop("edges")
    return {"filament_mean_width_m": width, "width_profile": [[s.center, s.width] for s in profile],
            "middle_section": section}


def clogging(t, force, extruded, bulk_density, piston_speed, window=0.5, flow_fraction=0.1):
    """The verdict of the module doc, with the numbers it rests on."""
    t, force, extruded = map(np.asarray, (t, force, extruded))
    late = t >= t[-1] * (1 - window)
    displaced = bulk_density * math.pi * (BARREL_DIAMETER / 2) ** 2 * piston_speed  # [kg/s]
    outflow = np.polyfit(t[late], extruded[late], 1)[0] if late.sum() >= 2 else 0.0
    force_slope = np.polyfit(t[late], force[late], 1)[0] if late.sum() >= 2 else 0.0
    return {"clogged": bool(outflow < flow_fraction * displaced and force_slope > 0),
            "outflow_kg_per_s": float(outflow), "displaced_kg_per_s": float(displaced),
            "force_slope_N_per_s": float(force_slope), "window_fraction": window, "flow_fraction": flow_fraction}
