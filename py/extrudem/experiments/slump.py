"""The slump test (paper Secs. 2.2, 3.3.1): ASTM C143 cone, lifted at 0.06 m/s for 5 s, flow until rest.

``build()`` adds the base, the cone and the concrete to YADE's ``O`` and returns a handle;
``run()`` lifts the cone, lets the concrete flow and returns the measurements (SI units):

* slump [m]: as ASTM C143 measures it, the cone's height (300 mm) minus the highest point of the
  concrete (max of z + r). The specimen fills the cone to its top (scene.adjust_porosity), its particles'
  centres at most at 300 mm, so before the lift a particle may stand up to its radius above the rim and the
  slump read then is that much below zero;
* slump flow [m]: mean of the spread's diameters along x and y, each taken between the 0.5th and
  99.5th percentiles of the particles' outer extents (so that one stray particle does not count);
* the normal contact forces against height in the filled cone before lifting, for the calibration;
* the slump and the slump flow against time from the start of the lift to the test's end (a video of the test),
  after every 500 steps while the cone rises (0.12 s at `test`, 0.08 s at `quick`) and every 200 as the concrete flows
  on. At `test` the early slump follows the paste's rate dependence smoothly where the final one switches between
  two states.

The test ends, after the lift, at the first of: the preset's unbalanced-force ratio, its time cap, or the shape at
rest (``at_rest``: slump and slump flow each moved less than ``REST_MM`` over the last ``REST_WINDOW_S``). The
paper settles to 1e-5 while it packs and gives its test no end beyond the 5 s lift; the shape's rest is our reading
(docs/resolution.md, rule Z), which spares the `paper` test hours of a shape that no longer moves.
"""
import math
from dataclasses import dataclass, field

import numpy as np

from extrudem.evidence import continuum
from extrudem.model import mix as mixes, packing, scene, walls
from extrudem.evidence.observables import LENGTH, Observable
from extrudem.presets import check as check_preset
from extrudem.validate import require
from extrudem.experiments import Experiment, Section, value_at

# ASTM C143 slump cone [m] (Sec. 2.2)
CONE = {"top_diameter": 0.100, "bottom_diameter": 0.200, "height": 0.300}
CONE_VOLUME = math.pi * CONE["height"] / 12 * (CONE["top_diameter"] ** 2 + CONE["top_diameter"] * CONE["bottom_diameter"]
                                               + CONE["bottom_diameter"] ** 2)  # [m3], 5.50 L
THINNEST_LAYER = 0.001  # [m]: no concrete spreads thinner; bounds the slump flow by the cone's volume
SLUMP_TEST_TIME = 150.0  # [s] after the lift starts: ASTM C143 completes the test within 2 1/2 minutes
LIFT_SPEED = 0.06  # [m/s], paper Sec. 3.3.1
LIFT_TIME = 5.0    # [s]
REST_WINDOW_S = 0.5  # [s] of simulated time after the lift over which a shape at rest moves less than REST_MM
REST_MM = 1.0  # [mm] in slump and in slump flow; ASTM C143 reads the slump to 5 mm

# Resolution presets: coarse-graining factor on all sizes, settling tolerance (mean unbalanced-force
# ratio; paper 1e-5), time caps [s of simulated time], checkpoints every [s of simulated time] (extrudem.experiments.checkpoint;
# 0: none).
PRESETS = {
    "test": dict(scale=4.0, d_cut_mm=2.36, tolerance=2e-2, fill_time=0.6, flow_time=1.5, lift_time=LIFT_TIME,
                 checkpoint_every=0.0),
    "quick": dict(scale=3.0, d_cut_mm=2.36, tolerance=5e-3, fill_time=1.0, flow_time=3.0, lift_time=LIFT_TIME,
                  checkpoint_every=0.0),
    "paper": dict(scale=1.0, d_cut_mm=2.36, tolerance=1e-5, fill_time=5.0, flow_time=10.0, lift_time=LIFT_TIME,
                  checkpoint_every=0.5),
}


