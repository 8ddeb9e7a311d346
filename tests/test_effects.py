"""The effect slot of the law, proven with rolling resistance."""
import numpy as np
import pytest
import yade
from yade import O as omega

from extrudem.model import lawtester as kin
import reference_law as ref

MINUS_X = (-1.0, 0.0, 0.0)


def rolling_run(effects, spin=2.0):
    """Press two particles together, then spin the moving one about z (a rolling rotation)."""
    m = kin.material()
    driver, ids = kin.pair_scene(m, m, effects=effects)
    driver.leg(MINUS_X, 0.05e-3 + 0.3e-3)
    start = len(driver.rows)
    torques = []
    b = omega.bodies[ids["b"]]
    b.state.angVel = (0, 0, spin)
    for _ in range(3000):
        omega.step()
        torques.append(np.array(omega.forces.t(ids["b"])))
        driver.record(np.zeros(3))
    return driver.rows[start:], np.array(torques), ids


def test_rolling_resistance_is_an_elastic_plastic_moment_on_top_of_the_base_law(O):
    beta, mu_r, spin = 0.5, 0.2, 2.0
    rows0, t0 = rolling_run([])[:2]
    rows1, t1, ids = rolling_run([yade.HcssRollingResistance(coefficient=mu_r, stiffnessRatio=beta)], spin)
    # the effect adds a torque and leaves the forces of the base law untouched
    np.testing.assert_allclose([r["force"] for r in rows1], [r["force"] for r in rows0], rtol=1e-12, atol=1e-15)
    moment = (t1 - t0)[:, 2]
    m = kin.material()
    p = ref.particle_pair(m, m, 2.5e-3, 2.5e-3)
    R = 2e-3  # equal cores: R* = R
    k_r = beta * p.ks * R ** 2
    limit = np.array([mu_r * R * max(r["normal_force"], 0) for r in rows1])
    rotation = spin * kin.DT * np.arange(1, len(moment) + 1)
    elastic = k_r * rotation < 0.99 * limit
    assert elastic.sum() > 100 and (~elastic).sum() > 100
    np.testing.assert_allclose(moment[elastic], -k_r * rotation[elastic], rtol=1e-9)
    plastic = k_r * rotation > 1.01 * limit
    np.testing.assert_allclose(moment[plastic], -limit[plastic], rtol=1e-6)
    # and keeps its state in the contact's effect slot
    assert len(rows1[-1]["phys"].effectState) == 3


def test_disabled_effect_changes_nothing(O):
    rows0, t0 = rolling_run([])[:2]
    rows1, t1 = rolling_run([yade.HcssRollingResistance(coefficient=0.2, enabled=False)])[:2]
    np.testing.assert_array_equal(t0, t1)


def break_away(driver, speed=0.001):
    """Shear slowly until the contact slips: (the rows of the shear leg, index of the first slip, peak force)."""
    start = len(driver.rows)
    driver.speed = speed
    driver.leg((0.0, 1.0, 0.0), 0.05e-3)
    shear = driver.rows[start:]
    first_slip = next(k for k, r in enumerate(shear) if r["sliding"])
    return shear, first_slip, max(np.linalg.norm(r["shear_force"]) for r in shear[:first_slip])


def test_thixotropy_raises_the_break_away_force_with_the_time_at_rest(O):
    rate, hold = 1000.0, 0.2  # [Pa/s], [s]
    m = kin.material(shellKs=2500.0)
    driver, ids = kin.pair_scene(m, m, effects=[yade.HcssThixotropy(rate=rate)])
    p = ref.particle_pair(m, m, 2.5e-3, 2.5e-3)
    driver.leg(MINUS_X, 0.05e-3 + 0.25e-3)
    formed = next(r for r in driver.rows if r["real"])["time"]
    omega.run(int(round(hold / kin.DT)), True)   # at rest
    shear, first_slip, peak = break_away(driver)
    rest = shear[first_slip]["time"] - formed
    assert rest > hold
    assert peak == pytest.approx((p.tau_s + rate * rest) * p.area, rel=0.02)
    assert peak > 1.15 * p.tau_s * p.area  # well above the break-away force without build-up


def test_thixotropic_structure_relaxes_under_flow_as_roussel_s_equation(O):
    rate, alpha = 1000.0, 0.2  # [Pa/s], [-]: d(structure)/dt = rate - alpha * structure * shear rate
    m = kin.material(shellKs=2500.0)
    driver, ids = kin.pair_scene(m, m, ratcheting=False, effects=[yade.HcssThixotropy(rate=rate, breakdown=alpha)])
    p = ref.particle_pair(m, m, 2.5e-3, 2.5e-3)
    driver.leg(MINUS_X, 0.05e-3 + 0.25e-3)
    omega.run(int(round(0.2 / kin.DT)), True)
    start = len(driver.rows)
    driver.speed = 0.001
    driver.leg((0.0, 1.0, 0.0), 0.4e-3)
    flow = [r for r in driver.rows[start:] if r["sliding"]][20:]
    # the structure is what the flowing force carries beyond Bingham's
    x = np.array([(np.linalg.norm(r["shear_force"]) - ref.bingham_shear_force(p, r["overlap"], r["shear_speed"])) / p.area
                  for r in flow])
    gamma = np.mean([r["shear_speed"] / (p.total_shell - r["overlap"]) for r in flow])
    steady = rate / (alpha * gamma)
    t = np.array([r["time"] for r in flow]) - flow[0]["time"]
    assert t[-1] > 0.3 and abs(x[0] - steady) > 0.5 * steady  # far from steady at first
    np.testing.assert_allclose(x - steady, (x[0] - steady) * np.exp(-alpha * gamma * t), rtol=0.02, atol=0.01 * steady)


