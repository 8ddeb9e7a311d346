"""Slump test at the `test` preset: mass conserved, slump falling as the yield stress rises."""
import math

import numpy as np
import pytest

from extrudem.model import hcss, mix
from extrudem.experiments import slump


def run(O, factor):
    base = mix.get_mix("M1").rheology
    rheology = hcss.Rheology(base.static_yield_stress * factor, base.dynamic_yield_stress * factor,
                             base.plastic_viscosity)
    O.reset()
    # F_max,comp held at the order the slump calibration gives at this preset (0.53 N, issue 5's note),
    # so that only the yield stresses change; the porosity adjustment then fills the cone to its top
    handle = slump.build(O, "M1", "test", seed=1, rheology=rheology, max_comp_force=0.5)
    return handle, slump.run(O, handle)


def full_to_the_top(fill_height, concrete):
    """The cone full: the top particle's centre at the rim or below it within 2 cm (a rough surface of coarse
    particles), its top up to a radius above it, plus 1 % of the height for the rebound of shells that a
    lightened specimen (scene.reweigh) squeezes less (0.2 mm in the first run, factor 0.25)."""
    r_max = float(max(concrete.sizes.outer_radii))
    return slump.CONE["height"] - 0.02 <= fill_height <= 1.01 * slump.CONE["height"] + r_max


def test_slump_falls_as_the_yield_stress_rises_and_mass_is_conserved(O):
    slumps = []
    flows = []
    for factor in (0.25, 1.0, 4.0):  # far apart: a coarse packing's slump scatters by ~2 cm with the seed
        handle, r = run(O, factor)
        assert r["mass_after_kg"] == pytest.approx(r["mass_before_kg"], rel=1e-12)
        assert len(handle.forces_before_lift) > r["particles"]
        # porosity at the target (PFC's definition, within one particle) or, packed denser, lightened to it:
        # either way the specimen weighs what the mix's concrete filling the cone weighs (bulk density x cone
        # volume) and fills the cone to its top (centres at most at the rim, a particle up to its radius above)
        one = 4 / 3 * math.pi * float(max(handle.concrete.sizes.outer_radii)) ** 3 / handle.region.volume
        if r["density_scaling"] == 1:
            assert r["porosity_reached"] and r["pfc_porosity"] == pytest.approx(0.1, abs=0.005), (factor, r)
        else:
            assert r["pfc_porosity"] < 0.1 and r["density_scaling"] == pytest.approx(0.9 / (1 - r["pfc_porosity"]))
        cone_mass = mix.get_mix("M1").density * handle.region.volume
        assert r["mass_before_kg"] == pytest.approx(cone_mass, rel=0.005 / 0.9 + one)
        assert full_to_the_top(r["fill_height_m"], handle.concrete), (factor, r)
        assert 0 < r["porosity"] < 0.3
        h = r["history"]  # the whole test: starts from the filled cone, ends after the cone is off
        # ASTM C143: the slump is read from the cone's top, 300 mm, not from the specimen's
        assert h["time_s"][0] == 0 and h["slump_m"][0] == pytest.approx(slump.CONE["height"] - r["fill_height_m"],
                                                                        abs=1e-9)
        assert h["slump_flow_m"][0] <= slump.CONE["bottom_diameter"] + 1e-9
        assert all(b > a for a, b in zip(h["time_s"], h["time_s"][1:])) and h["time_s"][-1] >= slump.LIFT_TIME
        assert (h["slump_m"][-1], h["slump_flow_m"][-1]) == (r["slump_m"], r["slump_flow_m"])  # its end is the result
        assert r["ended_by"] in ("unbalanced force", "time cap", "shape at rest")
        slumps.append(r["slump_m"])
        flows.append(r["slump_flow_m"])
        # read from the rim (ASTM C143): a paste that stands reads its top particle's height above the rim, negative
        assert -(0.01 * slump.CONE["height"] + float(max(handle.concrete.sizes.outer_radii))) < r["slump_m"] \
            < slump.CONE["height"]
        assert r["slump_flow_m"] > slump.CONE["bottom_diameter"] * 0.9
    assert slumps[0] > slumps[1] > slumps[2], slumps
    assert flows[0] > flows[1] > flows[2], flows
    with pytest.raises(RuntimeError, match="has run already"):  # its cone is lifted and gone: not a test to repeat
        slump.run(O, handle)


def test_the_shape_rests_only_when_it_stood_still_for_the_whole_window_after_the_lift():
    """``slump.at_rest``: slump and slump flow each within 1 mm over the last 0.5 s, all of it after the lift; the
    cases by construction, not by a run: a shape still since before the lift's end, one that stops after it, a
    creep just faster and just slower than 1 mm per window, and a spread that still moves under a standing top."""
    def history(until, slump_of_t, flow_of_t, dt=0.05):
        return [(t, slump_of_t(t), flow_of_t(t)) for t in np.arange(0.0, until + 1e-9, dt)]
    still = (lambda t: 0.15, lambda t: 0.37)
    lift_end = slump.LIFT_TIME
    assert not slump.at_rest(history(5.3, *still), lift_end)  # the window reaches into the lift
    assert slump.at_rest(history(5.5, *still), lift_end)
    stops = (lambda t: 0.15 + 0.05 * min(t, 5.3), lambda t: 0.37)  # 5 mm per 0.1 s until 5.3 s
    assert not slump.at_rest(history(5.7, *stops), lift_end) and slump.at_rest(history(5.85, *stops), lift_end)
    for rate, rests in ((2.1e-3, False), (1.9e-3, True)):  # [m/s]: 1.05 and 0.95 mm in 0.5 s
        assert slump.at_rest(history(6.0, lambda t: 0.15 + rate * t, still[1]), lift_end) is rests
        assert slump.at_rest(history(6.0, still[0], lambda t: 0.37 + rate * t), lift_end) is rests