# A resolution study's coarse-graining factors between the presets' (issue 15): 1 the real sizes, 6 about 130 particles
# in the cone (fewer hold no force chain to calibrate on)
SCALE_RANGE = (1.0, 6.0)


def preset(name, scale=None):
    """The preset's settings; ``scale``: its coarse-graining factor replaced (None or 0: the preset's own), every
    other setting kept."""
    settings = dict(PRESETS[check_preset(name)])
    if scale:
        low, high = SCALE_RANGE
        require("scale", scale, low <= scale <= high,
                f"{low:g} to {high:g} (1: real sizes; 0 or none: the preset's {settings['scale']:g})")
        settings["scale"] = float(scale)
    return settings


@dataclass
class Slump:
    """Handle of a slump scene."""
    concrete: scene.Concrete
    cone_ids: list
    base_id: int
    region: packing.Frustum
    settings: dict
    progress: dict = None  # the test's loop state while it runs (extrudem.experiments.checkpoint)
    forces_before_lift: np.ndarray = field(default_factory=lambda: np.empty((0, 2)))


def build(omega, mix_name="M1", preset_name="test", seed=1, rheology=None, max_comp_force=None,
          material_overrides=None, watchdog=None, data_dir=None, comp_factor=1.0, checkpoint=None, resumed=None,
          scale=None):
    """Base, cone and settled concrete in ``omega``. ``mix_name``: a paper mix, a mix of the dataset
    in ``data_dir``, or a mix.Mix; ``rheology`` replaces the mix's (a hcss.Rheology),
    ``max_comp_force`` [N] the starting F_max,comp (a calibrated value), or
    ``comp_factor`` times the von Mises value (scene.concrete_material). ``checkpoint``: an
    extrudem.experiments.checkpoint.Checkpoint that also saves the packing as it goes; ``resumed``: the handle it resumed,
    whose packing (in the scene already loaded) is then carried on. ``scale``: a coarse-graining factor other than the
    preset's (a resolution study), the preset's other settings kept."""
    from yade import utils
    watchdog = watchdog or scene.Watchdog(f"slump {mix_name}")
    settings = preset(preset_name, scale)
    handle = resumed
    if handle is None:
        mix = mixes.get_mix(mix_name, rheology, data_dir)
        h, rt, rb = CONE["height"], CONE["top_diameter"] / 2, CONE["bottom_diameter"] / 2
        region = packing.Frustum(0.0, h, rb, rt)
        sizes = mixes.core_sizes(mix, region.volume, settings["d_cut_mm"], scale=settings["scale"], seed=seed)
        material = scene.concrete_material(mix, sizes, max_comp_force, comp_factor, **(material_overrides or {}))
        omega.materials.append(material)
        wall_mat = scene.wall_material(omega)
        base = omega.bodies.append(utils.wall(0.0, axis=2, sense=1, material=wall_mat))
        cone = omega.bodies.append(walls.frustum_facets(0.0, h, rb, rt, wall_mat))
        handle = Slump(scene.Concrete(mix, sizes, material), list(cone), base, region, settings)
    keep = (lambda: checkpoint.keep(omega, handle, handle.concrete.packing)) if checkpoint else None
    scene.pack(omega, handle.concrete, handle.region, watchdog, settings, seed, keep=keep)
    handle.forces_before_lift = contact_forces_by_height(omega)
    return handle


def at_rest(history, lift_end, window=REST_WINDOW_S, tolerance=REST_MM * 1e-3):
    """True when the last ``window`` [s] of ``history`` [(time [s] from the lift's start, slump [m], slump flow [m],
    ...)] lies wholly after ``lift_end`` [s] and slump and slump flow each span less than ``tolerance`` [m] in it."""
    t_last = history[-1][0]
    if t_last - window < lift_end:
        return False
    recent = [h for h in history if h[0] >= t_last - window]
    return all(max(h[k] for h in recent) - min(h[k] for h in recent) < tolerance for k in (1, 2))


