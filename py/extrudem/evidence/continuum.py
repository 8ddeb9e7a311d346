"""Continuum estimates beside the DEM: what a yield-stress fluid would do in the same tests.

Slump (Schowalter & Christensen, J. Rheol. 42 (1998) 865, the cone version of Pashias et al.,
J. Rheol. 40 (1996) 1179; the stress distribution is the paper's Eq. 5). In the undeformed cone the
shear stress at height z is tau(z) = W(z) / (2 pi r(z)^2), W(z) the weight above z. Above the height
z_0 where tau = tau_0 the material does not yield and moves down as a plug. Below it every layer
yields and spreads until its stress is tau_0: its new area is W(z) / (2 tau_0), and keeping its
volume its thickness becomes dz' = 2 tau_0 pi r(z)^2 dz / W(z). So
    slump = z_0 - integral_0^z_0 2 tau_0 pi r(z)^2 / W(z) dz,
    spread diameter = 2 sqrt(W(0) / (2 pi tau_0))   (the bottom layer's area),
with tau_0 the dynamic yield stress (as in the calibration). For a cylinder this is Pashias's
s/H = 1 - 2 tau' (1 - ln 2 tau'), tau' = tau_0 / (rho g H).

Extrusion (Benbow & Bridgwater, Paste Flow and Extrusion, Oxford 1993, Eq. for a square-entry die;
applied to cementitious pastes by Perrot et al., Cem. Concr. Res. 37 (2007) 1412; Khelifi et al.,
Mater. Struct. 46 (2013) 1103). The pressure to push a paste from the barrel (D_0) through an
orifice (D) without a die land is
    P = 2 (sigma_0 + alpha V) ln(D_0 / D),
with the uniaxial yield stress sigma_0 = sqrt(3) tau_0 (von Mises) and the rate term taken from the
Bingham viscosity, alpha V = sqrt(3) mu_p (2 V / D), V the exit velocity (barrel speed x (D_0/D)^2)
and 2 V / D our choice of representative strain rate at the exit. The force on the piston is
P pi D_0^2 / 4. Barrel-wall friction (Benbow-Bridgwater's 4 tau_w L / D term) is left out: a smooth,
lubricated barrel. Both estimates ignore the aggregates, so where the DEM force is far above them the
grains' jamming, not the paste, carries the load.
"""
import math

from scipy.integrate import quad
from scipy.optimize import brentq

from extrudem.presets import PISTON_SPEED
from extrudem.validate import require

G = 9.81


def _frustum(height, r_bottom, r_top):
    def radius(z):
        return r_bottom + (r_top - r_bottom) * z / height

    def weight_above(z, rho):
        r = radius(z)
        return rho * G * math.pi * (height - z) / 3 * (r * r + r * r_top + r_top * r_top)
    return radius, weight_above


def slump(yield_stress, density, height=0.3, r_bottom=0.1, r_top=0.05):
    """(slump [m], spread diameter [m]) of a yield-stress fluid released from the cone (module doc)."""
    require("yield_stress", yield_stress, yield_stress > 0, "> 0 Pa")
    require("density", density, density > 0, "> 0 kg/m^3")
    radius, weight = _frustum(height, r_bottom, r_top)

    def excess(z):
        return weight(z, density) / (2 * math.pi * radius(z) ** 2) - yield_stress
    if excess(0.0) <= 0:
        return 0.0, 2 * r_bottom
    z0 = brentq(excess, 0.0, height, xtol=1e-12)
    yielded, _ = quad(lambda z: 2 * yield_stress * math.pi * radius(z) ** 2 / weight(z, density), 0.0, z0, limit=200)
    spread = 2 * math.sqrt(weight(0.0, density) / (2 * math.pi * yield_stress))
    return z0 - yielded, spread


def extrusion_force(yield_stress, plastic_viscosity, outlet, barrel=0.050, piston_speed=PISTON_SPEED):
    """Benbow-Bridgwater piston force [N] (module doc); diameters [m], speed [m/s]."""
    require("outlet", outlet, 0 < outlet < barrel, f"in (0, {barrel}) m")
    require("piston_speed", piston_speed, piston_speed > 0, "> 0 m/s")
    exit_velocity = piston_speed * (barrel / outlet) ** 2
    sigma = math.sqrt(3) * (yield_stress + plastic_viscosity * 2 * exit_velocity / outlet)
    pressure = 2 * sigma * math.log(barrel / outlet)
    return pressure * math.pi * barrel ** 2 / 4
