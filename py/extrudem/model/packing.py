"""Fill a container with hard-core/soft-shell particles as the paper does (Sec. 3.3.1-3.3.2).

1. random sequential addition (RSA) without overlaps, at full size, in the container extended
   upwards (RSA jams far below the target density, so the cloud needs more height);
2. settling under gravity until the mean unbalanced-force ratio falls below a tolerance
   (paper: 1e-5; the presets may use larger ones and say so);
3. more rounds of RSA and settling until the material reaches the container's top, then the
   particles whose centres lie above it are removed;
4. porosity brought to the target (0.1, PFC's definition: 1 - particle volume / container volume,
   overlaps not removed) by adding particles (insertion with overlapping shells under a lid) or
   removing them (highest first): :func:`extrudem.model.scene.adjust_porosity`. The target also sets the
   shell thickness (:func:`extrudem.model.mix.core_sizes`) and the particle density, so that a specimen at
   the target weighs what the concrete does. The true void fraction (volume covered by no
   particle, overlaps counted once) is reported beside it.
"""
import math
from dataclasses import dataclass

import numpy as np



def power(a, exponent):
    """a ** exponent elementwise by the C library's pow, the same on every machine. numpy's own power runs
    SVML's vector code on AVX-512 processors and the C library's pow elsewhere; the two differ in the last
    bits, and a packing, being chaotic, turns last bits into another specimen (session 14: the `test` slump of
    M1, seed 1, 450 particles on an AVX-512 machine, 457 on an AVX2 one). Returns a float for a float."""
    if np.ndim(a) == 0:
        return math.pow(float(a), exponent)
    a = np.asarray(a, float)
    return np.fromiter((math.pow(x, exponent) for x in a.ravel()), float, a.size).reshape(a.shape)


def sphere_volume(r):
    """4/3 pi r^3 [m3] of a radius or an array of them, by ``power`` (the same on every machine)."""
    return 4 / 3 * math.pi * power(r, 3)


@dataclass(frozen=True)
class Frustum:
    """Axisymmetric frustum about the z axis through (x0, y0): radius r_bottom at z_bottom, r_top at z_top."""
    z_bottom: float
    z_top: float
    r_bottom: float
    r_top: float
    x0: float = 0.0
    y0: float = 0.0

    def radius_at(self, z):
        t = (np.asarray(z, float) - self.z_bottom) / (self.z_top - self.z_bottom)
        return self.r_bottom + (self.r_top - self.r_bottom) * t

    def contains(self, p, pad=0.0):
        """p: (n, 3) points; inside with a clearance ``pad`` (n,) from the walls (radial, approximately)."""
        p = np.atleast_2d(p)
        pad = np.broadcast_to(pad, (len(p),))
        r = np.hypot(p[:, 0] - self.x0, p[:, 1] - self.y0)
        z = p[:, 2]
        # the slanted wall's normal distance, scaled by the cosine of its angle
        slope = (self.r_top - self.r_bottom) / (self.z_top - self.z_bottom)
        return ((z - pad >= self.z_bottom) & (z + pad <= self.z_top)
                & (r + pad * math.sqrt(1 + slope ** 2) <= self.radius_at(z)))

    def below(self, z):
        """The frustum cut at height ``z`` (itself when z is above its top)."""
        z = min(float(z), self.z_top)
        return Frustum(self.z_bottom, z, self.r_bottom, float(self.radius_at(z)), self.x0, self.y0)

    @property
    def volume(self):
        h = self.z_top - self.z_bottom
        return math.pi * h / 3 * (self.r_bottom ** 2 + self.r_bottom * self.r_top + self.r_top ** 2)


@dataclass(frozen=True)
class Stack:
    """Frusta stacked along z (e.g. a nozzle cone below a barrel): inside any of them."""
    parts: tuple

    def contains(self, p, pad=0.0):
        p = np.atleast_2d(p)
        inside = np.zeros(len(p), bool)
        for part in self.parts:
            inside |= part.contains(p, pad)
        return inside

    @property
    def volume(self):
        return sum(part.volume for part in self.parts)

    def below(self, z):
        """The stack cut at height ``z``."""
        return Stack(tuple(p.below(z) for p in self.parts if p.z_bottom < z))

    @property
    def z_bottom(self):
        return min(part.z_bottom for part in self.parts)

    @property
    def z_top(self):
        return max(part.z_top for part in self.parts)


def extend_upwards(region, factor):
    """``region`` continued upwards by a cylinder of its top radius, to ``factor`` times its height."""
    parts = list(getattr(region, "parts", (region,)))
    top = max(parts, key=lambda p: p.z_top)
    extra = Frustum(top.z_top, region.z_bottom + factor * (region.z_top - region.z_bottom), top.r_top, top.r_top,
                    top.x0, top.y0)
    return Stack(tuple(parts) + (extra,))


