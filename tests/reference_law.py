"""The hard-core/soft-shell normal and tangential laws written out from their documentation
(Law2_ScGeom_HcssPhys_HardCoreSoftShell, Ip2_* docstrings), independently of the C++ code, as the
tests' oracle. Everything in SI units; forces positive in compression.
"""
import math
from dataclasses import dataclass


def series(a, b):
    return a * b / (a + b)


@dataclass
class ContactParameters:
    kn: float          # elastic shell stiffness [N/m]
    core_kn: float     # [N/m]
    ks: float          # [N/m]
    hc: float          # overlap where F_max,comp is reached [m]
    total_shell: float # W1 + W2 (W at a wall) [m]
    f_comp: float
    f_ten: float
    f0: float
    d1: float
    df: float
    area: float        # pi R*^2 [m^2]
    tau_s: float
    tau_0: float
    mu_p: float
    friction: float    # tan(phi) of cores, or wall friction
    wall: bool

    @property
    def k_load(self):
        return self.f_comp / self.hc


def particle_pair(m1, m2, r1, r2):
    """Parameters of a particle-particle contact from two material dicts and outer radii."""
    W1, W2 = m1["shellThickness"], m2["shellThickness"]
    R1, R2 = r1 - W1, r2 - W2
    rstar = 2 * r1 * r2 / (r1 + r2)
    x = 0.5 * (m1["liquidVolume"] + m2["liquidVolume"]) / rstar ** 3
    tau0 = 0.5 * (m1["dynamicYieldStress"] + m2["dynamicYieldStress"])
    unit = 0.5 * (m1.get("eq3StressUnit", 1) + m2.get("eq3StressUnit", 1))  # Eq. 3 reads tau_0 in this unit [Pa]
    angle = 0.5 * (m1.get("contactAngle", 0) + m2.get("contactAngle", 0))
    core_r = 2 * R1 * R2 / (R1 + R2)
    peak = lambda m: m["maxCompForce"] if m.get("maxTensileForce", -1) < 0 else m["maxTensileForce"]
    return ContactParameters(
        kn=series(m1["shellKn"], m2["shellKn"]), core_kn=series(m1["coreKn"], m2["coreKn"]),
        ks=series(m1["shellKs"], m2["shellKs"]), hc=0.5 * (W1 + W2), total_shell=W1 + W2,
        f_comp=0.5 * (m1["maxCompForce"] + m2["maxCompForce"]), f_ten=0.5 * (peak(m1) + peak(m2)),
        f0=0.5 * (m1["tensileYieldForce"] + m2["tensileYieldForce"]),
        d1=0.0375 * min(tau0 / unit + 9, 18) * x * rstar, df=(1 + 0.5 * angle) * x ** (1 / 3) * rstar,
        area=math.pi * core_r ** 2,
        tau_s=0.5 * (m1["staticYieldStress"] + m2["staticYieldStress"]), tau_0=tau0,
        mu_p=0.5 * (m1["plasticViscosity"] + m2["plasticViscosity"]),
        friction=math.tan(min(m1["frictionAngle"], m2["frictionAngle"])), wall=False)


def particle_wall(m, r, wall_kn=1e10, wall_ks=1e10, wall_friction=0.05):
    W = m["shellThickness"]
    R = r - W
    return ContactParameters(
        kn=series(m["shellKn"], wall_kn), core_kn=series(m["coreKn"], wall_kn), ks=series(m["shellKs"], wall_ks),
        hc=0.5 * W, total_shell=W, f_comp=m["maxCompForce"], f_ten=0, f0=0, d1=0, df=0,
        area=math.pi * R ** 2, tau_s=m["staticYieldStress"], tau_0=m["dynamicYieldStress"],
        mu_p=m["plasticViscosity"], friction=wall_friction, wall=True)


def compression_envelope(p, h):
    if h <= 0:
        return 0.0
    if h <= p.hc:
        return p.k_load * h
    return p.f_comp + p.core_kn * (h - p.hc)


def tension_envelope(p, s):
    if p.wall or s >= p.df:
        return 0.0
    if s <= 0:
        return p.f0
    if s < p.d1:
        return p.f0 + (p.f_ten - p.f0) * s / p.d1
    return p.f_ten * (p.df - s) / (p.df - p.d1)


class NormalLaw:
    """F <- clamp(F + k_e dh, -T(s), C(h)), k_e = kn (h <= hc) or core_kn (h > hc)."""

    def __init__(self, p):
        self.p, self.force, self.h = p, 0.0, 0.0

    def step(self, h):
        p = self.p
        ke = p.core_kn if h > p.hc else p.kn
        trial = self.force + ke * (h - self.h)
        self.force = min(max(trial, -tension_envelope(p, -h)), compression_envelope(p, h))
        self.h = h
        return self.force


def bingham_shear_force(p, h, speed):
    """Shear force of a flowing particle-particle contact: tau_0 A + mu_p A v / film (+ core friction)."""
    film = max(p.total_shell - h, 0.5 * p.hc)
    return p.tau_0 * p.area + p.mu_p * p.area * speed / film
