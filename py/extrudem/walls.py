"""Wall geometry from YADE facets: frusta (cone, barrel, nozzle) with their axis along z."""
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
