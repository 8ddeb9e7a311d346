"""The filament-width scanner on constructed particle sets of known shape."""
import math

import numpy as np
import pytest

from extrudem.experiments import scanner


def row(n, r, y=0.0, z=0.0, spacing=None):
    spacing = spacing or 2 * r
    return np.array([(k * spacing, y, z) for k in range(n)]), np.full(n, r)


def test_single_row_has_the_width_of_one_particle():
    pos, rad = row(40, 0.002)
    profile = scanner.width_profile(pos, rad, sector=0.005)
    assert [s.width for s in profile] == pytest.approx([0.004] * len(profile))
    assert scanner.mean_width(profile) == pytest.approx(0.004)


def test_wedge_width_grows_as_constructed_and_trim_drops_the_ends():
    # one particle per x at y = +-(0.01 + 0.1 x): width 2 (0.01 + 0.1 x) + 2 r, exactly, sector by sector
    r, xs = 0.001, np.arange(0.0, 0.2, 0.002)
    half = 0.01 + 0.1 * xs
    pos = np.concatenate([np.c_[xs, half, 0 * xs], np.c_[xs, -half, 0 * xs]])
    rad = np.full(len(pos), r)
    profile = scanner.width_profile(pos, rad, sector=0.002)
    for s in profile:
        x = s.center  # sectors start at the first particle's edge: each is centred on a particle
        assert s.width == pytest.approx(2 * (0.01 + 0.1 * x) + 2 * r, rel=1e-9)
        assert s.right[1] > 0 > s.left[1]
    # trim 11 mm (sector centres every 2 mm, so no centre sits on the boundary): 6 sectors off each end
    kept = [s.width for s in profile[6:-6]]
    assert scanner.mean_width(profile, trim=0.011) == pytest.approx(np.mean(kept), rel=1e-12)


def test_contour_of_a_sphere_cut_through_its_centre_is_its_great_circle():
    c = scanner.section_contour(np.array([[0.0, 0.0, 0.0]]), np.array([0.01]), x0=0.0, alpha_radius=0.02, samples=200)
    assert c["area"] == pytest.approx(math.pi * 0.01 ** 2, rel=1e-3)
    assert c["width"] == pytest.approx(0.02, rel=1e-3)
    off = scanner.section_contour(np.array([[0.006, 0.0, 0.0]]), np.array([0.01]), x0=0.0, alpha_radius=0.02, samples=200)
    assert off["width"] == pytest.approx(2 * math.sqrt(0.01 ** 2 - 0.006 ** 2), rel=1e-3)


def test_contour_of_a_rectangular_block_of_particles():
    # a 10 x 4 block of touching spheres in the (y, z) plane, centred on x = 0
    r = 0.002
    pos = np.array([(0.0, 2 * r * i, 2 * r * j) for i in range(10) for j in range(4)])
    c = scanner.section_contour(pos, np.full(len(pos), r), x0=0.0, alpha_radius=1.5 * r, samples=48)
    assert c["width"] == pytest.approx(20 * r, rel=1e-3)
    assert c["height"] == pytest.approx(8 * r, rel=1e-3)
    # the outline fills the block except the notches between the rims of the outer circles
    assert 0.9 * (20 * r) * (8 * r) < c["area"] <= (20 * r) * (8 * r)