def void_fraction(region, centres, radii, samples=200000, seed=1, margin=0.0):
    """Fraction of ``region`` covered by no sphere (overlaps counted once), by Monte-Carlo sampling,
    at points at least ``margin`` [m] inside the walls (a bulk value, free of the wall layers).

    The standard error is sqrt(p(1-p)/samples), about 0.0007 for p = 0.1 and the default samples.
    """
    from scipy.spatial import cKDTree
    rng = np.random.default_rng(seed)
    rxy = _horizontal_extent(region)
    points = rng.uniform((-rxy, -rxy, region.z_bottom), (rxy, rxy, region.z_top), (samples, 3))
    points = points[region.contains(points, margin)]
    tree = cKDTree(centres)
    rmax = float(np.max(radii))
    covered = np.zeros(len(points), bool)
    for k, near in enumerate(tree.query_ball_point(points, rmax)):
        if near:
            covered[k] = np.any(np.sum((centres[near] - points[k]) ** 2, axis=1) <= radii[near] ** 2)
    return 1.0 - covered.mean()


def morton_order(points, bits=10):
    """Indices that put ``points`` (n, 3) along a Z-order (Morton) curve, ``bits`` per axis: points close in
    space get close places in the order. Bodies appended in this order are neighbours in YADE's body
    container, and the interaction loop reads nearby memory for a contact's two bodies (docs/performance.md)."""
    p = np.asarray(points, float).reshape(-1, 3)
    if len(p) < 2:
        return np.arange(len(p))
    span = max(float(np.ptp(p, axis=0).max()), 1e-300)
    cells = ((p - p.min(axis=0)) / span * (2 ** bits - 1)).astype(np.uint64)
    key = np.zeros(len(p), np.uint64)
    for bit in range(bits):
        for axis in range(3):
            key |= ((cells[:, axis] >> np.uint64(bit)) & np.uint64(1)) << np.uint64(3 * bit + axis)
    return np.argsort(key, kind="stable")


def _horizontal_extent(region):
    parts = getattr(region, "parts", (region,))
    return max(max(p.r_bottom, p.r_top) for p in parts)


def rsa(region, radii, z_min=None, z_max=None, existing=None, seed=1, tries_per_particle=300, overlap=0.0,
        skip_jammed=False):
    """Random sequential addition of spheres (largest first) in ``region`` between ``z_min`` and
    ``z_max``, overlapping neither each other nor the ``existing`` (centres, radii).

    Returns (centres (m, 3), radii (m,)) of the spheres placed; it stops at the first sphere that
    finds no free place in ``tries_per_particle`` random trials (the cloud is then jammed).
    ``overlap`` [m] > 0 lets a sphere overlap each neighbour by up to that depth (insertion into a
    dense packing; keep it below the shells' thickness so that cores never meet); with
    ``skip_jammed`` a sphere that finds no place is left out and the next one tried.
    """
    rng = np.random.default_rng(seed)
    radii = np.sort(np.asarray(radii, float))[::-1]
    cell = 2 * radii.max()
    rxy = _horizontal_extent(region)
    lo = np.array((-rxy, -rxy, region.z_bottom if z_min is None else z_min))
    hi = np.array((rxy, rxy, region.z_top if z_max is None else z_max))
    grid = {}
    old_c, old_r = existing if existing is not None else (np.empty((0, 3)), np.empty(0))
    n_old = len(old_r)
    if n_old:
        cell = max(cell, 2 * np.max(old_r))
    todo = radii
    radii = np.concatenate([np.asarray(old_r, float), radii])  # by placement: old ones, then the placed
    centres = np.empty((len(radii), 3))
    centres[:n_old] = old_c
    for j in range(n_old):
        grid.setdefault(tuple((centres[j] // cell).astype(int)), []).append(j)
    placed = n_old
    for r in todo:
        candidates = rng.uniform(lo, hi, (tries_per_particle, 3))
        candidates = candidates[region.contains(candidates, r)]
        for c in candidates:
            key = tuple((c // cell).astype(int))
            near = [j for dx in (-1, 0, 1) for dy in (-1, 0, 1) for dz in (-1, 0, 1)
                    for j in grid.get((key[0] + dx, key[1] + dy, key[2] + dz), ())]
            if near and np.any(np.sum((centres[near] - c) ** 2, axis=1) < (r + radii[near] - overlap) ** 2):
                continue
            grid.setdefault(key, []).append(placed)
            centres[placed] = c
            radii[placed] = r
            placed += 1
            break
        else:
            if not skip_jammed:
                break
    return centres[n_old:placed], radii[n_old:placed]
