"""Hard-core/soft-shell particles in YADE: parameters from rheology, particles, engines, time step.

Works inside YADE (``yade-extrudem`` scripts) and from Debian's python3 after ``import yade``.
The constitutive law itself is C++: ``HcssMat``, ``HcssPhys``, ``Ip2_HcssMat_HcssMat_HcssPhys``,
``Ip2_FrictMat_HcssMat_HcssPhys``, ``Law2_ScGeom_HcssPhys_HardCoreSoftShell`` (see their docs).
"""
import math
from dataclasses import dataclass

from extrudem.model.walls import WALL_SELF_AVOID
from extrudem.validate import require


@dataclass(frozen=True)
class Rheology:
    """Bingham rheology of the paste/concrete as a rheometer reports it."""
    static_yield_stress: float   # [Pa]
    dynamic_yield_stress: float  # [Pa]
    plastic_viscosity: float     # [Pa s]

    def __post_init__(self):
        require("dynamic_yield_stress", self.dynamic_yield_stress, self.dynamic_yield_stress > 0, "> 0 Pa")
        require("static_yield_stress", self.static_yield_stress,
                self.static_yield_stress >= self.dynamic_yield_stress, ">= dynamic_yield_stress")
        require("plastic_viscosity", self.plastic_viscosity, self.plastic_viscosity >= 0, ">= 0 Pa s")


def von_mises_comp_force(rheology, core_radius):
    """Starting F_max,comp [N]: sqrt(3) tau_0 pi R^2 (step 3 of contact_parameters)."""
    return math.sqrt(3.0) * rheology.dynamic_yield_stress * math.pi * core_radius ** 2


# The core's normal stiffness over the shell's elastic one: ours, the paper gives no k_n,c (docs/contact-law.md, "How
# rigid is the core": what it moves, and how deep cores overlap at the extrusion's loads). A stiffer core costs time
# steps as sqrt(ratio). The range: no core softer than its paste, and a step at most 100 times shorter than at 10.
CORE_RATIO = 10.0
CORE_RATIO_RANGE = (1.0, 1e5)


def check_core_ratio(value, name="core_ratio"):
    """ParameterError unless ``value`` is in CORE_RATIO_RANGE."""
    low, high = CORE_RATIO_RANGE
    require(name, value, low <= value <= high, f"in [{low:g}, {high:g}] (the core's stiffness over the elastic shell's)")
    return value


