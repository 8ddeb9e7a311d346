"""YADE-side building blocks shared by the scenarios: concrete material, filling, settling, watchdog."""
import math
import sys
import time
from dataclasses import dataclass, field

import numpy as np

from extrudem.model import hcss, packing


@dataclass
class Concrete:
    """Handle of the concrete in a scene: its material, bodies and how they were made."""
    mix: object
    sizes: object          # mix.CoreSizes
    material: object       # the HcssMat
    ids: list = field(default_factory=list)
    porosity: float = float("nan")       # true void fraction in the bulk
    pfc_porosity: float = float("nan")   # 1 - particle volume / container volume (scene.pfc_porosity)
    rounds: int = 0
    added: int = 0                       # particles inserted to bring pfc_porosity to the target
    density_scaling: float = 1.0         # particle density over the material's first one (scene.reweigh)
    fill_height: float = float("nan")    # top of the settled material [m] (highest z + r)
    porosity_reached: bool = False       # |pfc_porosity - target| <= POROSITY_TOLERANCE
    packing: dict = None                 # where fill() is while it runs (resumable; extrudem.experiments.checkpoint)

    def mass(self, omega):
        return sum(omega.bodies[i].state.mass for i in self.ids if omega.bodies[i] is not None)


def concrete_material(mix, sizes, max_comp_force=None, comp_factor=1.0, core_ratio=hcss.CORE_RATIO, **overrides):
    """HcssMat for ``mix`` with the sizes' shell thickness; parameters from rheology at the mean core
    radius, the bridge volume at the smallest (see hcss.contact_parameters, step 5).

    F_max,comp: ``max_comp_force`` [N] when given, else ``comp_factor`` times the von Mises starting
    value sqrt(3) tau_0 pi R^2. The slump calibration's result travels between scenarios and
    resolution presets as that factor: a force scales with the contact area, a factor does not.

    Particle density: the concrete's bulk density divided by (1 - porosity), so that the packing at
    the target porosity weighs what the concrete weighs. ``core_ratio``: the core's stiffness over the elastic
    shell's; the time step follows it (hcss.critical_timestep).
    """
    import yade

    check_comp_factor(comp_factor)
    mean_core = float(np.mean(sizes.diameters)) / 2
    if max_comp_force is None:
        max_comp_force = comp_factor * starting_comp_force(mix, sizes)
    attrs = hcss.contact_parameters(mix.rheology, mean_core, sizes.shell_thickness,
                                    density=mix.density / (1.0 - sizes.porosity),
                                    bridge_core_radius=float(np.min(sizes.diameters)) / 2,
                                    max_comp_force=max_comp_force,
                                    core_ratio=core_ratio)
    attrs.update(overrides)
    return yade.HcssMat(label=f"concrete-{mix.name}", **attrs)


def check_comp_factor(value, name="comp_factor"):
    """The F_max,comp factor over the von Mises starting value must be in (0, 1000]."""
    from extrudem.validate import require
    require(name, value, 0 < value <= 1e3, "in (0, 1000]")


def starting_comp_force(mix, sizes):
    """The von Mises starting value of F_max,comp [N] at the sample's mean core radius."""
    return hcss.von_mises_comp_force(mix.rheology, float(np.mean(sizes.diameters)) / 2)


CHECK_STEPS = 200  # steps between two watchdog checks while settling
# [-] unbalanced-force ratio at which a packing round's settling ends, at most (the preset's tolerance when that is
# looser): between rounds the settling only sets where the next round's particles start, the specimen's
# equilibrium is the last settling's, at the preset's tolerance (the paper's 1e-5 at `paper`). Equal to `quick`'s
# tolerance, so `test` (2e-2) and `quick` are unchanged; at `paper` a round no longer runs to its 5 s cap.
ROUND_TOLERANCE = 5e-3


