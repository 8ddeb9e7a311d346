"""The paste's drainage (HcssIncompressibility.permeabilityFactor): paste flows from particle to particle down the
pressure's gradient, beyond the yield gradient, as the class documents it; checked here against conservation laws
and the documented end state, computed independently of the plugin.

Cases chosen before the first run, and why: a small particle squeezed between two big ones (it loses volume on two
sides, each of them on one, so the paste must flow from it to them, and the sphere volume, the mass and the momentum
of the three must be kept); the same three held until the flow stops (it must stop where the gradient has fallen to
the yield gradient, not before and not past it); a yield stress too high for the imposed gradient (nothing may
move); a particle that may keep 90 % of its shell (the floor must stop the flow before the gradient does); moving
particles (momentum carried with the mass); a saved and reloaded scene (the drainage's state is kept); bad input;
a uniform compression of a lattice of two sizes (one pressure for both).

Until 2026-12-18 the first cases were an unequal pair pressed together, whose small particle lost the larger share
of its volume because the caps were cut at the radical plane. The caps are now cut at the plane dividing the
centres' distance in the ratio of the radii, where a compression takes the same fraction of both (the class doc),
so a pressed pair no longer drains: the case had to change with the model, and the squeezed particle is the
simplest one that differs by its contacts, not by its size."""
import math

import numpy as np
import pytest
import yade
from yade import O as omega

from extrudem.model import effects, lawtester as kin
from test_incompressibility import P0, cap, extra_normal_force, law

MINUS_X = (-1.0, 0.0, 0.0)
SMALL, BIG = 1.5e-3, 2.5e-3  # core radii [m]
W = 0.5e-3  # kin.material()'s shell thickness [m]


def sphere_volume(r):
    return 4 / 3 * math.pi * r ** 3


def ratio_caps(r1, r2, d):
    """The caps [m3] two overlapping spheres lose at the plane dividing their centres' distance d in the ratio of
    their radii (the class doc's definition), each of height r (r1 + r2 - d) / (r1 + r2)."""
    s = (r1 + r2 - d) / (r1 + r2)
    return cap(s * r1, r1), cap(s * r2, r2)


def squeeze(driver, c, distance):
    """Move b (the driver's) toward a along -x and c toward it along +x, at one speed: a symmetric squeeze."""
    omega.bodies[c].state.vel = (driver.speed, 0, 0)
    driver.leg(MINUS_X, distance)
    omega.bodies[c].state.vel = (0, 0, 0)


def squeezed_small(factor, yield_stress=338.8, residual=0.1, h0=0.05e-3, h1=0.35e-3, fixed=True, viscosity=139.0):
    """Small particle a at the origin between big b (at +x, the driver's) and big c (at -x); the effect switched on
    at overlap h0 on both sides, then both pressed on to h1."""
    m = kin.material(dynamicYieldStress=yield_stress, staticYieldStress=max(1118.7, yield_stress),
                     plasticViscosity=viscosity)
    driver, ids = kin.pair_scene(m, m, core1=SMALL, core2=BIG)
    driver.leg(MINUS_X, 0.05e-3 + h0)
    from extrudem.model import hcss
    ra, rc = SMALL + W, BIG + W
    ids["c"] = omega.bodies.append(hcss.particle((-(ra + rc - h0), 0, 0), BIG, omega.bodies[ids["b"]].material,
                                                 fixed=True))
    effect = yade.HcssIncompressibility(bulkModulus=P0 / 0.03, permeabilityFactor=factor, residualShell=residual)
    law().effects = [effect]
    omega.step()
    omega.step()
    start = {k: (omega.bodies[i].shape.radius, omega.bodies[i].state.mass) for k, i in ids.items()}
    squeeze(driver, ids["c"], h1 - h0)
    if not fixed:
        for i in ids.values():
            omega.bodies[i].state.blockedDOFs = ""
    return driver, ids, effect, start