def contact_parameters(rheology, core_radius, shell_thickness, density, coordination=6.0,
                       unloading_ratio=10.0, core_ratio=CORE_RATIO, shear_ratio=0.5, contact_angle=0.0,
                       bridge_core_radius=None, max_comp_force=None, max_tensile_force=None):
    """HcssMat attributes derived from measured rheology and particle size, step by step.

    1. Paste area of a contact: A = pi R^2 (R = ``core_radius`` [m], equal particles).
    2. Shear strengths are the rheometer's stresses themselves (the law multiplies them by A):
       static and dynamic yield stress [Pa], plastic viscosity [Pa s].
    3. Compressive force at which the paste between two cores yields:
       F_max,comp = sqrt(3) tau_0 A — von Mises: a Bingham paste yields in uniaxial compression at
       sqrt(3) times its shear yield stress. This is the *starting value*; the slump calibration
       (paper Sec. 3.3.1, Eq. 5; :mod:`extrudem.experiments.calibration`) replaces it: pass ``max_comp_force``
       [N] and the stiffnesses of step 6 follow it.
    4. Tensile yield of the bridge F_0 = tau_0 A (the paste yields in tension at its shear yield
       stress, Tresca); its peak F_max,ten = sqrt(3) tau_0 A, the von Mises tensile yield of the paste
       across the contact, unless ``max_tensile_force`` [N] is given. The paper: F_max,ten = F_max,comp
       "in theory", which holds for the von Mises values (a Bingham paste yields in tension and in
       compression at the same sqrt(3) tau_0). The slump calibration replaces only F_max,comp: it measures
       the compressive forces of the granular skeleton under the cone's weight (the largest of a band,
       concentrated by force chains), not the strength of a paste bridge, which the paste's yield stress
       bounds. Why, with measurements: docs/contact-law.md, "Tension after the calibration".
    5. Bridge volume: each particle shares its shell V_s = 4/3 pi ((R+W)^3 - R^3) evenly among
       ``coordination`` bridges, each bridge drawing on two particles: V_liq = 2 V_s / z, with R =
       ``bridge_core_radius`` (default ``core_radius``). One material holds one V_liq: for a graded
       sample pass the smallest core, whose bridges hold the least paste and whose V_liq/r^3 is the
       largest, so that D_f > D_1 holds for every particle.
    6. Stiffnesses: the shell's virgin loading slope is 2 F_max,comp / W per shell; elastic
       unloading is ``unloading_ratio`` times steeper (paste is nearly incompressible once yielded);
       the core ``core_ratio`` times stiffer than the elastic shell; shear stiffness
       ``shear_ratio`` times the normal one. These ratios set how rigid the "rigid" parts are;
       they bound the time step (see :func:`critical_timestep`). ``core_ratio`` 10 is our choice (the
       paper gives no k_n,c): the slump does not move from 3 to 10, but the narrow-nozzle piston force
       does, by 1.75x from 10 to 40 (docs/contact-law.md, "How rigid is the core").
    Returns a dict of HcssMat keyword arguments (SI units).
    """
    require("core_radius", core_radius, core_radius > 0, "> 0 m")
    require("shell_thickness", shell_thickness, shell_thickness > 0, "> 0 m")
    require("density", density, density > 0, "> 0 kg/m^3")
    require("coordination", coordination, coordination >= 1, ">= 1")
    require("unloading_ratio", unloading_ratio, unloading_ratio >= 1, ">= 1")
    check_core_ratio(core_ratio)
    area = math.pi * core_radius ** 2
    von_mises = von_mises_comp_force(rheology, core_radius)
    f_comp = von_mises if max_comp_force is None else max_comp_force
    require("max_comp_force", f_comp, f_comp > 0, "> 0 N")
    f_ten = von_mises if max_tensile_force is None else max_tensile_force
    f_0 = rheology.dynamic_yield_stress * area
    require("max_tensile_force", f_ten, f_ten >= f_0, f">= F_0 = tau_0 pi R^2 = {f_0:.4g} N")
    rb = core_radius if bridge_core_radius is None else bridge_core_radius
    require("bridge_core_radius", rb, rb > 0, "> 0 m")
    shell_volume = 4.0 / 3.0 * math.pi * ((rb + shell_thickness) ** 3 - rb ** 3)
    shell_kn = unloading_ratio * 2.0 * f_comp / shell_thickness
    return dict(
        density=density,
        shellThickness=shell_thickness,
        staticYieldStress=rheology.static_yield_stress,
        dynamicYieldStress=rheology.dynamic_yield_stress,
        plasticViscosity=rheology.plastic_viscosity,
        maxCompForce=f_comp,
        maxTensileForce=f_ten,
        tensileYieldForce=f_0,
        liquidVolume=2.0 * shell_volume / coordination,
        contactAngle=contact_angle,
        shellKn=shell_kn,
        shellKs=shear_ratio * shell_kn,
        coreKn=core_ratio * shell_kn,
    )


def bridge_distances(material, r1, r2=None):
    """(D_1, D_f) [m] of Eqs. (3)-(4) as ``Ip2_HcssMat_HcssMat_HcssPhys`` reads them.

    r1, r2: outer radii [m]; the equations' r is their harmonic mean.
    """
    r2 = r1 if r2 is None else r2
    r = 2 * r1 * r2 / (r1 + r2)
    x = material.liquidVolume / r ** 3
    d1 = 0.0375 * min(material.dynamicYieldStress / material.eq3StressUnit + 9.0, 18.0) * x * r
    df = (1 + 0.5 * material.contactAngle) * x ** (1.0 / 3.0) * r
    return d1, df


def check_particle(material, radius):
    """Reject a sphere of outer ``radius`` [m] that the law cannot handle, naming the parameter.

    The shell must be thinner than the particle, and between two such particles the bridge must
    soften before it breaks (D_f > D_1, Eqs. 3-4).
    """
    require("radius", radius, radius > material.shellThickness,
            f"> shellThickness={material.shellThickness} m (a core inside the shell)")
    d1, df = bridge_distances(material, radius)
    require("liquidVolume", material.liquidVolume, df > d1,
            f"small enough that D_f > D_1 for outer radius {radius} m (now D_1={d1:.4g} m, D_f={df:.4g} m)")


def check_scene(omega=None):
    """check_particle() for every sphere of the scene that has an HcssMat; call it before O.run()."""
    import yade
    omega = omega or yade.O
    for b in omega.bodies:
        if b and isinstance(b.mat, yade.HcssMat) and isinstance(b.shape, yade.Sphere):
            try:
                check_particle(b.mat, b.shape.radius)
            except ValueError as e:
                raise type(e)(f"body #{b.id}: {e}") from None


