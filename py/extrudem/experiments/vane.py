"""The vane shear test: the static yield stress from the peak torque of a four-bladed vane turned slowly
in a cup of concrete (the stress-growth test of printing labs; the torque-to-stress relation of ASTM D4648
and Nguyen & Boger, J. Rheol. 27 (1983) 321).

Rig (z up, the axis along z): a cylindrical cup of inner diameter ``CUP_DIAMETER`` 80 mm filled to
``FILL_HEIGHT`` 80 mm; a vane of diameter D = 40 mm and height H = 40 mm, its blades from the axis to D/2,
its lower edge 20 mm above the floor and its upper edge 20 mm below the surface (immersed: both ends shear).
The cup is twice the vane wide, the usual minimum for a wall that does not take part. The blades are
thin YADE facets, fixed bodies turned by a RotationEngine at ``ANGULAR_SPEED`` 0.2 rad/s (about 2 rpm, the
slow end of a stress-growth test) through ``ROTATION`` 1 rad: the blade tips then travel 20 mm, two to
four particle diameters (a paste peaks within a few degrees; a coarse-grained packing needs its grains to
rearrange: at 0.3 rad no `test` run had peaked); the shaft is not modelled (its torque is not part of ASTM D4648's
relation either).

Departures and choices, stated: the concrete is packed in the cup without the vane, then the vane is
"inserted" by removing every particle its blades cut (a real insertion pushes them aside) and the
material rests for the preset's settling time before the rotation starts; the particles removed are
reported (``particles_removed_by_vane``). The torque [N m] about the axis is the blades' moment from YADE's
force container (``utils.sumTorques``), read as a load cell: the mean of ``READS`` readings spread over
each 0.01 rad of rotation; the same moment summed from the blades' contacts (contact point x force) is
checked against it at every sample (``torque_check_relative``).

Result (SI): the torque against the rotation angle, the peak torque T_max [N m] and the vane yield stress
tau = T_max / K with K = pi D^2 H / 2 + pi D^3 / 6 [m^3] (uniform stress on the cylinder the blades sweep
and on its two ends), ``peak_reached``: the torque peaked within the run (else the largest torque of the
run, a lower bound) when the peak comes before ``PEAK_BEFORE`` of the rotation. The continuum estimate is the mix's static yield stress: a yield-stress fluid reads
its own on the vane.
"""
import math
import time
from dataclasses import dataclass

import numpy as np

from extrudem.model import mix as mixes, packing, scene, walls
from extrudem.evidence.observables import STRESS, Observable
from extrudem.presets import check as check_preset
from extrudem.experiments import Experiment, Section

CUP_DIAMETER = 0.080   # [m]
FILL_HEIGHT = 0.080    # [m]
VANE_DIAMETER = 0.040  # [m] D
VANE_HEIGHT = 0.040    # [m] H
VANE_BOTTOM = 0.020    # [m] above the cup's floor
BLADES = 4
ANGULAR_SPEED = 0.2    # [rad/s]
ROTATION = 1.0         # [rad]
SAMPLE_ANGLE = 0.01    # [rad] between torque samples
READS = 10             # readings averaged into one sample
PEAK_BEFORE = 0.8      # a peak counts when it comes before this fraction of the rotation (the run then shows the fall)

# Resolution presets: coarse-graining factor on the particle sizes, the packing's settling tolerance (mean
# unbalanced-force ratio; the paper's 1e-5) and time caps [s of simulated time]; rest: after the vane's insertion.
PRESETS = {
    "test": dict(scale=2.0, d_cut_mm=2.36, tolerance=2e-2, fill_time=0.5, rest_time=0.2),
    "quick": dict(scale=1.5, d_cut_mm=2.36, tolerance=5e-3, fill_time=1.0, rest_time=0.5),
    "paper": dict(scale=1.0, d_cut_mm=2.36, tolerance=1e-5, fill_time=5.0, rest_time=1.0),
}


def stress_factor(diameter=VANE_DIAMETER, height=VANE_HEIGHT):
    """K [m^3] in tau = T / K: the side pi D^2 H / 2 and both ends pi D^3 / 6 at a uniform stress."""
    return math.pi * diameter ** 2 * height / 2 + math.pi * diameter ** 3 / 6


@dataclass
class Vane:
    """Handle of a vane scene."""
    concrete: scene.Concrete
    blade_ids: list
    region: packing.Frustum
    settings: dict
    removed: int = 0


def blade_corners(angle, z0=VANE_BOTTOM, radius=VANE_DIAMETER / 2, height=VANE_HEIGHT):
    """The four corners of the blade at ``angle`` [rad]: from the axis to ``radius``, from z0 to z0 + height."""
    c, s = math.cos(angle), math.sin(angle)
    return [(0.0, 0.0, z0), (radius * c, radius * s, z0), (radius * c, radius * s, z0 + height), (0.0, 0.0, z0 + height)]