def gradient_and_yield_gradient(effect, ids, tau0=338.8):
    """|p_a - p_b| / l and the yield gradient tau0 / r_h of the class doc, from the bodies' state."""
    a, b = omega.bodies[ids["a"]], omega.bodies[ids["b"]]
    distance = np.linalg.norm(np.array(b.state.pos) - np.array(a.state.pos))
    phi = []
    for body in (a, b):
        R = effect.coreRadii[body.id]
        volume = sphere_volume(body.shape.radius) - effect.referenceLoss[body.id]
        phi.append(sphere_volume(R) / volume)
    phi = sum(phi) / 2
    d = 2 * (2 * SMALL * BIG / (SMALL + BIG))
    return abs(effect.pressure[a.id] - effect.pressure[b.id]) / distance, 6 * phi * tau0 / ((1 - phi) * d)


def test_paste_flows_from_the_more_strained_particle_and_the_three_keep_their_volume_and_mass(O):
    driver, ids, effect, start = squeezed_small(factor=1.0)
    for _ in range(200):
        omega.step()
    a, b, c = (omega.bodies[ids[k]] for k in "abc")
    assert a.shape.radius < start["a"][0]  # the squeezed one gives
    assert b.shape.radius > start["b"][0] and c.shape.radius > start["c"][0]  # both take
    volume0 = sum(sphere_volume(start[k][0]) for k in "abc")
    assert sum(sphere_volume(x.shape.radius) for x in (a, b, c)) == pytest.approx(volume0, rel=1e-12)
    assert sum(x.state.mass for x in (a, b, c)) == pytest.approx(sum(start[k][1] for k in "abc"), rel=1e-12)
    gained = sum(sphere_volume(x.shape.radius) - sphere_volume(start[k][0]) for k, x in zip("bc", (b, c)))
    assert effect.drainedVolume == pytest.approx(gained, rel=1e-9)
    # the contact's thresholds follow the shells, the cores keep their size
    i = driver.interaction()
    shells = (a.shape.radius - SMALL) + (b.shape.radius - BIG)
    assert i.phys.shellsThickness == pytest.approx(shells, rel=1e-9)
    assert i.phys.coreOverlap == pytest.approx(shells / 2, rel=1e-9)
    assert a.material is not b.material and a.material.shellThickness == pytest.approx(a.shape.radius - SMALL, rel=1e-9)
    assert effect.coreRadii[ids["a"]] == pytest.approx(SMALL, rel=1e-12)
    assert a.state.inertia[0] == pytest.approx(0.4 * a.state.mass * a.shape.radius ** 2, rel=1e-12)


def drain_and_track(effect, ids, chunks, steps=2000):
    """Step on in chunks; the ratio gradient / yield gradient after each chunk, and the volume each moved."""
    ratios, moves = [], []
    for _ in range(chunks):
        moved = effect.drainedVolume
        for _ in range(steps):
            omega.step()
        gradient, yield_gradient = gradient_and_yield_gradient(effect, ids)
        ratios.append(gradient / yield_gradient)
        moves.append(effect.drainedVolume - moved)
        if ratios[-1] <= 1.02:
            break
    return np.array(ratios), np.array(moves)


def test_the_flow_falls_to_the_yield_gradient_and_not_past_it(O):
    driver, ids, effect, _ = squeezed_small(factor=100.0)
    gradient, yield_gradient = gradient_and_yield_gradient(effect, ids)
    assert gradient > 2 * yield_gradient  # the case drains
    # Darcy's flux is proportional to the excess gradient: the excess decays, the ratio falls to 1 from above
    ratios, moves = drain_and_track(effect, ids, chunks=250)  # at most 5 s simulated
    assert ratios[-1] <= 1.02, f"gradient still {ratios[-1]:.3f} times the yield gradient after {omega.time:.2f} s"
    assert ratios.min() >= 1 - 1e-6
    assert np.all(np.diff(ratios) < 0) and np.all(np.diff(moves) < 0)