@pytest.mark.xfail(strict=True, reason="the case as first written, kept after it failed: 10 mm/s until 5.3 s moves the "
                   "slump by exactly 1 mm in the window 5.2-5.7 s, and at_rest (span < 1 mm) measured True there: "
                   "floating point puts the span at 0.99999... mm. The case sits on the threshold; the test above "
                   "uses 50 mm/s instead")
def test_a_shape_that_stops_at_exactly_the_threshold_is_not_at_rest_within_the_window():
    history = [(t, 0.15 + 0.01 * min(t, 5.3), 0.37) for t in np.arange(0.0, 5.7 + 1e-9, 0.05)]
    assert not slump.at_rest(history, slump.LIFT_TIME)


def test_bad_preset_and_mix_are_rejected_before_building(O):
    with pytest.raises(ValueError, match=r"preset='fast': must be one of test, quick, paper"):
        slump.build(O, "M1", "fast")
    with pytest.raises(ValueError, match=r"mix='M7'"):
        slump.build(O, "M7", "test")
    for bad in (0.5, 6.5):  # a resolution study's factor: 1 (real sizes) to 6
        with pytest.raises(ValueError, match=rf"scale={bad}: must be 1 to 6"):
            slump.build(O, "M1", "test", scale=bad)
    assert len(O.bodies) == 0


def test_a_scale_replaces_the_presets_coarse_graining_and_nothing_else():
    """The resolution study's override (bench/resolution.py): the sizes at the factor asked, the preset's settling
    and times kept; none or 0 is the preset's own."""
    quick = slump.preset("quick")
    assert slump.preset("quick", None) == quick and slump.preset("quick", 0) == quick
    fine = slump.preset("quick", 2.0)
    assert fine.pop("scale") == 2.0 and quick.pop("scale") == 3.0
    assert fine == quick
    sizes = {f: mix.core_sizes(mix.get_mix("M1"), slump.CONE_VOLUME, scale=f, seed=1) for f in (2.0, 4.0)}
    # the cores scale with the factor (the largest at most 4.75 mm times it), and at each factor the shells fill the
    # cone to the porosity 0.1 (Sec. 3.3.1), with about 8 times the particles at half the factor
    for f, s in sizes.items():
        assert max(s.diameters) <= f * 4.75e-3 + 1e-12 and max(s.diameters) > 0.8 * f * 4.75e-3
        solid = float(np.sum(4 / 3 * math.pi * (s.diameters / 2 + s.shell_thickness) ** 3))
        assert solid == pytest.approx(0.9 * slump.CONE_VOLUME, rel=1e-3)
    assert 6 < len(sizes[2.0].diameters) / len(sizes[4.0].diameters) < 10


def test_a_paste_that_squeezes_still_fills_the_cone_and_weighs_the_concrete(O):
    """The starting F_max,comp (factor 1, the von Mises value) is weak enough at `test` that the cone's weight
    squeezes the shells below the target porosity (chosen so: with it the old rule removed 111 particles and
    left a 218 mm specimen, docs/scenarios.md). The cone must stay full, the specimen weigh the concrete of the
    cone, and the lightened particles be a scene of their own: time step and contact damping from their masses."""
    import yade
    O.reset()
    handle = slump.build(O, "M1", "test", seed=1, comp_factor=1.0)
    c = handle.concrete
    assert c.density_scaling < 1 and c.pfc_porosity < 0.1 - 0.005, (c.density_scaling, c.pfc_porosity)
    assert c.density_scaling == pytest.approx(0.9 / (1 - c.pfc_porosity), rel=1e-12)
    assert full_to_the_top(c.fill_height, c)
    assert c.mass(O) == pytest.approx(mix.get_mix("M1").density * slump.CONE_VOLUME, rel=1e-9)
    bodies = [O.bodies[i] for i in c.ids]
    for b in bodies:  # every particle of the one (scaled) density; inertia of a solid sphere
        volume = 4 / 3 * math.pi * b.shape.radius ** 3
        assert b.state.mass == pytest.approx(c.material.density * volume, rel=1e-12)
        assert b.state.inertia[0] == pytest.approx(0.4 * b.state.mass * b.shape.radius ** 2, rel=1e-12)
    # the particle density is the concrete's over (1 - n) at the porosity n reached, and the time step is that of
    # the grading's smallest particle at this density
    assert c.material.density == pytest.approx(mix.get_mix("M1").density / (1 - c.pfc_porosity), rel=1e-12)
    smallest = float(min(c.sizes.diameters)) / 2 + c.material.shellThickness
    mass = c.material.density * 4 / 3 * math.pi * smallest ** 3
    assert O.dt == pytest.approx(hcss.TIME_STEP_SAFETY * math.sqrt(mass / c.material.coreKn), rel=1e-9)
    beta = c.material.normalDampingRatio
    checked = 0
    for i in O.interactions:
        if isinstance(i.phys, yade.HcssPhys) and not i.phys.wallContact:
            m1, m2 = O.bodies[i.id1].state.mass, O.bodies[i.id2].state.mass
            assert i.phys.normalDamping == pytest.approx(2 * beta * math.sqrt(m1 * m2 / (m1 + m2) * i.phys.kn), rel=1e-9)
            checked += 1
    assert checked > len(c.ids)