def cut_by_blades(pos, rad, blades=BLADES, z0=VANE_BOTTOM, radius=VANE_DIAMETER / 2, height=VANE_HEIGHT):
    """Boolean mask of the spheres (centres ``pos`` (n, 3), radii ``rad``) that a blade's rectangle cuts."""
    pos, rad = np.atleast_2d(pos), np.asarray(rad, float)
    hit = np.zeros(len(rad), bool)
    for k in range(blades):
        a = 2 * math.pi * k / blades
        along = np.array((math.cos(a), math.sin(a), 0.0))
        u = np.clip(pos @ along, 0.0, radius)            # nearest point of the rectangle: along the blade
        w = np.clip(pos[:, 2], z0, z0 + height)          # and up it
        nearest = u[:, None] * along + w[:, None] * np.array((0, 0, 1.0))
        hit |= np.linalg.norm(pos - nearest, axis=1) < rad
    return hit


def build(omega, mix_name="M1", preset_name="test", seed=1, rheology=None, watchdog=None, max_comp_force=None,
          data_dir=None, comp_factor=1.0):
    """Cup, settled concrete and the inserted vane in ``omega`` (module doc); arguments as extrusion.build."""
    settings = dict(PRESETS[check_preset(preset_name)])
    mix = mixes.get_mix(mix_name, rheology, data_dir)
    R = CUP_DIAMETER / 2
    region = packing.Frustum(0.0, FILL_HEIGHT, R, R)
    sizes = mixes.core_sizes(mix, region.volume, settings["d_cut_mm"], scale=settings["scale"], seed=seed)
    material = scene.concrete_material(mix, sizes, max_comp_force, comp_factor)
    omega.materials.append(material)
    wall_mat = scene.wall_material(omega)
    from yade import utils
    omega.bodies.append(walls.frustum_facets(0.0, 2.5 * FILL_HEIGHT + 0.05, R, R, wall_mat))
    omega.bodies.append(utils.wall(0.0, axis=2, sense=1, material=wall_mat))
    concrete = scene.Concrete(mix, sizes, material)
    watchdog = watchdog or scene.Watchdog(f"vane {mix_name}")
    scene.pack(omega, concrete, region, watchdog, settings, seed, extension=2.5)
    pos, rad = scene.positions_and_radii(omega, concrete.ids)
    cut = cut_by_blades(pos, rad)
    for i in np.asarray(concrete.ids)[cut]:
        omega.bodies.erase(int(i))
    concrete.ids = [i for i, c in zip(concrete.ids, cut) if not c]
    blades = []
    for k in range(BLADES):
        p = blade_corners(2 * math.pi * k / BLADES)
        blades += omega.bodies.append([utils.facet([p[0], p[1], p[2]], material=wall_mat),
                                       utils.facet([p[0], p[2], p[3]], material=wall_mat)])
    handle = Vane(concrete, list(blades), region, settings, removed=int(cut.sum()))
    omega.engines[-1].damping = 0.3  # the rest after the insertion is part of the packing, as its settling
    scene.settle(omega, watchdog, settings["tolerance"], settings["rest_time"])
    omega.engines[-1].damping = 0.0
    return handle


def contact_torque(omega, ids, axis_point=(0.0, 0.0, 0.0)):
    """The z moment [N m] on the bodies ``ids`` summed from their contacts: (contact point - axis) x force."""
    import yade
    ids, total = set(ids), 0.0
    for i in omega.interactions:
        if not i.isReal or not isinstance(i.phys, yade.HcssPhys):
            continue
        if i.id1 in ids or i.id2 in ids:
            # the law applies -normalForce - shear to id1 and the opposite to id2
            f = -(i.phys.normalForce + i.phys.shearForce)
            f = f if i.id1 in ids else -f
            r = i.geom.contactPoint - yade.Vector3(*axis_point)
            total += r[0] * f[1] - r[1] * f[0]
    return total