def shape(omega, concrete):
    """(slump [m], slump flow [m], the two diameters [m]) of the concrete as it stands now."""
    pos, rad = scene.positions_and_radii(omega, concrete.ids)
    top = float(np.max(pos[:, 2] + rad))
    diameters = [float(np.percentile(pos[:, axis] + rad, 99.5) - np.percentile(pos[:, axis] - rad, 0.5))
                 for axis in (0, 1)]
    return CONE["height"] - top, float(np.mean(diameters)), diameters


def contact_forces_by_height(omega):
    """(height of the contact point [m], normal force [N]) of every particle-particle contact."""
    import yade
    rows = [(i.geom.contactPoint[2], i.phys.normalForce.norm()) for i in omega.interactions
            if i.isReal and isinstance(i.phys, yade.HcssPhys) and not i.phys.wallContact]
    return np.array(rows) if rows else np.empty((0, 2))


def run(omega, handle, watchdog=None, effects=None, checkpoint=None):
    """Lift the cone, let the concrete flow to rest; ``effects``: an effects specification
    ({name: {attribute: value}}, extrudem.model.effects) switched on for the test, after the packing;
    ``checkpoint``: an extrudem.experiments.checkpoint.Checkpoint (default: none), the run resumed from it if it has one."""
    import yade

    from extrudem.experiments import checkpoint as checkpoints
    from extrudem.model import effects as catalogue
    watchdog = watchdog or scene.Watchdog("slump")
    checkpoint = checkpoint or checkpoints.Checkpoint("", 0)
    c, s = handle.concrete, handle.settings
    if checkpoint.begin(omega, handle):  # not resumed: the state of a test that starts
        handle.progress.update(phase="lift", mass0=c.mass(omega), inertial=0.0, history=[(0.0, *shape(omega, c))])
        catalogue.install(omega, effects or {})
        lift = yade.TranslationEngine(ids=handle.cone_ids, translationAxis=(0, 0, 1), velocity=LIFT_SPEED)
        omega.engines = omega.engines[:-1] + [lift, omega.engines[-1]]
    p = handle.progress
    t_start = p["t_begin"]
    if p["phase"] == "lift":
        while omega.time < t_start + s["lift_time"]:
            scene.advance(omega, 500)
            watchdog.check(omega, "(lifting the cone)")
            p["inertial"] = max(p["inertial"], scene.inertial_number(omega, c.ids, CONE["height"]))
            p["history"].append((omega.time - t_start, *shape(omega, c)))
            checkpoint.keep(omega, handle)
        for e in omega.engines:  # the lift: found anew, a checkpoint's scene holds new engine objects
            if isinstance(e, yade.TranslationEngine) and list(e.ids) == list(handle.cone_ids):
                e.dead = True
        for i in handle.cone_ids:
            omega.bodies.erase(i)
        p.update(phase="flow", t_flow_end=omega.time + s["flow_time"], lift_end=omega.time - t_start)
    lift_end = p.get("lift_end", s["lift_time"])  # a checkpoint of a test before rule Z: the lift's nominal end

    def record_and_rest():  # the shape every settling chunk, the last one's included: the history ends at the result
        p["history"].append((omega.time - t_start, *shape(omega, c)))
        return at_rest(p["history"], lift_end)
    unbalanced = scene.settle(omega, watchdog, s["tolerance"], s["flow_time"], until=p["t_flow_end"],
                              after_chunk=lambda: checkpoint.keep(omega, handle), stop=record_and_rest)
    ended_by = ("unbalanced force" if unbalanced < s["tolerance"] else "time cap" if omega.time >= p["t_flow_end"]
                else "shape at rest")
    mass0, inertial, history = p["mass0"], p["inertial"], p["history"]
    slump_m, flow_m, diameters = shape(omega, c)
    return {
        "slump_m": slump_m,
        "fill_height_m": c.fill_height,
        "slump_flow_m": flow_m,
        "flow_diameters_m": diameters,
        "history": {"time_s": [h[0] for h in history], "slump_m": [h[1] for h in history],
                    "slump_flow_m": [h[2] for h in history]},
        "mass_before_kg": mass0,
        "mass_after_kg": c.mass(omega),
        "particles": len(c.ids),
        "porosity": c.porosity,
        "pfc_porosity": c.pfc_porosity,
        "porosity_target": c.sizes.porosity,
        "porosity_reached": c.porosity_reached,
        "shell_thickness_m": c.sizes.shell_thickness,
        "scale": c.sizes.scale,
        "unbalanced_force": float(unbalanced),
        "ended_by": ended_by,
        "max_inertial_number": inertial,
        "regime": "quasi-static" if inertial < 1e-3 else ("dense flow" if inertial < 0.1 else "collisional"),
        "density_scaling": c.density_scaling,
        "simulated_time_s": omega.time,
        "steps": omega.iter,
        "time_step_s": omega.dt,
        "wall_time_s": checkpoint.finish(handle),
    }


