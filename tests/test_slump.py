"""Slump test at the `test` preset: mass conserved, slump falling as the yield stress rises."""
import math

import pytest

from extrudem import hcss, mix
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


def test_slump_falls_as_the_yield_stress_rises_and_mass_is_conserved(O):
    slumps = []
    flows = []
    for factor in (0.25, 1.0, 4.0):  # far apart: a coarse packing's slump scatters by ~2 cm with the seed
        handle, r = run(O, factor)
        assert r["mass_after_kg"] == pytest.approx(r["mass_before_kg"], rel=1e-12)
        assert len(handle.forces_before_lift) > r["particles"]
        # porosity at the target (PFC's definition, within one particle), and so the specimen
        # weighs what the mix's concrete filling the cone weighs (bulk density x cone volume)
        one = 4 / 3 * math.pi * float(max(handle.concrete.sizes.outer_radii)) ** 3 / handle.region.volume
        assert r["porosity_reached"] and r["pfc_porosity"] == pytest.approx(0.1, abs=0.005), (factor, r)
        cone_mass = mix.get_mix("M1").density * handle.region.volume
        assert r["mass_before_kg"] == pytest.approx(cone_mass, rel=0.005 / 0.9 + one)
        if r["particles_removed"] == 0:  # full to the top
            assert r["fill_height_m"] == pytest.approx(slump.CONE["height"], abs=0.02)
        else:  # packed denser than the target (a weak paste rearranges under its weight): the top lies lower
            assert factor < 1 and r["fill_height_m"] < slump.CONE["height"] - 0.01, (factor, r)
        assert 0 < r["porosity"] < 0.3
        h = r["history"]  # during the lift: starts from the filled cone, ends when the cone is off
        assert h["time_s"][0] == 0 and h["slump_m"][0] == pytest.approx(0.0, abs=1e-9)
        assert h["slump_flow_m"][0] <= slump.CONE["bottom_diameter"] + 1e-9
        assert all(b > a for a, b in zip(h["time_s"], h["time_s"][1:])) and h["time_s"][-1] >= slump.LIFT_TIME
        slumps.append(r["slump_m"])
        flows.append(r["slump_flow_m"])
        assert 0 < r["slump_m"] < slump.CONE["height"]
        assert r["slump_flow_m"] > slump.CONE["bottom_diameter"] * 0.9
    assert slumps[0] > slumps[1] > slumps[2], slumps
    assert flows[0] > flows[1] > flows[2], flows


def test_bad_preset_and_mix_are_rejected_before_building(O):
    with pytest.raises(ValueError, match=r"preset='fast': must be one of test, quick, paper"):
        slump.build(O, "M1", "fast")
    with pytest.raises(ValueError, match=r"mix='M7'"):
        slump.build(O, "M7", "test")
    assert len(O.bodies) == 0
