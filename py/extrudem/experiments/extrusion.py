"""Piston extrusion through a 45-degree conical nozzle (paper Secs. 2.4, 3.3.2).

Geometry (z up, outlet at z = 0): a conical nozzle from the outlet radius d/2 at z = 0 to the barrel
radius 25 mm at z = 25 mm - d/2 (45 degrees), the barrel above it; a bottom plane at the outlet holds
the material while it is packed and settles, and is then removed; a piston plane on the material
moves down at a set speed (paper: 15 mm/s in simulation, 20 mm/s in the experiment); a conveyor plane
10 mm below the outlet moves along +x (paper: 20 mm/s in simulation, 5 mm/s in the experiment).

Outputs every 0.1 s (the load cell's sampling): the force on the piston [N], the extruded mass [kg]
(particles below the outlet). The force at t is the load cell's reading: the mean of LOAD_CELL_READS
readings spread evenly over the 0.1 s before t. The DEM force on the piston jumps with every contact
made or lost, so a single step's value is a poor reading (a real load cell's output is filtered too).

Clogging verdict, by mass conservation (``column_state``, ``extrusion_state``): over the run's last second the outflow
is compared with the mass the piston sweeps at the column's own density. At least STEADY_FLOW of it: the nozzle
flows (not clogged). Below NO_FLOW after the piston went JAM_STROKE of the column: jammed (clogged). Anything else:
the run ends while the soft shells still compact the column, and no verdict is given (``clogged`` None, the
clogging observation not predicted), as a force later than the run is not: a longer run is needed
(``--barrel-height``, ``--duration``). Until 2026-12-18 the verdict compared the outflow with the bulk density's
displaced mass, which called a column still compacting clogged or not by where the transient stood.
"""
import math
from dataclasses import dataclass, field

import numpy as np

from extrudem.evidence import continuum
from extrudem.model import hcss, mix as mixes, packing, scene, walls
from extrudem.evidence.observables import LENGTH, Observable
from extrudem.presets import CONVEYOR_SPEED, D_MAX_MM, PISTON_SPEED, check as check_preset
from extrudem.validate import require
from extrudem.experiments import Experiment, Section, scanner, value_at

# Piston extruder (Sec. 2.4)
BARREL_DIAMETER = 0.050  # [m]
BARREL_LENGTH = 0.300    # [m]
BELT_WIDTH = 0.200       # [m], the roller band the filament is laid on
EXTRUSION_RECORD = 60.0  # [s] of force data per test
SMALLEST_NOZZLE = 0.005  # [m]: the narrowest outlet the extrusion scenario builds (below the barrel's 50 mm)
DENSEST_INGREDIENT = 3150.0  # [kg/m3], cement: no mix is denser, so the barrel holds at most this much per m3
NOZZLE_RANGE = (SMALLEST_NOZZLE, BARREL_DIAMETER)  # [m] outlet diameters: the barrel's own excluded

NOZZLES_MM = (15, 20, 25, 30, 35)
# [m] our reading of the size of the spheres the paper's nozzle is made of (it states none): the smallest aggregate
# the model holds, the 2.36 mm sieve (PRESETS' d_cut_mm), so a wall sphere is no larger than any particle's core
NOZZLE_SPHERES_READING = 2.36e-3
CONVEYOR_GAP = 0.010      # [m] below the outlet
SAMPLE_PERIOD = 0.1       # [s], the load cell's interval
LOAD_CELL_READS = 10      # readings averaged into one sample