class Watchdog:
    """Stops a run that blows up with a clear message at its next check (every CHECK_STEPS while settling, every
    500 steps of a slump's lift, every load-cell sample of an extrusion); prints progress. Blown up: the
    particles' rms speed sqrt(2 E_kin / m) is not finite or above ``max_speed`` [m/s]. Nothing in our set-ups
    moves that fast: the highest particle of a packing cloud falls about 1 m (4.4 m/s), the cone rises at
    0.06 m/s, the piston moves at 0.015 m/s; a diverging integration passes 20 m/s within a few checks (a
    settling box at 30 x the stable step reaches 48 m/s rms and stays there, held by the damping, while its
    kinetic energy, 26 J, is far below any fixed energy limit one could set for a 40 000-particle specimen)."""

    def __init__(self, name, every_s=10.0, stream=sys.stderr, max_speed=20.0):
        self.name, self.every, self.stream, self.max_speed = name, every_s, stream, max_speed
        self.start = self.last = time.time()
        self._bodies, self._mass = -1, 0.0

    def rms_speed(self, omega):
        """sqrt(2 E_kin / m) of the dynamic bodies [m/s] (their mass recounted when bodies come or go)."""
        from yade import utils
        if len(omega.bodies) != self._bodies:
            self._bodies = len(omega.bodies)
            self._mass = sum(b.state.mass for b in omega.bodies if b is not None and b.dynamic)
        kinetic = utils.kineticEnergy()
        if not math.isfinite(kinetic):
            return kinetic
        return math.sqrt(2 * max(kinetic, 0.0) / self._mass) if self._mass > 0 else 0.0

    def sane(self, speed):
        return math.isfinite(speed) and speed <= self.max_speed

    def check(self, omega, extra=""):
        speed = self.rms_speed(omega)
        if not self.sane(speed):
            raise RuntimeError(f"{self.name}: the run blew up at t={omega.time:.4g} s, step {omega.iter} (rms speed "
                               f"{speed:.3g} m/s, above {self.max_speed:g}); reduce the time step")
        now = time.time()
        if now - self.last >= self.every:
            self.last = now
            print(f"[{self.name}] t={omega.time:.3f} s, step {omega.iter}, {now - self.start:.0f} s wall {extra}",
                  file=self.stream, flush=True)
        return speed


def inertial_number(omega, ids, height, gravity=9.81):
    """Global inertial number I = v_rms / sqrt(P / rho) of the particles (GDR MiDi's I = gamma_dot d /
    sqrt(P/rho) with the shear rate estimated as v_rms / d), P = rho g height / 2 the mean
    hydrostatic pressure of a layer ``height`` [m] thick. I < 1e-3: quasi-static; I < 0.1: dense flow."""
    bodies = [omega.bodies[i] for i in ids if omega.bodies[i] is not None]
    v2 = np.mean([b.state.vel.squaredNorm() for b in bodies])
    return float(math.sqrt(v2) / math.sqrt(gravity * height / 2))


def wall_material(omega):
    """The walls' FrictMat (its contact values come from Ip2_FrictMat_HcssMat_HcssPhys, the paper's)."""
    import yade
    mat = yade.FrictMat(label="walls", density=7800.0)
    omega.materials.append(mat)
    return mat


def pack(omega, concrete, region, watchdog, settings, seed=1, extension=3.0, keep=None):
    """YADE's engines with our law, then fill() with Cundall's numerical damping 0.3 (a packing step,
    not the test itself), the time step from the stiffest contact (cores) on the lightest particle;
    damping off again at the end. ``settings``: the preset's tolerance and fill_time. ``keep()``: called
    between chunks of steps (a checkpoint, extrudem.experiments.checkpoint); a concrete whose ``packing`` record says the
    packing is under way (a resumed checkpoint) continues it in the loaded scene."""
    if concrete.packing is None:
        omega.engines, _ = hcss.engines(damping=0.3)
        omega.dt = time_step(concrete)
    fill(omega, concrete, region, watchdog, settings["tolerance"], settings["fill_time"], extension=extension, seed=seed,
         keep=keep)
    omega.engines[-1].damping = 0.0
    return concrete


def advance(omega, steps):
    """Run ``steps`` time steps and return. Not ``O.run(steps, True)``: its wait polls every 40 ms, so each
    call returns ~20 ms late on average (40 ms for a short chunk; measured), which cost 10-20 % of a `test` run
    made of short chunks. ``O.step()`` runs the same engines in this thread and returns at once."""
    for _ in range(int(steps)):
        omega.step()


def settle(omega, watchdog, tolerance, max_time, chunk=CHECK_STEPS, until=None, after_chunk=None, stop=None):
    """Run until YADE's mean unbalanced-force ratio is below ``tolerance`` or ``max_time`` [s] passed (or the
    simulated time ``until`` [s], when given: a resumed run's end), or ``stop()``, asked after every chunk, is true;
    ``after_chunk()`` is called after every chunk that does not end the settling (a checkpoint)."""
    from yade import utils
    t_end = omega.time + max_time if until is None else until
    while True:
        advance(omega, chunk)
        watchdog.check(omega)
        unbalanced = utils.unbalancedForce()
        stopped = bool(stop and stop())
        if unbalanced < tolerance or omega.time >= t_end or stopped:
            return unbalanced
        if after_chunk:
            after_chunk()


def add_particles(omega, material, centres, radii):
    """Append the spheres in Morton order of their centres (packing.morton_order), not in the order RSA placed
    them (largest first, anywhere): neighbours then sit next to each other in memory, which made YADE's
    interaction loop 1.36x cheaper on the `paper` extrusion's packing (docs/performance.md). Returns the ids."""
    from yade import utils
    order = packing.morton_order(centres)
    return omega.bodies.append([utils.sphere(tuple(centres[k]), float(radii[k]), material=material) for k in order])