def run(omega, handle, watchdog=None, effects=None):
    """Turn the vane through ROTATION at ANGULAR_SPEED and read the torque (module doc)."""
    import yade
    from yade import utils

    from extrudem.model import effects as catalogue
    watchdog = watchdog or scene.Watchdog("vane")
    catalogue.install(omega, effects or {})
    c = handle.concrete
    engine = yade.RotationEngine(ids=handle.blade_ids, rotationAxis=(0, 0, 1), angularVelocity=ANGULAR_SPEED,
                                 rotateAroundZero=True, zeroPoint=(0, 0, 0))
    omega.engines = omega.engines[:-1] + [engine, omega.engines[-1]]
    steps_per_read = max(1, int(round(SAMPLE_ANGLE / ANGULAR_SPEED / READS / omega.dt)))
    t0, wall0 = omega.time, time.time()
    samples, worst, inertial = [], 0.0, 0.0
    while ANGULAR_SPEED * (omega.time - t0) < ROTATION - 1e-12:
        reads = []
        for _ in range(READS):
            scene.advance(omega, steps_per_read)
            reads.append(utils.sumTorques(handle.blade_ids, (0, 0, 1), (0, 0, 0)))
        direct = contact_torque(omega, handle.blade_ids)
        worst = max(worst, abs(direct - reads[-1]) / max(abs(reads[-1]), 1e-30))
        inertial = max(inertial, scene.inertial_number(omega, c.ids, FILL_HEIGHT))
        watchdog.check(omega, f"(torque {reads[-1]:.3g} N m)")
        samples.append((ANGULAR_SPEED * (omega.time - t0), float(np.mean(reads))))
    angle, torque = map(np.array, zip(*samples))
    # the vane turns the material against the blades' leading faces: the torque resists, about -z
    resisting = -torque
    k = int(np.argmax(resisting))
    peak = float(resisting[k])
    return {
        "angle_rad": angle.tolist(), "torque_Nm": resisting.tolist(),
        "peak_torque_Nm": peak, "peak_angle_rad": float(angle[k]),
        "peak_reached": bool(angle[k] <= PEAK_BEFORE * ROTATION),
        "vane_yield_stress_Pa": peak / stress_factor(),
        "stress_factor_m3": stress_factor(), "vane_diameter_m": VANE_DIAMETER, "vane_height_m": VANE_HEIGHT,
        "angular_speed_rad_s": ANGULAR_SPEED, "torque_check_relative": worst,
        "particles": len(c.ids), "particles_removed_by_vane": handle.removed, "porosity": c.porosity,
        "pfc_porosity": c.pfc_porosity, "porosity_reached": c.porosity_reached, "fill_height_m": c.fill_height,
        "density_scaling": c.density_scaling,
        "shell_thickness_m": c.sizes.shell_thickness, "scale": c.sizes.scale, "max_inertial_number": inertial,
        "time_step_s": omega.dt, "wall_time_s": time.time() - wall0,
    }


# --- the vane test in the registry ----------------------------------------------------------------------

class VaneTest(Experiment):
    """Static yield stress from a vane's peak torque (module doc); one run per mix."""
    name = "vane"
    observables = (Observable("vane_yield_stress", "vane", STRESS, 0.0, math.inf, "a yield stress is positive",
                              open_low=True, written=("Pa", 1)),)
    presets = PRESETS
    # [s] one run at one thread, packing included, on the 2-core machine: `test` 24 s and `quick` 74 s measured
    # (M1, docs/experiments.md); `paper` a guess from ~3.4x the particles of `quick` at a smaller step
    estimate_s = {"test": 25, "quick": 75, "paper": 3600}
    script = "vane.py"
    result_file = "vane.json"

    def predict(self, o, r):
        return r["vane_yield_stress_Pa"], "" if r["peak_reached"] else "no peak within the rotation: a lower bound"

    def continuum(self, name, mix, time=math.nan, nozzle=math.nan):
        return mix.rheology.static_yield_stress

    def report(self, ctx):
        return [Section("Vane yield stress", lambda path: _bars(self, ctx, path), "vane.png", _table(self, ctx), "vane")]


def _table(experiment, ctx):
    import pandas as pd
    rows = [{"mix": mix, "peak_torque_Nm": r["peak_torque_Nm"], "peak_angle_rad": r["peak_angle_rad"],
             "peak_reached": r["peak_reached"], "dem_yield_stress_Pa": r["vane_yield_stress_Pa"],
             "rheometer_static_yield_stress_Pa": experiment.continuum("vane_yield_stress", ctx.mixes[mix])}
            for (mix,), r in sorted(ctx.results.items())]
    return pd.DataFrame(rows)


def _bars(experiment, ctx, path):
    from extrudem.evidence.report import pyplot, save
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(5, 3.4))
    names = sorted(ctx.mixes)
    x = np.arange(len(names))
    measured = {o.mix: o.value for o in ctx.observations if o.experiment == "vane_yield_stress"}
    dem = {mix: r["vane_yield_stress_Pa"] for (mix,), r in ctx.results.items()}
    for k, (label, values, colour) in enumerate([
            ("measured", [measured.get(m, np.nan) for m in names], "k"),
            ("extrudem DEM", [dem.get(m, np.nan) for m in names], "tab:blue"),
            ("rheometer static yield stress", [experiment.continuum("", ctx.mixes[m]) for m in names], "tab:gray")]):
        ax.bar(x + 0.25 * (k - 1), values, 0.25, label=label, color=colour)
    ax.set_xticks(x, names)
    ax.set_ylabel("vane yield stress [Pa]")
    ax.legend(fontsize=7)
    save(fig, path)


EXPERIMENT = VaneTest()