def particle(center, core_radius, material, **kw):
    """A YADE sphere for a particle of core radius R: its radius is R + shellThickness."""
    from yade import utils
    require("core_radius", core_radius, core_radius > 0, "> 0 m")
    check_particle(material, core_radius + material.shellThickness)
    return utils.sphere(center, core_radius + material.shellThickness, material=material, **kw)


# The default ``safety`` of critical_timestep. Measured (bench/time_step.py, `test`, M1, whole runs on 3-6
# packings each): the slump, the slump flow and the 15 mm extrusion's force, mass and filament do not move beyond
# their packing scatter between 0.1 and 0.5, while the runs take 2-2.5 x less time at 0.5 than at 0.2
# (docs/performance.md has the table). 0.4 keeps a margin below the scheme's limit (see critical_timestep).
TIME_STEP_SAFETY = 0.4


def critical_timestep(material, core_radius, safety=None):
    """Stable step [s] from the stiffest contact: safety * sqrt(m / k_core), on the lightest particle.

    Between two equal particles the cores act in series (k_c/2) on the reduced mass m/2, so the
    contact's angular frequency is omega = sqrt(k_c / m), as for one particle of mass m on a rigid wall
    (stiffness k_c in series with the wall's 1e10 N/m). YADE's leapfrog (central-difference) scheme is
    stable while omega dt < 2, so a contact gets omega dt = ``safety`` and a particle pressed by n cores at
    once about safety sqrt(n): with the default 0.4, stable up to n = 25, beyond the 12 neighbours a sphere
    among equal or larger ones can touch; a core impact lasts pi / safety ~ 8 steps. ``safety`` default:
    TIME_STEP_SAFETY (0.2 until 2026-12-15).
    """
    safety = TIME_STEP_SAFETY if safety is None else safety
    require("safety", safety, 0 < safety <= 0.5, "in (0, 0.5]")
    radius = core_radius + material.shellThickness
    mass = material.density * 4.0 / 3.0 * math.pi * radius ** 3
    return safety * math.sqrt(mass / material.coreKn)


# The collider's bound enlargement, as a fraction of the smallest radius (YADE's default -0.5). Every pair of
# overlapping bounds is an interaction the loop visits each step; at -0.5 a settled `quick` slump holds 13 800
# for 5 700 real ones, and -0.1 makes the loop 1.09x cheaper there for a few more collider runs
# (docs/performance.md). It changes no force, only which distant pairs are listed.
VERLET_DIST = -0.1


def engines(effects=(), damping=0.0, gravity=(0, 0, -9.81), walls=None, avoid_granular_ratcheting=True):
    """YADE's standard engine list with the hard-core/soft-shell law.

    ``walls``: optional dict of Ip2_FrictMat_HcssMat_HcssPhys attributes;
    ``avoid_granular_ratcheting``: Ig2_Sphere_Sphere_ScGeom's option of that name. Returns
    (engine list, law): the law to add effects to later, e.g. ``law.effects = [...]``.
    """
    import yade
    wall_ip2 = yade.Ip2_FrictMat_HcssMat_HcssPhys(**(walls or {}))
    law = yade.Law2_ScGeom_HcssPhys_HardCoreSoftShell(effects=list(effects))
    return [
        yade.ForceResetter(),
        yade.InsertionSortCollider([yade.Bo1_Sphere_Aabb(), yade.Bo1_Facet_Aabb(), yade.Bo1_Box_Aabb(),
                                    yade.Bo1_Wall_Aabb()], verletDist=VERLET_DIST,
                                   avoidSelfInteractionMask=WALL_SELF_AVOID),  # wall spheres ignore walls
        yade.InteractionLoop(
            [yade.Ig2_Sphere_Sphere_ScGeom(avoidGranularRatcheting=avoid_granular_ratcheting), yade.Ig2_Facet_Sphere_ScGeom(), yade.Ig2_Box_Sphere_ScGeom(),
             yade.Ig2_Wall_Sphere_ScGeom()],
            [yade.Ip2_HcssMat_HcssMat_HcssPhys(), wall_ip2],
            [law],
        ),
        yade.HcssEffectsEndStep(),  # effects that change bodies (the drainage) do it here, between loop and Newton
        yade.NewtonIntegrator(damping=damping, gravity=gravity),
    ], law