def fill(omega, concrete, region, watchdog, tolerance, max_time_per_round, extension=3.0, max_rounds=8, seed=1,
         keep=None):
    """Fill ``region`` (packing.Frustum/Stack) to its top with the concrete's particles (module doc).

    Rounds of RSA in the space above the settled material, drawing sizes from the grading sample,
    each followed by settling (to ROUND_TOLERANCE at most strict), until the settled material reaches the top;
    then the particles whose centres lie above the top are removed, the porosity is adjusted (adjust_porosity:
    the container stays full) and the specimen settles to ``tolerance``. Walls must be in the scene. Sets concrete.ids,
    concrete.porosity (true void fraction in the bulk, one particle diameter away from the
    walls and the top) and concrete.rounds.

    Resumable: where it is (stage, round, the random generators, the end of the settling under way) is
    ``concrete.packing``, saved with the scene by ``keep()`` between chunks, so a packing resumed from a
    checkpoint goes on as the one that was saved.
    """
    pool = np.asarray(concrete.sizes.outer_radii, float)
    for r in (pool.min(), pool.max()):
        hcss.check_particle(concrete.material, float(r))
    if concrete.packing is None:
        concrete.packing = dict(stage="rounds", round=0, until=None, rng=np.random.default_rng(seed),
                                t_begin=omega.time, taken=0)
    p = concrete.packing
    tall = packing.extend_upwards(region, extension)
    between_rounds = max(tolerance, ROUND_TOLERANCE)
    while p["stage"] == "rounds":
        if p["until"] is None:  # the next round's RSA
            p["round"] += 1
            existing = positions_and_radii(omega, concrete.ids)
            z_min = region.z_bottom if not len(existing[1]) else float(np.max(existing[0][:, 2] + existing[1]))
            draw = pool[p["rng"].permutation(len(pool))]
            centres, placed = packing.rsa(tall, draw, z_min=z_min, z_max=tall.z_top, existing=existing,
                                          seed=seed + p["round"])
            concrete.ids += add_particles(omega, concrete.material, centres, placed)
            p["until"] = omega.time + max_time_per_round
        unbalanced = settle(omega, watchdog, between_rounds, max_time_per_round, until=p["until"], after_chunk=keep)
        p["until"] = None
        pos, rad = positions_and_radii(omega, concrete.ids)
        print(f"packing: round {p['round']}, {len(concrete.ids)} particles, unbalanced force {unbalanced:.3g} at "
              f"t={omega.time:.4g} s", file=watchdog.stream, flush=True)
        if np.max(pos[:, 2]) >= region.z_top or p["round"] == max_rounds:
            p["stage"] = "trim"
    if p["stage"] == "trim":
        concrete.rounds = p["round"]
        pos, rad = positions_and_radii(omega, concrete.ids)
        for i, z in zip(list(concrete.ids), pos[:, 2]):
            if z > region.z_top:
                omega.bodies.erase(i)
        concrete.ids = [i for i, z in zip(concrete.ids, pos[:, 2]) if z <= region.z_top]
        p.update(stage="adjust", adjust_round=0, rng=np.random.default_rng(seed))
    if p["stage"] == "adjust":
        adjust_porosity(omega, concrete, region, concrete.sizes.porosity, watchdog, between_rounds, max_time_per_round,
                        seed=seed, keep=keep)
        p.update(stage="settle", until=omega.time + max_time_per_round)
    if p["stage"] == "settle":
        unbalanced = settle(omega, watchdog, tolerance, max_time_per_round, until=p["until"], after_chunk=keep)
        p.update(stage="done", until=None)
        print(f"packing: settled, {len(concrete.ids)} particles, unbalanced force {unbalanced:.3g} at t={omega.time:.4g} s",
              file=watchdog.stream, flush=True)
    pos, rad = positions_and_radii(omega, concrete.ids)
    concrete.fill_height = float(np.max(pos[:, 2] + rad))
    # bulk porosity: away from the walls and the top by one mean particle diameter
    concrete.porosity = packing.void_fraction(region.below(concrete.fill_height), pos, rad, seed=seed, margin=2 * float(np.mean(rad)))
    concrete.pfc_porosity = pfc_porosity(region, pos, rad)
    concrete.porosity_reached = abs(concrete.pfc_porosity - concrete.sizes.porosity) <= POROSITY_TOLERANCE
    return concrete


def pfc_porosity(region, pos, rad):
    """PFC's porosity of the filled container: 1 - (volume of its particles, overlaps not removed) /
    container volume. All the specimen's particles count, also those whose centres sit a little
    outside a wall they press into."""
    return 1.0 - float(np.sum(packing.sphere_volume(rad))) / region.volume


POROSITY_TOLERANCE = 0.005  # |PFC porosity - target| accepted after the adjustment


