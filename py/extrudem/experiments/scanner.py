"""Filament-width scanner (paper Sec. 3.3.2), usable at any time of a run.

* **Width profile.** The filament's extent along the flow direction is divided into sectors of
  length ``sector`` [m]; in each, the particles reaching farthest to either side of the flow axis
  are found; the sector's width is the distance between their outer edges, (y + r)_max - (y - r)_min.
  Each sector keeps the ids and positions of those two particles.
* **Mean width.** Over the sectors whose centres lie more than ``trim`` (10 mm) inside the
  filament's ends.
* **Cross-section contour.** Particles cut by the plane x = x0 leave circles of radius
  sqrt(r^2 - (x - x0)^2); points sampled on them are outlined by CGAL's regularized 2D alpha shape
  (``AlphaShape2D``, alpha radius of the order of a particle radius): the contour, its area, its width.
"""
import math
from dataclasses import dataclass

import numpy as np

from extrudem.validate import require


@dataclass
class Sector:
    center: float      # position along the flow direction [m]
    width: float       # [m]
    left_id: int       # particle reaching farthest to -y
    right_id: int      # particle reaching farthest to +y
    left: tuple        # its position
    right: tuple


def width_profile(positions, radii, ids=None, sector=0.005, flow_axis=0, width_axis=1):
    """Sectors (list of Sector) along ``flow_axis`` for particles at ``positions`` (n, 3) with ``radii``."""
    require("sector", sector, sector > 0, "> 0 m")
    p, r = np.asarray(positions, float), np.asarray(radii, float)
    ids = np.arange(len(p)) if ids is None else np.asarray(ids)
    if len(p) == 0:
        return []
    x, y = p[:, flow_axis], p[:, width_axis]
    start = float(np.min(x - r))
    count = max(1, int(math.ceil((float(np.max(x + r)) - start) / sector)))
    bins = np.clip(((x - start) // sector).astype(int), 0, count - 1)
    out = []
    for k in range(count):
        inside = np.flatnonzero(bins == k)
        if len(inside) == 0:
            continue
        lo = inside[np.argmin(y[inside] - r[inside])]
        hi = inside[np.argmax(y[inside] + r[inside])]
        out.append(Sector(start + (k + 0.5) * sector, float((y[hi] + r[hi]) - (y[lo] - r[lo])),
                          int(ids[lo]), int(ids[hi]), tuple(p[lo]), tuple(p[hi])))
    return out


def mean_width(profile, trim=0.010):
    """Mean width [m] of the sectors more than ``trim`` [m] from both ends of the filament; None when
    the filament is shorter than 2 trim (nothing to measure, e.g. a clogged nozzle)."""
    if not profile:
        return None
    first, last = profile[0].center, profile[-1].center
    kept = [s.width for s in profile if first + trim <= s.center <= last - trim]
    return float(np.mean(kept)) if kept else None


def section_points(positions, radii, x0, flow_axis=0, samples=32):
    """Points on the circles that the particles cut from the plane at ``x0`` along ``flow_axis``."""
    p, r = np.asarray(positions, float), np.asarray(radii, float)
    other = [a for a in range(3) if a != flow_axis]
    d = p[:, flow_axis] - x0
    cut = np.abs(d) < r
    rho = np.sqrt(r[cut] ** 2 - d[cut] ** 2)
    angles = 2 * math.pi * np.arange(samples) / samples
    pts = [(c[0] + q * math.cos(a), c[1] + q * math.sin(a))
           for c, q in zip(p[cut][:, other], rho) for a in angles]
    return np.array(pts).reshape(-1, 2)


def section_contour(positions, radii, x0, alpha_radius=None, flow_axis=0, samples=32):
    """Contour of the cross-section at ``x0``: dict with the boundary edges, area [m2], width and height [m]."""
    import yade
    pts = section_points(positions, radii, x0, flow_axis, samples)
    if len(pts) < 3:
        return {"edges": [], "area": 0.0, "width": 0.0, "height": 0.0}
    alpha = alpha_radius if alpha_radius is not None else float(np.mean(radii))
    shape = yade.AlphaShape2D(radius=alpha)
    vectors = [yade.Vector2(*q) for q in pts]
    flat = np.array([tuple(v) for v in shape.boundaryEdges(vectors)])
    edges = flat.reshape(-1, 2, 2) if len(flat) else np.empty((0, 2, 2))
    ends = edges.reshape(-1, 2) if len(edges) else pts
    return {"edges": edges.tolist(), "area": float(shape.area(vectors)),
            "width": float(np.ptp(ends[:, 0])), "height": float(np.ptp(ends[:, 1]))}


def scan(omega, ids, z_max=0.0, sector=0.005, trim=0.010):
    """Width profile and mean width of the particles among ``ids`` lying below ``z_max`` (the filament)."""
    bodies = [omega.bodies[i] for i in ids if omega.bodies[i] is not None and omega.bodies[i].state.pos[2] < z_max]
    pos = np.array([b.state.pos for b in bodies]).reshape(-1, 3)
    rad = np.array([b.shape.radius for b in bodies])
    profile = width_profile(pos, rad, [b.id for b in bodies], sector)
    return profile, mean_width(profile, trim)