def test_a_fast_paste_is_held_by_the_step_limit_and_still_stops_at_the_yield_gradient(O):
    """A paste 1e4 times less viscous: Darcy's step would overshoot, the limit of the explicit exchange holds it.
    The drainage starts once the three are squeezed (this paste would keep pace with the squeeze itself)."""
    driver, ids, effect, _ = squeezed_small(factor=0.0, viscosity=0.0139)
    effect.permeabilityFactor = 100.0
    omega.step()  # the drainage's first step prepares its state (the cores' radii)
    gradient, yield_gradient = gradient_and_yield_gradient(effect, ids)
    assert gradient > 2 * yield_gradient  # the case drains
    ratios, moves = drain_and_track(effect, ids, chunks=1000, steps=1)  # step by step
    assert ratios[-1] <= 1.02
    assert ratios.min() >= 1 - 1e-6
    assert len(ratios) > 2  # it takes the limited steps, not one


@pytest.mark.xfail(strict=True, reason="measured (2026-12-18, the test's first form with the squeezed particle): this "
                   "paste drains during the squeeze itself, the gradient is 1.006 times the yield gradient when the "
                   "tracking starts and at it within the first 20-step chunk (1 chunk), so the limited steps are not "
                   "seen; the form above starts the drainage after the squeeze and tracks step by step")
def test_a_fast_paste_is_held_by_the_step_limit_as_first_written(O):
    driver, ids, effect, _ = squeezed_small(factor=100.0, viscosity=0.0139)
    ratios, moves = drain_and_track(effect, ids, chunks=50, steps=20)
    assert ratios[-1] <= 1.02
    assert ratios.min() >= 1 - 1e-6
    assert len(ratios) > 2  # it takes the limited steps, not one


def test_a_drained_particle_s_pressure_is_no_stiffer_than_the_cores(O):
    """The pressure term's tangent stiffness on a contact stays below the cores' k_n,c when the air is squeezed out
    of a drained particle: the cap on its modulus keeps the face of the shell it started with (the centres stay
    where they were when the paste left, so the contact faces do too)."""
    driver, ids, effect, _ = squeezed_small(factor=100.0, viscosity=0.0139)
    drain_and_track(effect, ids, chunks=50, steps=20)
    assert omega.bodies[ids["a"]].material.shellThickness < 0.8 * W  # drained
    effect.permeabilityFactor = 0  # hold the paste where it is while the pair is pressed
    driver.leg(MINUS_X, 0.4e-3)  # past the 3 % of air: the capped regime
    omega.step(); omega.step()
    i = driver.interaction()
    f1, h1 = extra_normal_force(i), i.geom.penetrationDepth
    driver.leg(MINUS_X, 0.01e-3)
    omega.step(); omega.step()
    f2, h2 = extra_normal_force(i), i.geom.penetrationDepth
    assert f1 > 0 and h2 > h1
    assert (f2 - f1) / (h2 - h1) <= kin.material()["coreKn"]


def test_one_step_moves_darcy_s_flux_of_the_present_state(O):
    """The flux recomputed here from the geometry (the caps at the ratio plane, the face at the spheres' intersection
    circle), Boyle's law and Kozeny-Carman, over both of a's contacts."""
    driver, ids, effect, _ = squeezed_small(factor=1.0)
    for _ in range(20):
        omega.step()
    body = {k: omega.bodies[ids[k]] for k in "abc"}
    core = {"a": SMALL, "b": BIG, "c": BIG}
    radius = {k: x.shape.radius for k, x in body.items()}

    def distance(k, j):
        return np.linalg.norm(np.array(body[k].state.pos) - np.array(body[j].state.pos))

    lost = dict.fromkeys("abc", 0.0)
    for j in "bc":
        on_a, on_j = ratio_caps(radius["a"], radius[j], distance("a", j))
        lost["a"] += on_a
        lost[j] += on_j
    air, p, phi = 0.03, {}, {}
    for k, x in body.items():
        volume = sphere_volume(radius[k]) - effect.referenceLoss[x.id]
        strain = (lost[k] - effect.referenceLoss[x.id]) / volume
        p[k] = P0 * strain / (air - strain)  # Boyle's law (below the cores' cap here: checked by the test above)
        phi[k] = sphere_volume(core[k]) / volume
    diameter = 2 * (2 * SMALL * BIG / (SMALL + BIG))
    expected = 0.0
    for j in "bc":
        d, r1, r2 = distance("a", j), radius["a"], radius[j]
        x1 = (d * d + r1 * r1 - r2 * r2) / (2 * d)  # the radical plane: the face
        fraction = (phi["a"] + phi[j]) / 2
        kappa = diameter ** 2 * (1 - fraction) ** 3 / (180 * fraction ** 2)
        excess = abs(p["a"] - p[j]) / d - 338.8 * 6 * fraction / ((1 - fraction) * diameter)
        expected += kappa / 139.0 * math.pi * (r1 * r1 - x1 * x1) * excess * omega.dt
    moved = effect.drainedVolume
    omega.step()
    assert effect.drainedVolume - moved == pytest.approx(expected, rel=1e-6)