def adjust_porosity(omega, concrete, region, target, watchdog, tolerance, max_time, rounds=10, seed=1,
                    tolerance_porosity=None, keep=None):
    """The paper's last packing step: PFC's porosity of the full container brought to ``target`` by
    adding or removing particles. PFC's porosity counts the particles' volumes with their overlaps,
    so at the target the particles hold (1 - target) of the container's volume and weigh what the
    mix's concrete filling it weighs (scene.concrete_material's density).

    * Too loose (strong shells): particles are inserted into the packing with their shells overlapping
      their neighbours' by up to 1.5 shell thicknesses, 0.1 more each round up to 1.9 (cores stay
      apart), under a lid at the container's top, then settled; the lid is removed. Up to
      ``rounds`` rounds, until within ``tolerance_porosity`` (default POROSITY_TOLERANCE).
    * Too dense (weak shells squeezed by the weight): no full container can be at the target, so the
      porosity gives way, not the specimen (a departure from the paper's "removing particles", which
      shortened the specimen: docs/scenarios.md). Every particle stays and all are lightened alike
      (reweigh) to the density rho / (1 - n) of the porosity n they reached, so the specimen still
      weighs what the mix's concrete filling the container weighs, and fills it to the top.

    Resumable as fill() is: its round, generator and the settling under way are in ``concrete.packing``.
    """
    from yade import utils
    tolerance_porosity = POROSITY_TOLERANCE if tolerance_porosity is None else tolerance_porosity
    pool = np.asarray(concrete.sizes.outer_radii, float)
    if concrete.packing is None or concrete.packing.get("stage") != "adjust":
        concrete.packing = dict(concrete.packing or {}, stage="adjust", adjust_round=0, until=None,
                                rng=np.random.default_rng(seed), t_begin=omega.time, taken=0)
    p = concrete.packing
    while p["adjust_round"] < rounds:
        k = p["adjust_round"]
        if p["until"] is None:  # the next round's insertion
            pos, rad = positions_and_radii(omega, concrete.ids)
            volumes = packing.sphere_volume(rad)
            surplus = float(np.sum(volumes)) - (1.0 - target) * region.volume
            if surplus >= -tolerance_porosity * region.volume:
                break
            draw, need = [], -surplus
            while need > 0.5 * packing.sphere_volume(float(pool.min())):
                r = float(pool[p["rng"].integers(len(pool))])
                draw.append(r)
                need -= packing.sphere_volume(r)
            if not draw:
                break
            centres, placed = packing.rsa(region, draw, existing=(pos, rad), seed=seed + 100 + k,
                                          overlap=min(1.5 + 0.1 * k, 1.9) * concrete.sizes.shell_thickness,
                                          skip_jammed=True)
            if not len(placed):
                break
            p["lid"] = omega.bodies.append(utils.wall(region.z_top, axis=2, sense=-1, material=omega.materials["walls"]))
            concrete.ids += add_particles(omega, concrete.material, centres, placed)
            concrete.added += len(placed)
            p["until"] = omega.time + max_time
        settle(omega, watchdog, tolerance, max_time, until=p["until"], after_chunk=keep)
        omega.bodies.erase(p["lid"])
        p.update(adjust_round=k + 1, until=None)
    pos, rad = positions_and_radii(omega, concrete.ids)
    held = float(np.sum(packing.sphere_volume(rad)))  # [m3], overlaps counted
    if held > (1.0 - target) * region.volume:
        reweigh(omega, concrete, (1.0 - target) * region.volume / held)


def reweigh(omega, concrete, factor):
    """Every particle's mass and moment of inertia times ``factor``, the viscous damping of their contacts
    times sqrt(factor) (c = 2 beta sqrt(m* k), and every m* scales with the factor, also at a wall), the
    material's density with them, and the time step from it (critical_timestep): the scene is then the one
    that particles of that density would have made."""
    import yade
    for i in concrete.ids:
        state = omega.bodies[i].state
        state.mass *= factor
        state.inertia = state.inertia * factor
    for contact in omega.interactions:
        if isinstance(contact.phys, yade.HcssPhys):
            contact.phys.normalDamping *= math.sqrt(factor)
    concrete.material.density *= factor
    concrete.density_scaling *= factor
    omega.dt = time_step(concrete)


def time_step(concrete):
    """The stable step [s] of the concrete's lightest particle (hcss.critical_timestep)."""
    return hcss.critical_timestep(concrete.material, float(min(concrete.sizes.diameters)) / 2)


def positions_and_radii(omega, ids):
    """(n, 3) positions and (n,) radii of the bodies ``ids``."""
    if not ids:
        return np.empty((0, 3)), np.empty(0)
    pos = np.array([omega.bodies[i].state.pos for i in ids])
    rad = np.array([omega.bodies[i].shape.radius for i in ids])
    return pos, rad