# --- the slump test in the registry: what a dataset may hold of it, and how a run predicts it -------------

SLUMP_TIMES = (0.0, SLUMP_TEST_TIME)  # [s] a timed row is a reading during the test, from the lift's start
_SPREAD_MAX = math.sqrt(4 * CONE_VOLUME / (math.pi * THINNEST_LAYER))


class SlumpTest(Experiment):
    """ASTM C143 slump and slump flow (paper Secs. 2.2, 3.3.1), final or during the lift (a video)."""
    name = "slump"
    observables = (
        Observable("slump", "slump", LENGTH, 0.0, CONE["height"], "from nothing to the cone's height",
                   times=SLUMP_TIMES, written=("mm", 1)),
        Observable("slump_flow", "slump", LENGTH, CONE["bottom_diameter"], _SPREAD_MAX,
                   "from the cone's base to its 5.5 L spread 1 mm thin", times=SLUMP_TIMES, written=("mm", 1)),
    )
    presets = PRESETS
    # wall time of one run at one thread on the project's 2-core machine [s]: `test` from bench/time_step.py at
    # safety 0.4, `quick` from command 1 at 5165084, `paper` estimated from the cost per particle and step
    # (docs/performance.md)
    estimate_s = {"test": 17, "quick": 60, "paper": 21600}
    script = "slump.py"
    result_file = "slump.json"
    # The synthetic design (extrudem.diagnosis.synth). At `test` the ~400-500-particle slumps of M1 and M2 sit at the
    # collapse threshold and fall either way: M2 on seed 1 gave 139 mm with rolling resistance 0.1 and 6 mm
    # with 0.1001 (M1, seeds 1 and 2: 129 and 14 mm), so they carry no information on an effect; `times`: the
    # slump and the slump flow also at these times [s] after the lift starts: at `test` the Herschel-Bulkley
    # index moves the M3 slump at 1 s smoothly (56, 62, 66, 73, 79, 81 mm for n-1 = 0, 0.3, 0.45, 0.6, 0.8,
    # 1.0) where the final slump only switches between 164 and ~96 mm.
    synthetic = {"test": dict(mixes=("M3",), times=(0.5, 1.0, 1.5)),
                 "quick": dict(mixes=("M2", "M3"), times=()),
                 "paper": dict(mixes=("M1", "M2", "M3"), times=())}

    def predict(self, o, r):
        if math.isnan(o.time):
            return r[f"{o.experiment}_m"], ""
        if "history" not in r:
            return None, "the run has no history (made before it was recorded): rerun it"
        h = r["history"]
        if not h["time_s"][0] <= o.time <= h["time_s"][-1]:
            return None, f"the history covers the test, 0 to {h['time_s'][-1]:.1f} s"
        return value_at(h["time_s"], h[f"{o.experiment}_m"], o.time), "during the test"

    def continuum(self, name, mix, time=math.nan, nozzle=math.nan):
        """Eq. 5's yield-stress fluid released from the cone (extrudem.evidence.continuum.slump), at the dynamic yield
        stress; the final value only."""
        if not math.isnan(time):
            return math.nan
        return continuum.slump(mix.rheology.dynamic_yield_stress, mix.density)[0 if name == "slump" else 1]

    def design(self, preset):
        from extrudem.evidence.data import Observation
        d = self.synthetic[check_preset(preset)]
        return [Observation(e, mix, math.nan, t, math.nan, math.nan, "", "", "")
                for mix in d["mixes"] for e in self.observable_names for t in (math.nan, *d["times"])]

    def report(self, ctx):
        paper = errors_beside_paper(self, ctx)
        return [Section("Slump and slump flow", lambda path: _bars(self, ctx, path), "slump.png", paper, "errors_vs_paper")]