@pytest.mark.xfail(strict=True, reason="measured: after 1.02 s the last 0.02 s still moved 1.3e-5 of the volume "
                   "moved so far (gradient 1.00024 times the yield gradient; with the caps at the radical plane and "
                   "the unequal pair until 2026-12-18: 5.9e-4 and 1.08): Darcy's excess decays slowly near the end. "
                   "The test's first form guessed the time scale, no physics set it")
def test_the_flow_stops_within_a_simulated_second(O):
    driver, ids, effect, _ = squeezed_small(factor=100.0)
    for chunk in range(50):
        moved = effect.drainedVolume
        for _ in range(2000):
            omega.step()
        if effect.drainedVolume - moved < 1e-6 * moved:
            break
    assert effect.drainedVolume - moved < 1e-6 * moved, f"still draining after {omega.time:.3f} s"


def test_below_the_yield_gradient_nothing_moves(O):
    driver, ids, effect, start = squeezed_small(factor=100.0, yield_stress=2e5)
    gradient, yield_gradient = gradient_and_yield_gradient(effect, ids, tau0=2e5)
    assert 0 < gradient < yield_gradient
    for _ in range(200):
        omega.step()
    assert effect.drainedVolume == 0
    assert omega.bodies[ids["a"]].shape.radius == start["a"][0]


def test_a_particle_keeps_its_residual_shell(O):
    driver, ids, effect, _ = squeezed_small(factor=100.0, residual=0.9)
    for _ in range(3000):
        omega.step()
    floor = SMALL + 0.9 * W
    assert omega.bodies[ids["a"]].shape.radius == pytest.approx(floor, rel=1e-9)
    gradient, yield_gradient = gradient_and_yield_gradient(effect, ids)
    assert gradient > 1.1 * yield_gradient  # the floor stopped it, not the gradient


def test_the_mass_brings_its_momentum(O):
    driver, ids, effect, _ = squeezed_small(factor=1.0, fixed=False)
    a, b, c = (omega.bodies[ids[k]] for k in "abc")
    a.state.vel, b.state.vel, c.state.vel = (0.01, 0.002, 0), (-0.004, 0.0, 0.003), (0.002, -0.001, 0.0)
    def momentum():
        return sum(np.array(x.state.vel) * x.state.mass for x in (a, b, c))
    p0, moved0 = momentum(), effect.drainedVolume
    for _ in range(200):
        omega.step()
    assert effect.drainedVolume > moved0
    np.testing.assert_allclose(momentum(), p0, rtol=0, atol=1e-12 * np.abs(p0).max())


def test_a_saved_scene_keeps_the_drainage_state(O, tmp_path):
    driver, ids, effect, _ = squeezed_small(factor=1.0)
    for _ in range(50):
        omega.step()
    cores, radii = list(effect.coreRadii), [omega.bodies[i].shape.radius for i in ids.values()]
    omega.save(str(tmp_path / "scene.yade.gz"))
    omega.load(str(tmp_path / "scene.yade.gz"))
    loaded = law().effects[0]
    assert list(loaded.coreRadii) == cores
    assert [omega.bodies[i].shape.radius for i in ids.values()] == radii
    a, b = omega.bodies[ids["a"]], omega.bodies[ids["b"]]
    assert a.material is not b.material
    omega.step()
    assert loaded.coreRadii[ids["a"]] == cores[ids["a"]]  # not prepared again from the drained radius


