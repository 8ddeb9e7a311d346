"""Continuum estimates: the slump integral against Pashias's closed form, limits, Benbow-Bridgwater by hand."""
import math

import pytest

from extrudem.evidence import continuum


@pytest.mark.parametrize("tau", [50.0, 200.0, 600.0])
def test_cylinder_slump_is_pashias(tau):
    rho, H = 2200.0, 0.3
    s, spread = continuum.slump(tau, rho, H, 0.05, 0.05)  # a cylinder: r_top = r_bottom
    t = tau / (rho * 9.81 * H)
    assert s / H == pytest.approx(1 - 2 * t * (1 - math.log(2 * t)), rel=1e-8)  # Pashias et al. (1996)
    # the bottom layer carries the whole weight at tau_0 over its new area, halved (Eq. 5's Tresca)
    assert rho * 9.81 * math.pi * 0.05 ** 2 * H / (math.pi * (spread / 2) ** 2) / 2 == pytest.approx(tau, rel=1e-9)


def test_cone_slump_limits_and_order():
    rho = 2218.8
    base_stress = rho * 9.81 / 6 * 0.3 * 0.0175 / 0.01  # Eq. 5 at z = 0, hand-worked: 1904 Pa
    assert continuum.slump(base_stress * 1.01, rho) == (0.0, 0.2)  # never yields: no slump, no spread
    assert continuum.slump(1e-3, rho)[0] == pytest.approx(0.3, abs=1e-3)  # a fluid: falls flat
    values = [continuum.slump(t, rho)[0] for t in (100.0, 300.0, 900.0)]
    assert values[0] > values[1] > values[2] > 0


def test_benbow_bridgwater_by_hand():
    # D0 = 50 mm, D = 25 mm, V = 0.015 * 4 = 0.06 m/s, rate 2V/D = 4.8 1/s
    sigma = math.sqrt(3) * (300.0 + 100.0 * 4.8)
    expected = 2 * sigma * math.log(2.0) * math.pi * 0.05 ** 2 / 4
    assert continuum.extrusion_force(300.0, 100.0, 0.025) == pytest.approx(expected, rel=1e-12)
    forces = [continuum.extrusion_force(300.0, 100.0, d * 1e-3) for d in (15, 20, 25, 30, 35)]
    assert forces == sorted(forces, reverse=True)
    with pytest.raises(ValueError, match=r"outlet=0.06: must be in \(0, 0.05\) m"):
        continuum.extrusion_force(300.0, 100.0, 0.06)
