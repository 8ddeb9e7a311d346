"""Slump calibration of F_max,comp, the paper's four steps (Sec. 3.3.1, Eq. 5, Fig. 7).

1. Eq. (5) gives the shear stress in the undeformed cone at height Z,
       tau_z = rho g / 6 * (H - Z) / r_z^2 * (r_z^2 + r_z r_t + r_t^2),
   the weight of the frustum above Z over the section's area, halved (Tresca). We read the paper's
   r_c as r_z, the radius at height Z: the formula is then the standard slump-cone stress
   distribution (Schowalter & Christensen; Roussel & Coussot) that the paper cites through [26].
2. The yield height Z_y solves tau_z = tau_0 (the dynamic yield stress), by bisection.
3. A slump simulation gives the normal contact forces against height (``simulate`` callback).
4. In each 10 mm height band the mean of the largest forces (the paper: "the average contact force
   of the highest 10 points"); the band containing Z_y gives F_max,comp.
All in SI units.
"""

import math

import numpy as np
from scipy.optimize import brentq

from extrudem.validate import require

G = 9.81


def cone_stress(z, density, height=0.3, r_bottom=0.1, r_top=0.05, g=G):
    """tau_z [Pa] of Eq. (5) at height z [m] above the base of the cone."""
    require("z", z, 0 <= z <= height, f"in [0, {height}] m")
    r_z = r_bottom + (r_top - r_bottom) * z / height
    return density * g / 6 * (height - z) / r_z ** 2 * (r_z ** 2 + r_z * r_top + r_top ** 2)


def yield_height(yield_stress, density, height=0.3, r_bottom=0.1, r_top=0.05, g=G):
    """Height Z_y [m] where tau_z = tau_0; 0 when even the base is below the yield stress (no slump)."""
    require("yield_stress", yield_stress, yield_stress > 0, "> 0 Pa")
    f = lambda z: cone_stress(z, density, height, r_bottom, r_top, g) - yield_stress
    if f(0.0) <= 0:
        return 0.0
    return brentq(f, 0.0, height, xtol=1e-12)


def band_peak_forces(heights, forces, band=0.010, top=10):
    """[(band centre [m], mean of the ``top`` largest forces [N])] per ``band`` of height."""
    heights, forces = np.asarray(heights, float), np.asarray(forces, float)
    require("band", band, band > 0, "> 0 m")
    require("top", top, top >= 1, ">= 1")
    out = []
    if len(heights) == 0:
        return out
    k = np.floor(heights / band).astype(int)
    for b in np.unique(k):
        f = np.sort(forces[k == b])[::-1][:top]
        out.append(((b + 0.5) * band, float(np.mean(f))))
    return out


def _yield_band(bands, z_yield):
    """(centre [m], band-peak force [N]) of the band of ``band_peak_forces`` nearest Z_y."""
    require("contact forces", len(bands), len(bands) > 0, "some contacts in the cone")
    return min(bands, key=lambda b: abs(b[0] - z_yield))


def calibrated_force(heights, forces, z_yield, band=0.010, top=10):
    """Step 4: the band-peak force of the band holding Z_y."""
    return _yield_band(band_peak_forces(heights, forces, band, top), z_yield)[1]


def calibrate(mix, simulate, band=0.010, top=10, height=0.3, r_bottom=0.1, r_top=0.05):
    """The four steps. ``simulate(mix)`` returns (heights [m], normal forces [N]) of the contacts in
    the filled cone; ``height``, ``r_bottom``, ``r_top`` [m]: the specimen (the ASTM cone by default).
    Returns a dict with Z_y, tau at Z_y, the band profile and F_max,comp."""
    z = yield_height(mix.rheology.dynamic_yield_stress, mix.density, height, r_bottom, r_top)
    heights, forces = simulate(mix)
    bands = band_peak_forces(heights, forces, band, top)
    centre, f = _yield_band(bands, z)
    # how many contacts the top ``top`` were taken from: the statistic reaches further into the force distribution's
    # tail the more the band holds (finer particles: a resolution study's question)
    held = int(np.sum(np.floor(np.asarray(heights, float) / band) == math.floor(centre / band)))
    return {"yield_height_m": z, "stress_at_yield_height_Pa": cone_stress(z, mix.density, height, r_bottom, r_top),
            "bands": bands, "max_comp_force_N": f, "band_contacts": held}


# The calibrated factor k (F_max,comp over the von Mises start) against the coarse-graining factor s of the cone it
# was calibrated on (docs/resolution.md): log k = 3.32 - 0.46 (+- 0.12) log s over 12 calibrations of M1 at s = 2 to 4,
# fitted before the `paper` calibration, which measured 26.28 at s = 1 (packing 1) where the law gave 27.5. Why k
# moves: the band at the yield height holds about s^-2 more contacts at finer sizes, and the mean of its 10 largest
# forces reaches further into their distribution's tail.
FACTOR_SCALE_EXPONENT = 0.46


def check_scale(name, value):
    """ParameterError naming ``name`` unless ``value`` is a coarse-graining factor, in (0, 10]."""
    return require(name, value, 0 < value <= 10, "in (0, 10] (a coarse-graining factor)")


def factor_at_scale(factor, calibrated_at, particles_at, exponent=FACTOR_SCALE_EXPONENT):
    """The calibrated factor for particles coarse-grained by ``particles_at`` (1: real sizes), from a calibration
    made at ``calibrated_at``: k (s_cal / s_run)^exponent. The paper calibrates and extrudes at the same (real) sizes;
    a `quick` campaign calibrates at s = 3 and extrudes real-size particles, whose shells the real sizes' factor
    holds together."""
    check_scale("calibrated_at", calibrated_at)
    check_scale("particles_at", particles_at)
    require("factor", factor, factor > 0, "> 0 (a calibrated F_max,comp factor)")
    return float(factor) * (calibrated_at / particles_at) ** exponent
