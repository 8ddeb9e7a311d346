"""Slump test at the `test` preset: mass conserved, slump falling as the yield stress rises."""

import pytest

from extrudem import hcss, mix, slump


def run(O, factor):
    base = mix.get_mix("M1").rheology
    rheology = hcss.Rheology(base.static_yield_stress * factor, base.dynamic_yield_stress * factor,
                             base.plastic_viscosity)
    O.reset()
    handle = slump.build(O, "M1", "test", seed=1, rheology=rheology)
    return handle, slump.run(O, handle)


def test_slump_falls_as_the_yield_stress_rises_and_mass_is_conserved(O):
    slumps, porosities = [], []
    flows = []
    for factor in (0.25, 1.0, 4.0):  # far apart: a coarse packing's slump scatters by ~2 cm with the seed
        handle, r = run(O, factor)
        assert r["mass_after_kg"] == pytest.approx(r["mass_before_kg"], rel=1e-12)
        assert len(handle.forces_before_lift) > r["particles"]
        assert 0 < r["porosity"] < 0.3
        porosities.append(r["porosity"])
        slumps.append(r["slump_m"])
        flows.append(r["slump_flow_m"])
        assert 0 < r["slump_m"] < slump.CONE["height"]
        assert r["slump_flow_m"] > slump.CONE["bottom_diameter"] * 0.9
    assert slumps[0] > slumps[1] > slumps[2], slumps
    assert flows[0] > flows[1] > flows[2], flows
    # a weaker paste lets the same weight squeeze the shells further: a denser packing
    assert porosities[0] < porosities[1] < porosities[2], porosities


def test_bad_preset_and_mix_are_rejected_before_building(O):
    with pytest.raises(ValueError, match=r"preset='fast': must be one of \['paper', 'quick', 'test'\]"):
        slump.build(O, "M1", "fast")
    with pytest.raises(ValueError, match=r"mix='M7'"):
        slump.build(O, "M7", "test")
    assert len(O.bodies) == 0
