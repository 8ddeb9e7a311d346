"""The hard-core/soft-shell law in YADE, driven kinematically, against its documented piecewise form."""
import math

import numpy as np
import pytest

from extrudem.model import lawtester as kin
import reference_law as ref

X = (1.0, 0.0, 0.0)
MINUS_X = (-1.0, 0.0, 0.0)
Y = (0.0, 1.0, 0.0)


def compare_with_reference(rows, params):
    """Run the documented law on the recorded overlaps; one fresh contact per stretch of real rows."""
    law, compared = None, 0
    for row in rows:
        if not row["real"]:
            law = None
            continue
        if law is None:
            law = ref.NormalLaw(params)
        expected = law.step(row["overlap"])
        assert row["normal_force"] == pytest.approx(expected, rel=1e-9, abs=1e-12), \
            f"step {row['step']}: overlap {row['overlap']:.6e} m, stage {row['stage']}"
        compared += 1
    return compared


def full_cycle(driver, p):
    """Load into the cores, unload into tension, reload, pull apart to rupture, touch again."""
    gap0 = 0.05e-3
    driver.leg(MINUS_X, gap0 + p.hc + 0.2e-3)   # shells, then cores
    driver.leg(X, 0.4e-3)                       # unload through zero into tension yield
    driver.leg(MINUS_X, 0.1e-3)                 # elastic reloading back onto the envelope
    driver.leg(X, 0.4e-3 + p.df + 0.05e-3)      # yield, hardening, softening, rupture
    driver.leg(MINUS_X, p.df + 0.05e-3 + 0.2e-3)  # new contact, virgin loading again


def cycled_pair():
    """Two equal particles driven through full_cycle(); returns the driver and the contact's parameters."""
    m = kin.material()
    driver, ids = kin.pair_scene(m, m)
    p = ref.particle_pair(m, m, 2.5e-3, 2.5e-3)
    full_cycle(driver, p)
    return driver, p


