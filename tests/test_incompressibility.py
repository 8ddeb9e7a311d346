"""The concrete's incompressibility (HcssIncompressibility), checked against the geometry of spherical caps and
Boyle's law computed here, independently of the plugin.

Cases chosen before the first run, and why: a pair pressed past its prepared overlap (the reference state costs
nothing, the extra strain does); a particle pressed from six sides (the many-body sum: six times one contact's
volume); a wall (the cap of the overlap's height); a strain past the cap (the pressure goes on at the cores'
stiffness, so the time step stands); a saved and reloaded scene (the reference is kept); bad input."""
import math

import numpy as np
import pytest
import yade
from yade import O as omega

from extrudem.model import effects, lawtester as kin

P0 = 101325.0
MINUS_X = (-1.0, 0.0, 0.0)


def cap(c, r):
    """Volume [m3] of a spherical cap of height c on a sphere of radius r."""
    return math.pi * c * c * (3 * r - c) / 3


def boyle(strain, air):
    return P0 * strain / (air - strain)


def below_the_cap(strain, air, r=2.5e-3, W=0.5e-3, k_core=5e3):
    """Whether Boyle's law holds at this strain (the tangent modulus below the cores' cap), for kin.material()."""
    volume = 4 / 3 * math.pi * r ** 3
    k_max = k_core * volume / (math.pi * W * (2 * r - W)) ** 2
    return strain < air - math.sqrt(P0 * air / k_max)


def extra_normal_force(i):
    """The normal force beyond the law's own (shells, cores, viscosity) on interaction i [N]."""
    return np.linalg.norm(i.phys.normalForce) - i.phys.elastoPlasticForce - i.phys.viscousNormalForce


def law():
    return effects.law_of(omega)


def settle(steps=2):
    """Step at rest: the first step measures every body's lost volume, the second applies its pressure."""
    for _ in range(steps):
        omega.step()


def pressed_pair(air, h0, h1):
    m = kin.material()
    driver, ids = kin.pair_scene(m, m)
    driver.leg(MINUS_X, 0.05e-3 + h0)
    effect = yade.HcssIncompressibility(bulkModulus=P0 / air)
    law().effects = [effect]
    settle()
    at_reference = extra_normal_force(driver.interaction())
    driver.leg(MINUS_X, h1 - h0)
    settle()
    return driver, ids, effect, at_reference


def test_a_pair_pressed_past_its_prepared_overlap_feels_boyle_s_pressure(O):
    air, h0, h1 = 0.03, 0.2e-3, 0.4e-3
    driver, ids, effect, at_reference = pressed_pair(air, h0, h1)
    assert at_reference == 0.0  # the specimen as prepared costs nothing
    i = driver.interaction()
    h = i.geom.penetrationDepth
    assert h == pytest.approx(h1, rel=1e-3)
    r = 2.5e-3  # equal particles: each loses the cap of height h/2
    volume = 4 / 3 * math.pi * r ** 3 - cap(h0 / 2, r)
    strain = (cap(h / 2, r) - cap(h0 / 2, r)) / volume
    assert below_the_cap(strain, air)
    p = boyle(strain, air)
    assert effect.pressure[ids["a"]] == pytest.approx(p, rel=1e-6)
    assert effect.pressure[ids["b"]] == pytest.approx(p, rel=1e-6)
    face = math.pi * (r ** 2 - (r - h / 2) ** 2)
    assert extra_normal_force(i) == pytest.approx(p * face, rel=1e-6)
    assert extra_normal_force(i) > 2 * i.phys.elastoPlasticForce  # it matters against the shells at this strain
    # both bodies get it, opposite (the law applies the total normal force to the pair)
    np.testing.assert_allclose(omega.forces.f(ids["a"]), -np.array(omega.forces.f(ids["b"])), rtol=1e-12)