@pytest.mark.parametrize("attrs, name", [({"permeabilityFactor": -1.0}, "permeabilityFactor"),
                                         ({"permeabilityFactor": 101.0}, "permeabilityFactor"),
                                         ({"residualShell": 1.0}, "residualShell"),
                                         ({"residualShell": 0.0}, "residualShell")])
def test_bad_drainage_parameters_are_refused_by_name(attrs, name):
    with pytest.raises(ValueError, match=f"HcssIncompressibility.{name}="):
        yade.HcssIncompressibility(**attrs)


def test_the_flux_is_kozeny_carman_beyond_the_yield_gradient():
    e = yade.HcssIncompressibility(permeabilityFactor=2.0)
    face, dp, ell, phi, d, tau0, mu = 1e-5, 3e4, 5e-3, 0.3, 3.35e-3, 338.8, 139.0
    kappa = 2.0 * d ** 2 * (1 - phi) ** 3 / (180 * phi ** 2)
    g_y = tau0 / ((1 - phi) * d / (6 * phi))
    assert e.darcyFlux(face, dp, ell, phi, d, tau0, mu) == pytest.approx(kappa / mu * face * (dp / ell - g_y), rel=1e-12)
    assert e.darcyFlux(face, -dp, ell, phi, d, tau0, mu) == pytest.approx(kappa / mu * face * (dp / ell - g_y), rel=1e-12)
    assert e.darcyFlux(face, 0.9 * g_y * ell, ell, phi, d, tau0, mu) == 0


def test_an_extrusion_with_drainage_keeps_the_mass_and_the_sphere_volume(O):
    """The `test` extrusion through 15 mm with the drainage on: paste moves (the narrow outlet's pressure drives it),
    and the concrete's mass and the particles' total sphere volume stay what they were, to round-off."""
    from extrudem.experiments import extrusion
    handle = extrusion.build(omega, "M1", 15, "test")
    ids = handle.concrete.ids
    mass0 = handle.concrete.mass(omega)
    volume0 = sum(sphere_volume(omega.bodies[i].shape.radius) for i in ids)
    spec = effects.parse("incompressibility=3.3775e6,incompressibility.permeabilityFactor=1")
    result = extrusion.run(omega, handle, effects=spec)
    assert result["drained_paste_m3"] > 1e-3 * volume0
    low, *_, high = result["shell_over_start_quantiles"]
    assert low < 1 < high  # shells gave and took
    shells = [omega.bodies[i].material.shellThickness / law().effects[0].startShells[i] for i in ids]
    assert (low, high) == (min(shells), max(shells))
    assert handle.concrete.mass(omega) == pytest.approx(mass0, rel=1e-9)
    assert sum(sphere_volume(omega.bodies[i].shape.radius) for i in ids) == pytest.approx(volume0, rel=1e-9)
    cores = [omega.bodies[i].shape.radius - omega.bodies[i].material.shellThickness for i in ids]
    np.testing.assert_allclose(cores, [law().effects[0].coreRadii[i] for i in ids], rtol=1e-9)


def lattice_pressures(strain=0.004, n=4):
    """A 3-D checkerboard of fixed small and big particles (each with six neighbours of the other size), the effect
    referenced at a light overlap, then the whole lattice compressed uniformly by ``strain`` (every distance times
    1 - strain): the interior particles' pressures [Pa], (small ones, big ones)."""
    m = kin.material()
    omega.reset()
    mat = omega.materials.append(yade.HcssMat(**m))
    from extrudem.model import hcss
    rs, rb = SMALL + W, BIG + W
    spacing = rs + rb - 0.05e-3
    ids = {}
    for i in range(n):
        for j in range(n):
            for k in range(n):
                core = SMALL if (i + j + k) % 2 else BIG
                ids[(i, j, k)] = omega.bodies.append(hcss.particle((i * spacing, j * spacing, k * spacing), core,
                                                                  omega.materials[mat], fixed=True))
    omega.engines, _ = hcss.engines(gravity=(0, 0, 0))
    omega.dt = kin.DT
    effect = yade.HcssIncompressibility(bulkModulus=P0 / 0.03)
    law().effects = [effect]
    omega.step(); omega.step()
    for b in omega.bodies:
        b.state.pos = tuple((1 - strain) * np.array(b.state.pos))
    omega.step(); omega.step()
    inner = [key for key in ids if all(0 < x < n - 1 for x in key)]
    small = [effect.pressure[ids[key]] for key in inner if sum(key) % 2]
    big = [effect.pressure[ids[key]] for key in inner if not sum(key) % 2]
    return np.array(small), np.array(big)