def test_particle_pair_follows_the_documented_law_through_every_stage(O):
    driver, p = cycled_pair()
    rows = driver.rows
    assert compare_with_reference(rows, p) > 10000
    stages = {r["stage"] for r in rows if r["real"]}
    assert stages >= {"shellLoading", "coreLoading", "elastic", "tensionYield", "hardening", "softening"}

    # Hand-worked points of Fig. 4a (independent of the incremental reference).
    def nearest(rows, key, value):
        return min(rows, key=lambda r: abs(r[key] - value))
    first = [r for r in rows[:4000] if r["real"]]
    half = nearest(first, "overlap", 0.5 * p.hc)
    assert half["normal_force"] == pytest.approx(p.f_comp * half["overlap"] / p.hc, rel=1e-9)
    deepest = max(first, key=lambda r: r["overlap"])
    assert deepest["normal_force"] == pytest.approx(p.f_comp + p.core_kn * (deepest["overlap"] - p.hc), rel=1e-9)
    hardening = [r for r in rows if r["real"] and r["stage"] == "hardening"]
    s = -hardening[len(hardening) // 2]["overlap"]
    assert -hardening[len(hardening) // 2]["normal_force"] == pytest.approx(p.f0 + (p.f_ten - p.f0) * s / p.d1, rel=1e-9)
    peak = min(r["normal_force"] for r in rows if r["real"])
    assert peak == pytest.approx(-p.f_ten, rel=2e-3)  # the bridge's peak tension, at s = D_1


def test_eq3_read_in_kpa_moves_the_bridge_peak_to_the_hand_worked_gap(O):
    """Eq. 3 with tau_0 in kPa (eq3StressUnit=1000, docs/contact-law.md's open choice): the bridge's tension
    peaks at D_1 = 0.0375 (tau_0/1000 + 9) (V/r*^3) r*, worked here by hand from the material, not the reference
    law; D_f does not depend on the unit."""
    m = kin.material(eq3StressUnit=1000.0)
    driver, ids = kin.pair_scene(m, m)
    r = 2.5e-3  # outer radius of both particles (pair_scene's default core plus the shell)
    x = m["liquidVolume"] / r ** 3
    d1_kpa = 0.0375 * (m["dynamicYieldStress"] / 1000 + 9) * x * r
    d1_pa = 0.0375 * 18 * x * r
    p = ref.particle_pair(m, m, r, r)
    assert p.d1 == pytest.approx(d1_kpa, rel=1e-12) and d1_kpa < 0.6 * d1_pa
    full_cycle(driver, p)
    assert compare_with_reference(driver.rows, p) > 10000
    pulled = [row for row in driver.rows if row["real"] and row["overlap"] < 0]
    peak = min(pulled, key=lambda row: row["normal_force"])
    assert -peak["overlap"] == pytest.approx(d1_kpa, abs=2 * kin.DT * driver.speed)


def test_rupture_at_df_deletes_the_interaction_and_recontact_starts_afresh(O):
    driver, p = cycled_pair()
    rows = driver.rows
    # the interaction is real at every step with a gap below D_f and gone at the first one beyond
    broke = next(k for k in range(1, len(rows)) if rows[k - 1]["real"] and not rows[k]["real"] and k > 4000)
    last_gap = -rows[broke - 1]["overlap"]
    assert last_gap < p.df
    assert last_gap + kin.DT * driver.speed >= p.df - 1e-12
    assert all(np.allclose(r["force"], 0) for r in rows[broke:broke + 100])
    # re-contact: a new interaction when the shells touch again, on the virgin loading line
    again = next(r for r in rows[broke:] if r["real"])
    assert 0 < again["overlap"] <= kin.DT * driver.speed + 1e-12
    assert again["stage"] == "shellLoading"
    assert again["phys"].maxOverlap == pytest.approx(rows[-1]["overlap"])


def test_swapping_the_two_bodies_gives_the_same_result(O):
    a, b = kin.material(shellThickness=0.4e-3), kin.material(shellThickness=0.6e-3, maxCompForce=0.012, shellKn=700)
    histories = []
    for order in (("a", "b"), ("b", "a")):
        driver, ids = kin.pair_scene(a, b, core1=2.5e-3, core2=1.6e-3, order=order)
        p = ref.particle_pair(a, b, 2.9e-3, 2.2e-3)
        full_cycle(driver, p)
        histories.append(np.array([r["force"] for r in driver.rows]))
        assert compare_with_reference(driver.rows, p) > 10000
    np.testing.assert_allclose(histories[0], histories[1], rtol=1e-12, atol=1e-15)


@pytest.mark.parametrize("kind", ["wall", "facet", "box"])
def test_particle_wall_contact_follows_the_documented_law(O, kind):
    m = kin.material()
    driver, pid = kin.wall_scene(m, kind=kind, walls=dict(wallDampingRatio=0.0))
    p = ref.particle_wall(m, 2.5e-3)
    gap0 = 0.05e-3
    driver.leg(MINUS_X, gap0 + p.hc + 0.1e-3)   # shell, then core against the wall
    driver.leg(X, 0.2e-3)                       # unloading: elastic down to zero force, no tension
    driver.leg(MINUS_X, 0.1e-3)                 # reloading
    driver.leg(X, 0.4e-3)                       # leave the wall: contact deleted at h < 0
    driver.leg(MINUS_X, 0.3e-3)                 # touch again
    rows = driver.rows
    assert compare_with_reference(rows, p) > 2000
    stages = {r["stage"] for r in rows if r["real"]}
    assert stages >= {"shellLoading", "coreLoading", "elastic"}
    assert min(r["normal_force"] for r in rows if r["real"]) >= 0  # a wall never pulls
    assert all(r["overlap"] >= 0 for r in rows if r["real"])
    gone = [k for k in range(1, len(rows)) if rows[k - 1]["real"] and not rows[k]["real"]]
    assert len(gone) == 1
    assert next(r for r in rows[gone[0]:] if r["real"])["stage"] == "shellLoading"


def test_viscous_normal_force_is_the_documented_damping(O):
    beta = 0.4
    m = kin.material(normalDampingRatio=beta)
    driver, ids = kin.pair_scene(m, m)
    p = ref.particle_pair(m, m, 2.5e-3, 2.5e-3)
    driver.leg(MINUS_X, 0.05e-3 + 0.3e-3)
    c_n = 2 * beta * math.sqrt(kin.reduced_mass(ids["a"], ids["b"]) * p.kn)
    loading = [r for r in driver.rows if r["real"]][5:]
    for r in loading:  # virgin loading at closing speed v: F = k_l h + c_n v
        assert r["normal_force"] == pytest.approx(p.k_load * r["overlap"] + c_n * driver.speed, rel=1e-9)


def test_shear_flow_is_bingham_and_its_dissipation_matches_the_work_done(O):
    m = kin.material(shellKs=2500.0)
    driver, ids = kin.pair_scene(m, m, ratcheting=False)
    O.trackEnergy = True
    p = ref.particle_pair(m, m, 2.5e-3, 2.5e-3)
    driver.leg(MINUS_X, 0.05e-3 + 0.25e-3)       # inside the shells
    start = len(driver.rows)
    driver.speed = 0.001  # slow enough that the flowing (Bingham) force stays below the static yield force
    driver.leg(Y, 0.1e-3)
    shear = driver.rows[start:]
    size = [kin.norm(r["shear_force"]) for r in shear]
    # elastic up to the static yield force tau_s A, then flow
    first_slip = next(k for k, r in enumerate(shear) if r["sliding"])
    assert max(size) <= p.tau_s * p.area * (1 + 1e-9)
    assert max(size[:first_slip]) == pytest.approx(p.tau_s * p.area, rel=0.02)
    flowing = [(r, f) for r, f in zip(shear, size) if r["sliding"]][5:]
    assert len(flowing) > 1000
    for r, f in flowing:
        assert f == pytest.approx(ref.bingham_shear_force(p, r["overlap"], r["shear_speed"]), rel=1e-6)
    # Energy: the work of the shear force on the moving particle = shear dissipation + stored elastic energy.
    work = sum(-0.5 * (r0["shear_force"] + r1["shear_force"]).dot(r1["vel"]) * kin.DT
               for r0, r1 in zip(shear[:-1], shear[1:]))  # trapezoid rule over the steps
    phys = shear[-1]["phys"]
    stored = phys.shearForce.dot(phys.shearForce) / (2 * phys.ks)
    assert phys.shearDissipation + stored == pytest.approx(work, rel=1e-3)
    assert O.energy["hcssShearDissip"] == pytest.approx(phys.shearDissipation, rel=1e-9)
    # and the dissipation is the integral of the Bingham force over the slip
    bingham = sum(ref.bingham_shear_force(p, r["overlap"], r["shear_speed"]) * r["shear_speed"] * kin.DT
                  for r, f in flowing)
    assert bingham <= phys.shearDissipation
    assert bingham == pytest.approx(phys.shearDissipation, rel=0.1)


def test_normal_hysteresis_loop_dissipates_its_enclosed_area(O):
    m = kin.material()
    driver, ids = kin.pair_scene(m, m)
    O.trackEnergy = True
    p = ref.particle_pair(m, m, 2.5e-3, 2.5e-3)
    h_max = 0.3e-3
    driver.leg(MINUS_X, 0.05e-3 + h_max)
    f_max = p.k_load * h_max
    driver.leg(X, f_max / p.kn)                 # unload elastically to zero force
    phys = [r for r in driver.rows if r["real"]][-1]["phys"]
    assert abs(phys.elastoPlasticForce) <= p.kn * kin.DT * driver.speed * (1 + 1e-6)  # the last step's record lags one step
    # area between the loading line (slope k_l) and the unloading line (slope kn)
    area = 0.5 * p.k_load * h_max ** 2 - 0.5 * f_max ** 2 / p.kn
    assert phys.normalDissipation == pytest.approx(area, rel=5e-3)
    assert O.energy["hcssNormalDissip"] == pytest.approx(phys.normalDissipation, rel=1e-9)


@pytest.mark.parametrize("comp_factor", [1.0, 17.0])
def test_calibrated_compression_leaves_the_bridge_at_the_pastes_tensile_yield(O, comp_factor):
    """The slump calibration raises F_max,comp (17 x von Mises at `quick`); the paste bridge still pulls
    at most sqrt(3) tau_0 pi R^2, the paste's von Mises tensile yield on the contact (hcss step 4)."""
    import yade

    from extrudem.model import hcss, mix
    rheology = mix.get_mix("M1").rheology
    core, shell = 2e-3, 1.5e-3
    von_mises = math.sqrt(3) * rheology.dynamic_yield_stress * math.pi * core ** 2
    m = hcss.contact_parameters(rheology, core, shell, density=2466.0, max_comp_force=comp_factor * von_mises)
    m["normalDampingRatio"] = 0.0  # the rate-independent bridge only
    gap = 0.05e-3
    driver, _ = kin.pair_scene(m, m, core, core, gap)
    driver.speed = 0.01
    driver.leg(MINUS_X, gap + 0.3 * shell)         # into the shells, not the cores
    pressed = max(r["normal_force"] for r in driver.rows if r["real"])
    _, df = hcss.bridge_distances(yade.HcssMat(**m), core + shell)
    driver.leg(X, 0.3 * shell + df + 0.1e-3)       # pull apart beyond rupture
    tension = -min(r["normal_force"] for r in driver.rows if r["real"])
    assert pressed == pytest.approx(0.3 * comp_factor * von_mises, rel=0.02)  # the calibrated shell
    assert tension == pytest.approx(von_mises, rel=0.01)
    assert not driver.rows[-1]["real"]  # the bridge broke at D_f