def errors_beside_paper(experiment, ctx):
    """Final slump and slump flow per mix: measured, ours, the paper's model, the continuum estimate [mm], each
    error both ways: against the measurement, |sim - exp| / exp, and as the paper states its model's, |sim - exp| / sim
    (Sec. 4.2: M1's slump 163 mm against 140 mm is 14.1 %)."""
    import pandas as pd
    rows = []
    ref = {(o.experiment, o.mix): o for o in ctx.reference}
    t = ctx.table
    for _, r in t[t.experiment.isin(experiment.observable_names) & t.time.isna()].iterrows():
        o = ref.get((r.experiment, r.mix))
        cont = experiment.continuum(r.experiment, ctx.mixes[r.mix])
        paper_mm = 1e3 * o.value if o is not None and o.value == o.value else math.nan
        rows.append({"experiment": r.experiment, "mix": r.mix, "measured_mm": 1e3 * r.measured,
                     "ours_mm": 1e3 * r.predicted,
                     "ours_sd_mm": 1e3 * r.predicted_sd if "predicted_sd" in r else math.nan,  # over packings
                     "our_error_as_paper": r.error_as_paper,
                     "paper_model_error_as_stated": o.relative_error if o is not None else math.nan,
                     "our_error_of_measured": r.relative_error,
                     "paper_model_error_of_measured": _of(abs(paper_mm - 1e3 * r.measured), 1e3 * r.measured),
                     "paper_model_mm": paper_mm,
                     "continuum_mm": 1e3 * cont,
                     "continuum_error_of_measured": _of(abs(cont - r.measured), r.measured)})
    return pd.DataFrame(rows)


def _of(error, measured):
    """``error`` relative to ``measured``; NaN for a measured 0 (a cone that stood)."""
    return error / abs(measured) if measured else math.nan


def _bars(experiment, ctx, path):
    """Slump and slump flow per mix: measured, ours (over packings: the mean and its standard deviation), the
    paper's DEM, the continuum."""
    from extrudem.evidence.report import pyplot, save
    plt = pyplot()
    names = sorted(ctx.mixes)
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.4))
    ref = {(o.experiment, o.mix): o.value for o in ctx.reference}
    t = ctx.table
    for ax, exp in zip(axes, experiment.observable_names):
        x = np.arange(len(names))
        sub = t[(t.experiment == exp) & t.time.isna()].set_index("mix")
        series = [("measured", [sub.measured.get(m, np.nan) for m in names], "k"),
                  ("extrudem DEM", [sub.predicted.get(m, np.nan) for m in names], "tab:blue"),
                  ("paper's DEM", [ref.get((exp, m), np.nan) for m in names], "tab:orange"),
                  ("continuum (Eq. 5)", [experiment.continuum(exp, ctx.mixes[m]) for m in names], "tab:gray")]
        scatter = [sub.predicted_sd.get(m, np.nan) for m in names] if "predicted_sd" in sub else None
        for k, (label, values, colour) in enumerate(series):
            error = 1e3 * np.asarray(scatter, float) if scatter is not None and label == "extrudem DEM" else None
            ax.bar(x + 0.2 * (k - 1.5), 1e3 * np.asarray(values, float), 0.2, yerr=error, capsize=3,
                   label=label + (f" (mean ± sd, {int(sub.packings.max())} packings)" if error is not None else ""),
                   color=colour)
        ax.set_xticks(x, names)
        ax.set_ylabel(f"{exp.replace('_', ' ')} [mm]")
    axes[0].legend(fontsize=7)
    save(fig, path)


EXPERIMENT = SlumpTest()
