"""Kinematically driven two-body YADE scenes: drive a contact through any path and record it.

Used by the contact-law tests and the documentation's force-separation figure; handy to explore
the law interactively (``from extrudem.model import lawtester``).

Both bodies have all degrees of freedom blocked, so YADE's NewtonIntegrator moves them exactly at
their prescribed velocities; the collider, InteractionLoop and our functors run as in any scene.
"""
import math

import numpy as np
import yade
from yade import O, utils

from extrudem.model import hcss

DT = 1e-5


def material(**overrides):
    """Demonstration material: every stage of the law is reached within a few mm of travel."""
    attrs = dict(density=2300.0, shellThickness=0.5e-3, coreKn=5e3, shellKn=500.0, shellKs=250.0,
                 maxCompForce=0.01, maxTensileForce=-1, tensileYieldForce=0.004, staticYieldStress=1118.7,
                 dynamicYieldStress=338.8, plasticViscosity=139.0, liquidVolume=2e-9, contactAngle=0.3,
                 normalDampingRatio=0.0, frictionAngle=0.4)
    attrs.update(overrides)
    return attrs


class Driver:
    """Moves body ``mover`` by legs at constant speed and records the contact every step."""

    def __init__(self, fixed, mover, speed=0.02):
        self.fixed, self.mover, self.speed = fixed, mover, speed
        self.rows = []

    def interaction(self):
        i = O.interactions[self.fixed, self.mover] if O.interactions.has(self.fixed, self.mover) else None
        return i if (i is not None and i.isReal) else None

    def leg(self, direction, distance):
        """Move the mover by ``distance`` [m] along the unit vector ``direction``."""
        d = np.asarray(direction, float)
        steps = int(round(distance / (self.speed * DT)))
        O.bodies[self.mover].state.vel = tuple(self.speed * d)
        for _ in range(steps):
            O.step()
            self.record(d)
        O.bodies[self.mover].state.vel = (0, 0, 0)

    def record(self, direction):
        i = self.interaction()
        f = np.array(O.forces.f(self.mover))
        row = dict(step=O.iter, time=O.time, real=i is not None, force=f, x=np.array(O.bodies[self.mover].state.pos),
                   vel=self.speed * direction)
        if i is not None:
            n = np.array(i.geom.normal)
            row.update(overlap=i.geom.penetrationDepth, normal=n, stage=i.phys.stageName(), sliding=i.phys.sliding,
                       phys=i.phys,  # the live object: its attributes are those of the last step
                       shear_speed=np.linalg.norm(i.geom.shearInc) / DT)
            # the normal force on the mover, compression positive, from YADE's force container
            sign = 1.0 if self.mover == i.id2 else -1.0
            row["normal_force"] = sign * f.dot(n)
            row["shear_force"] = f - f.dot(n) * n
        self.rows.append(row)


def pair_scene(mat1, mat2, core1=2e-3, core2=2e-3, gap=0.05e-3, order=("a", "b"), ratcheting=True, effects=()):
    """Particle a fixed at the origin, particle b at +x with the given initial gap between shells.

    ``order`` chooses which is created first (body id 0), to test that swapping changes nothing.
    Returns (driver moving b, {'a': id, 'b': id}).
    """
    O.reset()
    ma = O.materials.append(yade.HcssMat(**mat1))
    mb = O.materials.append(yade.HcssMat(**mat2))
    ra, rb = core1 + mat1["shellThickness"], core2 + mat2["shellThickness"]
    make = dict(a=lambda: hcss.particle((0, 0, 0), core1, O.materials[ma], fixed=True),
                b=lambda: hcss.particle((ra + rb + gap, 0, 0), core2, O.materials[mb], fixed=True))
    ids = {}
    for key in order:
        ids[key] = O.bodies.append(make[key]())
    O.engines, law = hcss.engines(gravity=(0, 0, 0), avoid_granular_ratcheting=ratcheting, effects=effects)
    O.dt = DT
    hcss.check_scene()
    return Driver(ids["a"], ids["b"]), ids


def wall_scene(mat, core=2e-3, gap=0.05e-3, kind="wall", walls=None):
    """A particle at +x approaching a wall in the plane x=0: an infinite wall, a facet or a box face."""
    O.reset()
    m = O.materials.append(yade.HcssMat(**mat))
    wall_mat = O.materials.append(yade.FrictMat(density=7800))
    r = core + mat["shellThickness"]
    if kind == "wall":
        wall = utils.wall(0, axis=0, material=O.materials[wall_mat])
    elif kind == "facet":
        wall = utils.facet([(0, -0.05, -0.05), (0, 0.05, -0.05), (0, 0, 0.08)], material=O.materials[wall_mat])
    elif kind == "box":
        wall = utils.box((-0.01, 0, 0), (0.01, 0.05, 0.05), fixed=True, material=O.materials[wall_mat])
    else:
        raise ValueError(kind)
    wid = O.bodies.append(wall)
    pid = O.bodies.append(hcss.particle((r + gap, 0, 0), core, O.materials[m], fixed=True))
    O.engines, law = hcss.engines(gravity=(0, 0, 0), walls=walls)
    O.dt = DT
    return Driver(wid, pid), pid


def reduced_mass(i1, i2):
    m1, m2 = O.bodies[i1].state.mass, O.bodies[i2].state.mass
    return m1 * m2 / (m1 + m2)


def norm(v):
    return math.sqrt(float(np.dot(v, v)))