def test_thixotropy_rate_is_validated():
    with pytest.raises(ValueError, match=r"HcssThixotropy.rate=-1: must be in \[0, 1000\]"):
        yade.HcssThixotropy(rate=-1)


def wall_slide(effects, speed=0.002):
    m = kin.material()
    driver, pid = kin.wall_scene(m, walls=dict(wallDampingRatio=0.0))
    omega.engines[2].lawDispatcher.functors[0].effects = effects
    driver.leg(MINUS_X, 0.05e-3 + 0.15e-3)
    start = len(driver.rows)
    driver.speed = speed
    driver.leg((0.0, 1.0, 0.0), 0.2e-3)
    return [r for r in driver.rows[start:] if r["sliding"]][5:], ref.particle_wall(m, 2.5e-3)


def test_wall_slip_adds_the_interface_stress_to_the_wall_friction(O):
    tau_i, eta_i, speed = 80.0, 2000.0, 0.002
    plain, p = wall_slide([])
    slip, _ = wall_slide([yade.HcssWallSlip(yieldStress=tau_i, viscousConstant=eta_i)], speed)
    assert len(plain) > 100 and len(slip) > 100
    for r in plain:  # the paper's wall: Coulomb friction 0.05 on the normal force
        assert np.linalg.norm(r["shear_force"]) == pytest.approx(0.05 * r["normal_force"], rel=1e-6)
    for r in slip:
        expected = 0.05 * r["normal_force"] + (tau_i + eta_i * r["shear_speed"]) * p.area
        assert np.linalg.norm(r["shear_force"]) == pytest.approx(expected, rel=1e-6)
    # the sliding speed is YADE's ScGeom shear increment over dt (Ig2_Wall_Sphere_ScGeom scales the
    # relative velocity at the contact by a few percent with the overlap)
    assert slip[0]["shear_speed"] == pytest.approx(speed, rel=0.05)


def test_wall_slip_leaves_particle_contacts_alone(O):
    rows0, t0 = rolling_run([])[:2]
    rows1, t1 = rolling_run([yade.HcssWallSlip(yieldStress=80.0)])[:2]
    np.testing.assert_array_equal(t0, t1)


def shear_flow(effects, speed):
    """Shear two pressed particles at ``speed``; the flowing rows (after the break-away)."""
    m = kin.material(shellKs=2500.0)
    driver, ids = kin.pair_scene(m, m, ratcheting=False, effects=effects)
    driver.leg(MINUS_X, 0.05e-3 + 0.25e-3)
    start = len(driver.rows)
    driver.speed = speed
    driver.leg((0.0, 1.0, 0.0), 0.1e-3)
    return [r for r in driver.rows[start:] if r["sliding"]][5:], ref.particle_pair(m, m, 2.5e-3, 2.5e-3)


@pytest.mark.parametrize("n_minus_1", [0.5, -0.4])
def test_herschel_bulkley_scales_the_viscous_force_with_the_shear_rate(O, n_minus_1):
    rate_ref, speed = 5.0, 0.001
    flow, p = shear_flow([yade.HcssHerschelBulkley(indexExcess=n_minus_1, referenceShearRate=rate_ref)], speed)
    assert len(flow) > 500
    for r in flow:  # tau_0 A + K A gamma^n with K = mu_p gamma_ref^(1-n), gamma = v / film
        film = max(p.total_shell - r["overlap"], 0.5 * p.hc)
        gamma = r["shear_speed"] / film
        bingham_viscous = p.mu_p * p.area * gamma
        expected = (ref.bingham_shear_force(p, r["overlap"], r["shear_speed"]) - bingham_viscous
                    + p.mu_p * rate_ref ** (-n_minus_1) * p.area * gamma ** (1 + n_minus_1))
        assert np.linalg.norm(r["shear_force"]) == pytest.approx(expected, rel=1e-6)
        assert abs(expected / ref.bingham_shear_force(p, r["overlap"], r["shear_speed"]) - 1) > 0.05  # visible
    # Bingham (the base law) at the reference shear rate: both laws agree there
    bingham, _ = shear_flow([], speed)
    base = np.array([np.linalg.norm(r["shear_force"]) for r in bingham[:200]])
    np.testing.assert_allclose(base, [ref.bingham_shear_force(p, r["overlap"], r["shear_speed"]) for r in bingham[:200]],
                               rtol=1e-6)


def test_herschel_bulkley_parameters_are_validated():
    with pytest.raises(ValueError, match=r"HcssHerschelBulkley.indexExcess=1.5: must be in \[-0.7, 1\]"):
        yade.HcssHerschelBulkley(indexExcess=1.5)
    with pytest.raises(ValueError, match=r"HcssHerschelBulkley.referenceShearRate=0: must be in \[0.01, 1e4\]"):
        yade.HcssHerschelBulkley(referenceShearRate=0)


def test_thixotropy_adds_the_batch_rest_to_contacts_that_exist_when_switched_on(O):
    rate, before = 5.0, 100.0  # [Pa/s], [s]
    m = kin.material(shellKs=2500.0)
    driver, ids = kin.pair_scene(m, m)
    p = ref.particle_pair(m, m, 2.5e-3, 2.5e-3)
    driver.leg(MINUS_X, 0.05e-3 + 0.25e-3)   # the contact forms without the effect
    formed = next(r for r in driver.rows if r["real"])["time"]
    omega.engines[2].lawDispatcher.functors[0].effects = [yade.HcssThixotropy(rate=rate, restBefore=before)]
    shear, first_slip, peak = break_away(driver)
    rest = before + shear[first_slip]["time"] - formed  # it has not slid since it formed
    assert peak == pytest.approx((p.tau_s + rate * rest) * p.area, rel=0.02)