def test_a_particle_pressed_from_six_sides_sums_its_contacts(O):
    air, h0, h = 0.05, 0.1e-3, 0.25e-3
    m = kin.material()
    omega.reset()
    mat = omega.materials.append(yade.HcssMat(**m))
    core, r = 2e-3, 2.5e-3
    from extrudem.model import hcss
    centre = omega.bodies.append(hcss.particle((0, 0, 0), core, omega.materials[mat], fixed=True))
    directions = [np.array(d, float) for d in [(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)]]
    around = [omega.bodies.append(hcss.particle(tuple((2 * r - h0) * d), core, omega.materials[mat], fixed=True))
              for d in directions]
    omega.engines, the_law = hcss.engines(gravity=(0, 0, 0))
    omega.dt = kin.DT
    effect = yade.HcssIncompressibility(bulkModulus=P0 / air)
    the_law.effects = [effect]
    settle()  # the reference: the six contacts at h0
    for b, d in zip(around, directions):
        omega.bodies[b].state.pos = tuple((2 * r - h) * d)
    settle(3)
    whole, more = 4 / 3 * math.pi * r ** 3, cap(h / 2, r) - cap(h0 / 2, r)
    e_centre, e_around = 6 * more / (whole - 6 * cap(h0 / 2, r)), more / (whole - cap(h0 / 2, r))
    assert below_the_cap(e_centre, air)
    p_centre, p_around = boyle(e_centre, air), boyle(e_around, air)
    assert effect.pressure[centre] == pytest.approx(p_centre, rel=1e-6)
    assert p_centre > 6 * p_around  # Boyle's law stiffens
    face = math.pi * (r ** 2 - (r - h / 2) ** 2)
    for b in around:
        assert effect.pressure[b] == pytest.approx(p_around, rel=1e-6)
        assert extra_normal_force(omega.interactions[centre, b]) == pytest.approx(0.5 * (p_centre + p_around) * face,
                                                                                  rel=1e-6)
    assert np.linalg.norm(omega.forces.f(centre)) < 1e-12 * effect.pressure[centre] * face  # balanced


def test_a_wall_contact_takes_the_cap_of_its_overlap(O):
    air, h = 0.03, 0.2e-3
    m = kin.material()
    driver, pid = kin.wall_scene(m, gap=-0.01e-3)  # touching: the law calls the effect from the first step
    effect = yade.HcssIncompressibility(bulkModulus=P0 / air)
    law().effects = [effect]
    settle()  # the reference: the particle at 0.01 mm into the wall
    driver.leg(MINUS_X, h - 0.01e-3)
    settle()
    i = driver.interaction()
    r = 2.5e-3
    overlap = i.geom.penetrationDepth
    strain = (cap(overlap, r) - cap(0.01e-3, r)) / (4 / 3 * math.pi * r ** 3 - cap(0.01e-3, r))
    assert below_the_cap(strain, air)
    p = boyle(strain, air)
    assert effect.pressure[pid] == pytest.approx(p, rel=1e-6)
    assert effect.pressure[driver.fixed] == 0.0  # the wall holds no concrete
    assert extra_normal_force(i) == pytest.approx(p * math.pi * (2 * r * overlap - overlap ** 2), rel=1e-6)


def test_past_the_air_the_pressure_rises_at_the_cores_stiffness(O):
    air, h0, h1 = 0.02, 0.05e-3, 0.9e-3  # strain 0.023 > the 2 % of air: Boyle's law alone would have no answer
    driver, ids, effect, _ = pressed_pair(air, h0, h1)
    r, W, k_core = 2.5e-3, 0.5e-3, kin.material()["coreKn"]
    h = driver.interaction().geom.penetrationDepth
    volume = 4 / 3 * math.pi * r ** 3 - cap(h0 / 2, r)
    strain = (cap(h / 2, r) - cap(h0 / 2, r)) / volume
    assert strain > air
    k_max = k_core * volume / (math.pi * W * (2 * r - W)) ** 2  # the pressure term as stiff as two cores in series
    e_cap = air - math.sqrt(P0 * air / k_max)
    assert 0 < e_cap < strain
    assert effect.pressure[ids["a"]] == pytest.approx(boyle(e_cap, air) + k_max * (strain - e_cap), rel=1e-6)


def test_a_saved_scene_keeps_the_reference(O, tmp_path):
    driver, ids, effect, _ = pressed_pair(0.03, 0.2e-3, 0.4e-3)
    before = extra_normal_force(driver.interaction())
    reference = list(effect.referenceLoss)
    omega.save(str(tmp_path / "scene.yade.gz"))
    omega.load(str(tmp_path / "scene.yade.gz"))
    loaded = law().effects[0]
    assert list(loaded.referenceLoss) == reference
    settle(1)  # the saved pressures carry the first step after loading
    assert extra_normal_force(omega.interactions[ids["a"], ids["b"]]) == pytest.approx(before, rel=1e-9)
    settle(2)
    assert extra_normal_force(omega.interactions[ids["a"], ids["b"]]) == pytest.approx(before, rel=1e-9)


@pytest.mark.parametrize("attrs, name", [({"bulkModulus": -1.0}, "bulkModulus"), ({"bulkModulus": 2e8}, "bulkModulus"),
                                         ({"atmosphericPressure": 0.0}, "atmosphericPressure")])
def test_bad_parameters_are_refused_by_name(attrs, name):
    with pytest.raises(ValueError, match=f"HcssIncompressibility.{name}="):
        yade.HcssIncompressibility(**attrs)


def test_it_is_in_the_catalogue_with_its_strength_and_range():
    c = effects.catalogue()["incompressibility"]
    assert (c.attribute, c.low, c.high) == ("bulkModulus", 0.0, 1e8)
    assert c.default == pytest.approx(P0 / 0.03)
