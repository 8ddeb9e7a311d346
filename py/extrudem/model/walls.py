"""Wall geometry: frusta (cone, barrel, nozzle) with their axis along z, of YADE facets (smooth) or of fixed spheres (rough)."""
import math


def frustum_facets(z_bottom, z_top, r_bottom, r_top, material, segments=32, x0=0.0, y0=0.0):
    """Lateral surface of a frustum as 2*segments YADE facets (fixed). The polygon is circumscribed
    about the circles, so particles inside the nominal radius never cross a facet plane."""
    from yade import utils
    grow = 1.0 / math.cos(math.pi / segments)  # circumscribed polygon
    ring = lambda z, r: [(x0 + r * grow * math.cos(2 * math.pi * k / segments),
                          y0 + r * grow * math.sin(2 * math.pi * k / segments), z) for k in range(segments)]
    low, high = ring(z_bottom, r_bottom), ring(z_top, r_top)
    facets = []
    for k in range(segments):
        k1 = (k + 1) % segments
        facets.append(utils.facet([low[k], low[k1], high[k1]], material=material))
        facets.append(utils.facet([low[k], high[k1], high[k]], material=material))
    return facets


# Wall spheres interact with particles but not with one another nor with the other walls: they carry this group
# mask (bit 0, the particles' default, and bit 1), and hcss.engines' collider avoids pairs that share it.
WALL_MASK = 0b11
WALL_SELF_AVOID = 0b10


def frustum_sphere_centres(z_bottom, z_top, r_bottom, r_top, radius, ring_spacing=1.6, gap=0.95):
    """Centres [m] of a layer of spheres of ``radius`` [m] lining a frustum's lateral surface from outside: every
    sphere touches the surface line offset by ``radius`` along the outward normal, so no sphere reaches inside the
    nominal surface, and the lowest ring's spheres reach inward exactly to ``r_bottom`` (the outlet keeps its
    diameter). Rings every ``ring_spacing`` radii along the surface line, each with spheres at most ``2 gap``
    radii apart around (centre to centre), every other ring turned by half a spacing: the largest hole in the
    layer is then about a quarter of ``radius`` (tests/test_walls.py measures it). Returns an (n, 3) array."""
    import numpy as np
    length = math.hypot(r_top - r_bottom, z_top - z_bottom)
    t_r, t_z = (r_top - r_bottom) / length, (z_top - z_bottom) / length   # along the surface line, upward
    n_r, n_z = t_z, -t_r                                                   # outward normal (away from the axis)
    s0 = radius * (1 - n_r) / t_r if t_r > 1e-12 else 0.0                  # the lowest ring touches r_bottom
    rings = max(1, int(math.ceil((length - s0) / (ring_spacing * radius)))) + 1
    centres = []
    for k, s in enumerate(np.linspace(s0, length, rings)):
        r_c = r_bottom + s * t_r + radius * n_r
        z_c = z_bottom + s * t_z + radius * n_z
        count = max(3, math.ceil(math.pi / math.asin(min(1.0, gap * radius / r_c))))  # r_c >= r_bottom + radius n_r > 0
        phase = (0.5 if k % 2 else 0.0) * 2 * math.pi / count
        for j in range(count):
            a = phase + 2 * math.pi * j / count
            centres.append((r_c * math.cos(a), r_c * math.sin(a), z_c))
    return np.array(centres)


def frustum_spheres(z_bottom, z_top, r_bottom, r_top, radius, material, x0=0.0, y0=0.0):
    """The layer of ``frustum_sphere_centres`` as fixed YADE spheres of ``material``, in the walls' group
    (WALL_MASK): a rough wall, as the paper's nozzle is made of spheres (Sec. 4.4)."""
    from yade import utils
    return [utils.sphere((x0 + c[0], y0 + c[1], c[2]), radius, fixed=True, material=material, mask=WALL_MASK)
            for c in frustum_sphere_centres(z_bottom, z_top, r_bottom, r_top, radius)]