PRESETS = {
    "test": dict(scale=1.0, d_cut_mm=2.36, barrel_height=0.030, duration=1.2, tolerance=2e-2, fill_time=0.5,
                 checkpoint_every=0.0),
    "quick": dict(scale=1.0, d_cut_mm=2.36, barrel_height=0.060, duration=2.0, tolerance=5e-3, fill_time=1.0,
                  checkpoint_every=0.0),
    "paper": dict(scale=1.0, d_cut_mm=2.36, barrel_height=0.300, duration=15.0, tolerance=1e-5, fill_time=5.0,
                  checkpoint_every=0.5),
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
    progress: dict = None  # the run's loop state while it runs (extrudem.experiments.checkpoint)


def settings_for(preset_name, piston_speed=PISTON_SPEED, conveyor_speed=CONVEYOR_SPEED, barrel_height=0.0,
                 duration=0.0):
    """The preset's settings with the speeds and, where > 0, its barrel height [m] and duration [s] replaced (a
    longer extrusion at a preset's particle settings: its steady state). The stroke, piston speed x duration, must
    stay within 90 % of the column, so that the piston never reaches the nozzle's cone."""
    check_preset(preset_name)
    require("piston_speed", piston_speed, 0 < piston_speed <= 0.2, "in (0, 0.2] m/s")
    require("conveyor_speed", conveyor_speed, 0 <= conveyor_speed <= 0.2, "in [0, 0.2] m/s")
    require("barrel_height", barrel_height, barrel_height == 0 or 0.02 <= barrel_height <= BARREL_LENGTH,
            f"0 (the preset's) or in [0.02, {BARREL_LENGTH:g}] m")
    require("duration", duration, duration == 0 or 0 < duration <= EXTRUSION_RECORD,
            f"0 (the preset's) or in (0, {EXTRUSION_RECORD:g}] s")
    settings = dict(PRESETS[preset_name], piston_speed=piston_speed, conveyor_speed=conveyor_speed)
    settings.update({k: v for k, v in (("barrel_height", barrel_height), ("duration", duration)) if v > 0})
    stroke = piston_speed * settings["duration"]
    require("duration", settings["duration"], stroke <= 0.9 * settings["barrel_height"],
            f"at most {0.9 * settings['barrel_height'] / piston_speed:.3g} s: the stroke {1e3 * stroke:.4g} mm at "
            f"{piston_speed:g} m/s must stay within 90 % of the {1e3 * settings['barrel_height']:.4g} mm barrel")
    return settings


def build(omega, mix_name="M1", nozzle_mm=20, preset_name="test", piston_speed=PISTON_SPEED,
          conveyor_speed=CONVEYOR_SPEED, seed=1, rheology=None, watchdog=None, max_comp_force=None,
          data_dir=None, comp_factor=1.0, checkpoint=None, resumed=None, barrel_height=0.0, duration=0.0,
          nozzle_spheres=0.0, core_ratio=0.0):
    """Barrel, nozzle, bottom plane, conveyor, settled concrete and piston in ``omega``. ``mix_name``:
    a paper mix, a mix of the dataset in ``data_dir``, or a mix.Mix; ``max_comp_force`` [N]: a
    calibrated F_max,comp, or ``comp_factor`` times the von Mises value
    (scene.concrete_material). ``checkpoint``, ``resumed``: as in slump.build (the packing saved as it goes,
    and carried on). ``barrel_height`` [m], ``duration`` [s]: > 0 replace the preset's (``settings_for``).
    ``nozzle_spheres`` [m]: 0, the nozzle's cone made of facets (a smooth wall); > 0, made of fixed spheres of this
    diameter (walls.frustum_spheres: a rough wall, the outlet's diameter kept), as the paper's nozzle is made of
    spheres ("the overlapping of coarse particles and spheres forming the nozzle", Sec. 4.4). The paper gives no
    size; NOZZLE_SPHERES_READING is ours. The barrel stays smooth either way. ``core_ratio``: 0, the model's
    (hcss.CORE_RATIO); > 0, the core's stiffness over the elastic shell's, from the packing on (the paper's cores are
    "high strength and stiffness", its Fig. 4a's force rising "along the y-axis" once the shells are squeezed)."""
    from yade import utils
    low, high = (1e3 * d for d in NOZZLE_RANGE)
    require("nozzle_mm", nozzle_mm, low <= nozzle_mm < high, f"in [{low:g}, {high:g}) mm")
    settings = settings_for(preset_name, piston_speed, conveyor_speed, barrel_height, duration)
    settings["nozzle_spheres"] = check_nozzle_spheres(nozzle_spheres, nozzle_mm * 1e-3)
    settings["core_ratio"] = check_core_ratio(core_ratio)
    watchdog = watchdog or scene.Watchdog(f"extrusion {mix_name} D{nozzle_mm}")
    handle = resumed
    if handle is None:
        mix = mixes.get_mix(mix_name, rheology, data_dir)
        d = nozzle_mm * 1e-3
        R = BARREL_DIAMETER / 2
        z_cone = R - d / 2  # 45 degrees
        nozzle = packing.Frustum(0.0, z_cone, d / 2, R)
        barrel = packing.Frustum(z_cone, z_cone + settings["barrel_height"], R, R)
        region = packing.Stack((nozzle, barrel))
        sizes = mixes.core_sizes(mix, region.volume, settings["d_cut_mm"], scale=settings["scale"], seed=seed)
        material = scene.concrete_material(mix, sizes, max_comp_force, comp_factor, core_ratio=settings["core_ratio"])
        omega.materials.append(material)
        wall_mat = scene.wall_material(omega)
        top = z_cone + 2.5 * settings["barrel_height"] + 0.05  # the walls reach above the RSA cloud
        cone = (walls.frustum_spheres(0.0, z_cone, d / 2, R, nozzle_spheres / 2, wall_mat) if nozzle_spheres > 0
                else walls.frustum_facets(0.0, z_cone, d / 2, R, wall_mat))
        nozzle_ids = omega.bodies.append(cone + walls.frustum_facets(z_cone, top, R, R, wall_mat))
        bottom = omega.bodies.append(utils.wall(0.0, axis=2, sense=1, material=wall_mat))
        conveyor = omega.bodies.append(utils.wall(-CONVEYOR_GAP, axis=2, sense=1, material=wall_mat))
        if nozzle_spheres > 0:  # the wall spheres must not meet the other walls (walls.WALL_MASK)
            for i in list(nozzle_ids) + [bottom, conveyor]:
                omega.bodies[i].mask = walls.WALL_MASK
        handle = Extrusion(scene.Concrete(mix, sizes, material), list(nozzle_ids), bottom, None, conveyor, region, d,
                           settings)
    keep = (lambda: checkpoint.keep(omega, handle, handle.concrete.packing)) if checkpoint else None
    scene.pack(omega, handle.concrete, handle.region, watchdog, handle.settings, seed, extension=2.5, keep=keep)
    pos, rad = scene.positions_and_radii(omega, handle.concrete.ids)
    handle.piston_id = omega.bodies.append(utils.wall(float(np.max(pos[:, 2] + rad)), axis=2, sense=-1,
                                                      material=omega.materials["walls"],
                                                      mask=walls.WALL_MASK if handle.settings["nozzle_spheres"] else 1))
    return handle


def check_core_ratio(value):
    """0 (the model's hcss.CORE_RATIO) or a ratio in hcss.CORE_RATIO_RANGE; returns the ratio the run uses."""
    return hcss.CORE_RATIO if value == 0 else hcss.check_core_ratio(value)


def check_nozzle_spheres(diameter, outlet_diameter):
    """ParameterError unless ``diameter`` [m] is 0 (facets) or in [0.5 mm, the smaller of the smallest core,
    NOZZLE_SPHERES_READING, and a third of the outlet]: a wall sphere no larger than a core leaves no hole a core
    passes, in the layer or where its top ring meets the barrel's facets."""
    high = min(NOZZLE_SPHERES_READING, outlet_diameter / 3)
    require("nozzle_spheres", diameter, diameter == 0 or 0.5e-3 <= diameter <= high + 1e-12,
            f"0 (a facet nozzle) or in [0.5, {1e3 * high:.4g}] mm (the smallest core, 2.36 mm, and at most a third of "
            f"the {1e3 * outlet_diameter:.4g} mm outlet)")
    return diameter


def run(omega, handle, watchdog=None, effects=None, checkpoint=None):
    """Remove the bottom plane, drive the piston and the conveyor, sample every 0.1 s; ``effects``:
    an effects specification (extrudem.model.effects) switched on for the run, after the packing; ``checkpoint``:
    an extrudem.experiments.checkpoint.Checkpoint (default: none), the run resumed from it if it has one."""
    from extrudem.experiments import checkpoint as checkpoints
    from extrudem.model import effects as catalogue
    watchdog = watchdog or scene.Watchdog("extrusion")
    checkpoint = checkpoint or checkpoints.Checkpoint("", 0)
    s, c = handle.settings, handle.concrete
    if checkpoint.begin(omega, handle):  # not resumed: the state of a run that starts
        handle.progress.update(inertial=0.0)
        catalogue.install(omega, effects or {})
        omega.bodies.erase(handle.bottom_id)
        omega.bodies[handle.piston_id].state.vel = (0, 0, -s["piston_speed"])
        omega.bodies[handle.conveyor_id].state.vel = (s["conveyor_speed"], 0, 0)
        handle.samples = []
    p = handle.progress
    t0 = p["t_begin"]
    steps_per_read = max(1, int(round(SAMPLE_PERIOD / LOAD_CELL_READS / omega.dt)))
    core_volume = None
    while omega.time - t0 < s["duration"] - 1e-12:
        reads = []
        for _ in range(LOAD_CELL_READS):
            scene.advance(omega, steps_per_read)
            reads.append(omega.forces.f(handle.piston_id)[2])
        p["inertial"] = max(p["inertial"], scene.inertial_number(omega, c.ids, handle.region.z_top))
        watchdog.check(omega, f"(piston force {omega.forces.f(handle.piston_id)[2]:.3g} N)")
        pos = np.array([omega.bodies[i].state.pos for i in c.ids])
        mass = np.array([omega.bodies[i].state.mass for i in c.ids])
        if core_volume is None:  # the cores' volumes [m3]: rigid, so the column's skeleton is what they fill
            # each body's own shell: the drainage gives every particle its material and moves its radius
            core_volume = 4.0 / 3.0 * math.pi * np.array([omega.bodies[i].shape.radius
                                                          - omega.bodies[i].material.shellThickness for i in c.ids]) ** 3
        p.setdefault("column_cores_m3", []).append(float(np.sum(core_volume[pos[:, 2] >= 0])))
        handle.samples.append((omega.time - t0, float(np.mean(reads)),
                               float(mass[pos[:, 2] < 0].sum())))
        p.setdefault("nozzle_load", []).append(nozzle_load(omega, handle))
        p.setdefault("piston_z", []).append(float(omega.bodies[handle.piston_id].state.pos[2]))
        p.setdefault("mass_kg", float(mass.sum()))
        checkpoint.keep(omega, handle)
    inertial = p["inertial"]
    t, force, extruded = map(np.array, zip(*handle.samples))
    load = p.get("nozzle_load", [])
    piston_z = p.get("piston_z", [])
    column = {}
    if len(piston_z) == len(t) == len(p.get("column_cores_m3", [])):  # not if resumed from a checkpoint made before
        column = column_state(t, extruded, np.array(piston_z), p["mass_kg"], handle.outlet_diameter, s["piston_speed"])
        column["core_fraction"] = (np.array(p["column_cores_m3"]) / column_volume(np.array(piston_z),
                                                                                  handle.outlet_diameter)).tolist()
        start = piston_z[0] + s["piston_speed"] * t[0]  # the piston's height when it set off
        column.update(extrusion_state(column["outflow_over_swept"], column["compaction_rate_per_s"],
                                      (start - piston_z[-1]) / start))
    state = column.get("state", "unknown")
    filament = filament_geometry(omega, c.ids)
    drained = sum(getattr(e, "drainedVolume", 0.0) for e in catalogue.law_of(omega).effects)  # 0 with the drainage off
    return {
        "drained_paste_m3": float(drained), "shell_over_start_quantiles": drained_shells(omega, c.ids),
        "outlet_diameter_m": handle.outlet_diameter,
        "ratio_a": handle.outlet_diameter / (D_MAX_MM * 1e-3),
        "time_s": t.tolist(), "piston_force_N": force.tolist(), "extruded_mass_kg": extruded.tolist(),
        "clogged": {"flowing": False, "jammed": True}.get(state),
        "force_rate_N_per_s": force_rate(t, force), **filament, **column,
        "nozzle_core_load_share": [x[0] for x in load], "nozzle_contacts": [x[1] for x in load],
        "nozzle_core_contacts": [x[2] for x in load],
        "particles": len(c.ids), "porosity": c.porosity, "pfc_porosity": c.pfc_porosity,
        "porosity_reached": c.porosity_reached, "fill_height_m": c.fill_height, "shell_thickness_m": c.sizes.shell_thickness,
        "max_inertial_number": inertial, "density_scaling": c.density_scaling,
        "time_step_s": omega.dt, "wall_time_s": checkpoint.finish(handle),
    }


SHELL_QUANTILES = (0.0, 0.05, 0.5, 0.95, 1.0)


def drained_shells(omega, ids):
    """The particles' shells over their shells when the drainage started, at SHELL_QUANTILES (min, 5 %, median,
    95 %, max): whether the paste spread evenly or gathered in a few particles. [] without drainage."""
    from extrudem.model import effects
    starts = [getattr(e, "startShells", []) for e in effects.law_of(omega).effects]
    starts = next((s for s in starts if len(s)), [])
    if not starts:
        return []
    ratios = [omega.bodies[i].material.shellThickness / starts[i] for i in ids if i < len(starts) and starts[i] > 0]
    return np.quantile(ratios, SHELL_QUANTILES).tolist() if ratios else []


def column_volume(z, outlet_diameter):
    """[m3] inside the nozzle's cone and the barrel from the outlet (z = 0) up to height z [m]."""
    R, r = BARREL_DIAMETER / 2, outlet_diameter / 2
    z_cone = R - r  # 45 degrees
    h = np.minimum(z, z_cone)
    top = r + h  # the cone's radius at h
    return math.pi * h / 3 * (r * r + r * top + top * top) + math.pi * R * R * np.maximum(z - z_cone, 0.0)


STATE_WINDOW = 1.0  # [s] the run's end the state is read over: 10 load-cell samples


def column_state(t, extruded, piston_z, mass, outlet_diameter, piston_speed, window=STATE_WINDOW):
    """Where the extrusion is, by mass conservation: the column between the outlet and the piston holds the mass not
    yet extruded, so its mean density [kg/m3] is (mass - extruded) / its volume; a steady state has a constant one,
    its outflow then equal to the mass the piston sweeps at that density, density x barrel area x piston speed.
    Over the run's last ``window`` [s]: the outflow's ratio to that swept mass (1 in a steady state, 0 in a jam or
    while the column compacts) and the column's relative compaction rate [1/s] (0 in a steady state).
    The soft shells let the column compact far more than a real concrete does (at `paper` M1 D20 by about 40 %
    before it flows, docs/comparison.md), so a short run ends inside that transient."""
    t, extruded, piston_z = map(np.asarray, (t, extruded, piston_z))
    density = (mass - extruded) / column_volume(piston_z, outlet_diameter)
    outflow, rate = flow_over_window(t, extruded, density, piston_speed, window)
    return {"column_density_kg_m3": density.tolist(), "outflow_over_swept": outflow, "compaction_rate_per_s": rate}


def flow_over_window(t, extruded, density, piston_speed, window=STATE_WINDOW):
    """(the outflow over the mass the piston sweeps at the column's density, the column's relative compaction rate
    [1/s]) over the series' last ``window`` [s]; (None, None) with fewer than 2 samples there."""
    t, extruded, density = map(np.asarray, (t, extruded, density))
    late = t >= t[-1] - window - 1e-9
    if late.sum() < 2:
        return None, None
    outflow = np.polyfit(t[late], extruded[late], 1)[0]
    swept = np.mean(density[late]) * math.pi * (BARREL_DIAMETER / 2) ** 2 * piston_speed
    rate = np.polyfit(t[late], density[late], 1)[0] / np.mean(density[late])
    return float(outflow / swept), float(rate)


def force_rate(t, force, window=STATE_WINDOW):
    """[N/s] the piston force's trend over the run's last ``window`` [s], the window its state is read over: about 0
    on a plateau (a steady flow), rising in a jam; None with fewer than 2 samples there."""
    t, force = np.asarray(t), np.asarray(force)
    late = t >= t[-1] - window - 1e-9
    return float(np.polyfit(t[late], force[late], 1)[0]) if late.sum() >= 2 else None


STEADY_FLOW = 0.9      # outflow over the swept mass at or above which a column flows steadily
NO_FLOW = 0.1          # below which nothing comes out
JAM_STROKE = 0.65      # the share of the column the piston must have travelled before no outflow is a jam: every
#                        flowing run measured reached the swept mass by 61 % (docs/resolution.md), and a column that
#                        let nothing out by 65 % holds its mass in 35 % of its volume, where those flowing runs held
#                        it in half. Below the paper's own stroke (225 mm of a column that may stand a little above
#                        the barrel's 300 mm: 69.9 % at M1 D15, its fill 321.8 mm), so its set-up can name a jam;
#                        until session 35, 0.8, which it never reached


def extrusion_state(outflow_over_swept, compaction_rate, stroke_fraction):
    """What the run's end is, in words: ``flowing`` (a steady state: the outflow at least STEADY_FLOW of the mass the
    piston sweeps), ``jammed`` (below NO_FLOW after the piston travelled JAM_STROKE of the column) or
    ``compacting`` (the run ends in the soft shells' transient: no verdict on clogging can be read from it)."""
    if outflow_over_swept is None:
        return {"state": "unknown", "why": "too few samples at the run's end"}
    numbers = (f"outflow {outflow_over_swept:.2f} of the mass the piston sweeps, the column compacting at "
               f"{100 * compaction_rate:.1f} %/s, the piston through {100 * stroke_fraction:.0f} % of the column")
    if outflow_over_swept >= STEADY_FLOW:
        return {"state": "flowing", "why": numbers}
    if outflow_over_swept < NO_FLOW and stroke_fraction >= JAM_STROKE:
        return {"state": "jammed", "why": numbers}
    return {"state": "compacting", "why": numbers}


def nozzle_load(omega, handle):
    """How the nozzle's cone carries its load now: (share of the normal contact force carried by contacts whose
    cores touch, the shells between them squeezed through (overlap >= the contact's coreOverlap), [-]; the
    contacts; those of them). Contacts at a wall count, so an arch's abutments do. A jam carries the piston's
    load on the aggregate skeleton, a flow on the paste; this is what tells the two apart beside the outflow."""
    import yade
    z_cone = BARREL_DIAMETER / 2 - handle.outlet_diameter / 2
    total = cores = 0.0
    n = n_cores = 0
    for contact in omega.interactions:
        phys = contact.phys
        if not isinstance(phys, yade.HcssPhys) or not 0.0 <= contact.geom.contactPoint[2] <= z_cone:
            continue
        f = phys.normalForce.norm()
        total += f
        n += 1
        if phys.prevOverlap >= phys.coreOverlap:
            cores += f
            n_cores += 1
    return (cores / total if total > 0 else 0.0), n, n_cores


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


# --- the extrusion in the registry: what a dataset may hold of it, and how a run predicts it --------------

_RECORD = (0.0, EXTRUSION_RECORD)
_BARREL_MASS = DENSEST_INGREDIENT * math.pi * BARREL_DIAMETER ** 2 / 4 * BARREL_LENGTH


class ExtrusionTest(Experiment):
    """Piston extrusion through a 45-degree nozzle (paper Secs. 2.4, 3.3.2): piston force and extruded mass
    against time, the clogging verdict, the filament's width. One run per (mix, nozzle [mm]); the model's
    ``nozzles`` are extruded for every mix of the dataset besides its own."""
    name = "extrusion"
    observables = (
        Observable("extrusion_force", "extrusion", {"N": 1.0, "kN": 1e3}, 0.0, math.inf, "a piston pushes",
                   nozzle=NOZZLE_RANGE, times=_RECORD, written=("N", 2)),
        Observable("extruded_mass", "extrusion", {"kg": 1.0, "g": 1e-3}, 0.0, _BARREL_MASS,
                   "from nothing to a full 50 x 300 mm barrel of the densest ingredient", nozzle=NOZZLE_RANGE,
                   times=_RECORD, written=("g", 2)),
        Observable("clogging", "extrusion", {"flag": 1.0}, 0.0, 1.0, "clogged: 1, not: 0", nozzle=NOZZLE_RANGE,
                   flag=True),
        Observable("filament_width", "extrusion", LENGTH, 0.0, BELT_WIDTH, "above nothing, at most the 200 mm belt",
                   open_low=True, nozzle=NOZZLE_RANGE),
    )
    presets = PRESETS
    estimate_s = {"test": 22, "quick": 50, "paper": 4600}  # [s], as the slump's (experiments/slump.py)
    script = "extrude.py"
    result_file = "extrusion.json"
    # The synthetic design (extrudem.diagnosis.synth): (mix, nozzle mm) sampled at times [s]; M1's extrusions cost twice
    # those of M3 at `test` (46 s against 18 s).
    synthetic = {"test": dict(runs=(("M2", 30), ("M3", 25)), times=(0.4, 0.8, 1.2)),
                 "quick": dict(runs=(("M2", 30), ("M3", 25)), times=(0.5, 1.0, 1.5, 2.0)),
                 "paper": dict(runs=(("M1", 20), ("M2", 25), ("M3", 30)), times=(3.0, 6.0, 9.0, 12.0, 15.0))}

    def runs(self, observations, model):
        keys = {(o.mix, d) for o in observations for d in model.nozzles}
        for o in observations:
            if o.experiment in self.observable_names:
                require(f"nozzle of a {o.experiment} observation of {o.mix}", o.nozzle, o.nozzle == o.nozzle, "stated")
                keys.add(self.key(o))
        return keys

    def key(self, o):
        return (o.mix, int(round(o.nozzle * 1e3)))

    def folder(self, key):
        return f"extrude-{key[0]}-D{key[1]}"

    def arguments(self, key, model):
        return (["--nozzle", key[1], "--piston-speed", model.piston_speed, "--conveyor-speed", model.conveyor_speed]
                + (["--nozzle-spheres", model.nozzle_spheres] if model.nozzle_spheres else []))

    def predict(self, o, r):
        if o.experiment == "clogging":
            if r["clogged"] is None:  # the run ended inside the column's compaction: no verdict (module doc)
                return None, (f"no verdict: the run ends {r.get('state', 'before a steady state')} "
                              f"({r.get('why', 'no column state in this run')}); a longer run (preset) is needed")
            return float(r["clogged"]), f"{r['state']}: {r['why']}"
        if o.experiment == "filament_width":
            w = r["filament_mean_width_m"]
            return (None, "filament too short to measure") if w is None else (w, "")
        series = r["piston_force_N"] if o.experiment == "extrusion_force" else r["extruded_mass_kg"]
        if math.isnan(o.time):
            return float(np.max(series)), "largest over the run"
        end = r["time_s"][-1]
        if o.time > end + 1e-9:  # never extrapolated: the run's last force is no steady state (docs/comparison.md)
            return None, f"the run ends at {end:.1f} s, before {o.time:g} s: a longer run (preset) is needed"
        return value_at(r["time_s"], series, o.time), ""

    def continuum(self, name, mix, time=math.nan, nozzle=math.nan, piston_speed=PISTON_SPEED):
        """Benbow-Bridgwater's steady piston force (extrudem.evidence.continuum.extrusion_force) for the force."""
        if name != "extrusion_force" or math.isnan(nozzle):
            return math.nan
        return continuum.extrusion_force(mix.rheology.dynamic_yield_stress, mix.rheology.plastic_viscosity, nozzle,
                                         piston_speed=piston_speed)

    def design(self, preset):
        from extrudem.evidence.data import Observation
        d = self.synthetic[check_preset(preset)]
        out = []
        for mix, nozzle in d["runs"]:
            out += [Observation("extrusion_force", mix, nozzle * 1e-3, t, math.nan, math.nan, "", "", "")
                    for t in d["times"]]
            out.append(Observation("extruded_mass", mix, nozzle * 1e-3, d["times"][-1], math.nan, math.nan, "", "", ""))
        return out

    def report(self, ctx):
        return [Section("Extrusion force", lambda path: _force_figure(ctx, path), "force.png"),
                Section("Filament width", lambda path: _width_figure(ctx, path), "width.png"),
                Section("Clogging", lambda path: _clogging_figure(ctx, path), "clogging.png"),
                Section("Extrusion: DEM beside Benbow&ndash;Bridgwater", table=beside_continuum(self, ctx),
                        csv="extrusion")]


def _ratio(d_mm):
    return d_mm / D_MAX_MM


def beside_continuum(experiment, ctx):
    import pandas as pd
    speed = getattr(ctx.model, "piston_speed", PISTON_SPEED)
    rows = []
    for (mix, d), r in sorted(ctx.results.items()):
        rows.append({"mix": mix, "nozzle_mm": d, "ratio": _ratio(d), "dem_final_force_N": r["piston_force_N"][-1],
                     "dem_max_force_N": max(r["piston_force_N"]), "clogged": r["clogged"],
                     "benbow_bridgwater_N": experiment.continuum("extrusion_force", ctx.mixes[mix], nozzle=d * 1e-3,
                                                                 piston_speed=speed),
                     "filament_mean_width_mm": None if r["filament_mean_width_m"] is None
                     else 1e3 * r["filament_mean_width_m"]})
    return pd.DataFrame(rows)


def _force_figure(ctx, path):
    """Force against time per nozzle, one panel per mix."""
    from extrudem.evidence.report import pyplot, save
    plt = pyplot()
    names = sorted(ctx.mixes)
    fig, axes = plt.subplots(1, len(names), figsize=(4 * len(names), 3.4), squeeze=False)
    for ax, m in zip(axes[0], names):
        for (mix, d), r in sorted(ctx.results.items()):
            if mix == m:
                ax.plot(r["time_s"], r["piston_force_N"], label=f"D{d} (ratio {_ratio(d):.1f})")
        for o in ctx.observations:
            if o.experiment == "extrusion_force" and o.mix == m:
                t = o.time if o.time == o.time else 0.0
                ax.plot([t], [o.value], "k^" if o.bound == "lower" else "ko", ms=7)
        for o in ctx.reference:
            if o.experiment == "extrusion_force" and o.mix == m and o.value == o.value:
                ax.plot([o.time], [o.value], "s", color="tab:orange", ms=6)
        ax.set_title(m)
        ax.set_xlabel("time [s]")
        ax.set_yscale("symlog", linthresh=1.0)
    axes[0][0].set_ylabel("piston force [N]")
    axes[0][0].set_title(f"{names[0]}  (black: measured, orange: paper's DEM)", fontsize=9)
    axes[0][0].legend(fontsize=7)
    save(fig, path)


def _width_figure(ctx, path):
    """Filament width against the nozzle ratio."""
    from extrudem.evidence.report import pyplot, save
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(5, 3.4))
    for m in sorted(ctx.mixes):
        pts = sorted((_ratio(d), r["filament_mean_width_m"]) for (mix, d), r in ctx.results.items()
                     if mix == m and r["filament_mean_width_m"] is not None)
        if pts:
            ax.plot(*zip(*[(a, 1e3 * w) for a, w in pts]), "o-", label=f"{m} DEM")
    for o in ctx.observations:
        if o.experiment == "filament_width":
            ax.plot([_ratio(o.nozzle * 1e3)], [o.value * 1e3], "k^" if o.bound == "lower" else "kx", ms=8)
    ax.set_xlabel("nozzle ratio D / d_max")
    ax.set_ylabel("filament width [mm]  (kx: measured)")
    ax.legend(fontsize=7)
    save(fig, path)


def _clogging_figure(ctx, path):
    """Clogging map: nozzle ratio x fineness modulus."""
    from extrudem.evidence.report import pyplot, save
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(5, 3.4))
    for (mix, d), r in ctx.results.items():
        colour = {True: "tab:red", False: "tab:green"}.get(r["clogged"], "tab:grey")
        ax.scatter([_ratio(d)], [ctx.mixes[mix].fineness_modulus], s=160, c=colour, alpha=0.6)
    for o in ctx.observations:
        if o.experiment == "clogging":
            ax.scatter([_ratio(o.nozzle * 1e3)], [ctx.mixes[o.mix].fineness_modulus], s=40,
                       marker="x" if o.value else "+", c="k")
    ax.set_xlabel("nozzle ratio D / d_max")
    ax.set_ylabel("fineness modulus")
    ax.set_title("DEM: red jammed, green flowing, grey still compacting (no verdict); measured: x clogged, "
                 "+ flowing", fontsize=7)
    save(fig, path)


EXPERIMENT = ExtrusionTest()