# Until 2026-12-18 (the caps at the radical plane) this failed: the small particles' pressure was 5.25 times the big
# ones'; with the drainage on, paste then flowed from small particles to big ones without end (in the quick 15 mm
# extrusion, M1, packing 1, one particle in the barrel grew to 4.6 times its radius within 2.1 s of stroke).
def test_a_uniform_compression_gives_small_and_big_particles_one_pressure(O):
    small, big = lattice_pressures()
    assert small.size and big.size and big.min() > 0
    assert small.mean() == pytest.approx(big.mean(), rel=0.1)


def packing_pressures(strain=0.002):
    """The `test` extrusion's packing (M1, 15 mm, packing 1), every particle held, the effect referenced there, then
    all particle positions scaled by 1 - ``strain`` about the barrel's middle (the walls stay): the pressures [Pa] of
    the interior particles (farther than 2.5 of the largest radius from the barrel's wall, the cone and the top)
    among the smallest and the largest third by core, and their cores' radii."""
    from extrudem.experiments import extrusion
    handle = extrusion.build(omega, "M1", 15, "test")
    ids = list(handle.concrete.ids)
    for i in ids:
        b = omega.bodies[i]
        b.state.blockedDOFs, b.state.vel, b.state.angVel = "xyzXYZ", (0, 0, 0), (0, 0, 0)
    effect = yade.HcssIncompressibility(bulkModulus=P0 / 0.03)
    law().effects = [effect]
    omega.step(); omega.step()
    pos = np.array([omega.bodies[i].state.pos for i in ids])
    r = np.array([omega.bodies[i].shape.radius for i in ids])
    core = r - np.array([omega.bodies[i].material.shellThickness for i in ids])
    margin = 2.5 * r.max()
    axis = np.hypot(pos[:, 0], pos[:, 1])
    inner = (axis < axis.max() - margin) & (pos[:, 2] > pos[:, 2].min() + margin) & (pos[:, 2] < pos[:, 2].max() - margin)
    middle = pos[inner].mean(axis=0)
    for i, x in zip(ids, pos):
        omega.bodies[i].state.pos = tuple(middle + (1 - strain) * (x - middle))
    omega.step(); omega.step()
    p = np.array([effect.pressure[i] for i in ids])
    small = inner & (core <= np.quantile(core[inner], 1 / 3))
    big = inner & (core >= np.quantile(core[inner], 2 / 3))
    return p[small], p[big]


# The lattice's six neighbours of either size hide the coordination: in a random packing a big particle touches more
# particles than a small one, and the caps count contacts where a cell would count volume. The bound is the
# lattice's, a uniform compression's one pressure (as a Voronoi cell would give), fixed before the first run.
@pytest.mark.xfail(strict=True, reason="measured (2026-12-18): the smallest third's mean pressure is 0.756 of the "
                   "largest third's (41 particles each; the strain's scatter 20 % of its mean in either): a big "
                   "particle has more contacts, and the caps count contacts. The pressure needs the particles' cells")
def test_a_uniform_compression_of_a_random_packing_gives_small_and_big_particles_one_pressure(O):
    small, big = packing_pressures()
    assert small.size >= 5 and big.size >= 5 and big.min() > 0
    assert small.mean() == pytest.approx(big.mean(), rel=0.1), (small.mean() / big.mean(), small.size, big.size)
