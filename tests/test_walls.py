"""A nozzle made of spheres (walls.frustum_spheres): the layer's geometry against what it promises, computed here from
the frustum's own equation, and a `test` extrusion through it that keeps every particle inside.

Cases, chosen before the first run: the 15 mm nozzle (ratio 3, the narrowest and the one the spheres are for), a
shallow frustum (the 35 mm nozzle's 45-degree cone is short: 7.5 mm high) and a cylinder (the surface line's other
branch, no slope)."""
import math

import numpy as np
import pytest
from scipy.spatial import cKDTree

from extrudem.model import walls
from extrudem.experiments import extrusion

R_WALL = 1.18e-3  # [m], the reading's 2.36 mm spheres
FRUSTA = {"15 mm nozzle": (0.0, 0.0175, 0.0075, 0.025), "35 mm nozzle": (0.0, 0.0075, 0.0175, 0.025),
          "cylinder": (0.0, 0.03, 0.025, 0.025)}


def surface_distance(centres, z_bottom, z_top, r_bottom, r_top):
    """Signed distance [m] of points from the frustum's surface line in the (r, z) half-plane, > 0 outside."""
    r, z = np.hypot(centres[:, 0], centres[:, 1]), centres[:, 2]
    length = math.hypot(r_top - r_bottom, z_top - z_bottom)
    # the line through (r_bottom, z_bottom) and (r_top, z_top); its normal pointing away from the axis
    return ((r - r_bottom) * (z_top - z_bottom) - (z - z_bottom) * (r_top - r_bottom)) / length


@pytest.mark.parametrize("name", FRUSTA)
def test_no_wall_sphere_reaches_inside_the_nominal_surface(name):
    frustum = FRUSTA[name]
    centres = walls.frustum_sphere_centres(*frustum, R_WALL)
    assert surface_distance(centres, *frustum).min() == pytest.approx(R_WALL, rel=1e-9)
    assert surface_distance(centres, *frustum).max() == pytest.approx(R_WALL, rel=1e-9)  # one layer, on the surface


@pytest.mark.parametrize("name", FRUSTA)
def test_the_outlet_keeps_its_diameter(name):
    """The narrowest passage the spheres leave at the bottom is the nominal outlet: its radius is min(r_centre - r_wall)
    over the spheres (a sphere's point nearest to the axis lies at its centre's height)."""
    frustum = FRUSTA[name]
    centres = walls.frustum_sphere_centres(*frustum, R_WALL)
    assert (np.hypot(centres[:, 0], centres[:, 1]) - R_WALL).min() == pytest.approx(frustum[2], rel=1e-9)


@pytest.mark.parametrize("name", FRUSTA)
def test_no_particle_passes_between_the_wall_spheres(name):
    """The largest hole: over points of the surface the centres lie on, the distance to the nearest centre, less the
    sphere's radius, is the radius of the largest sphere that fits between them. The docstring's bound is a quarter
    of the wall sphere's radius (+10 %); the smallest particle (core 1.18 mm plus its shell) is many times that."""
    z_bottom, z_top, r_bottom, r_top = FRUSTA[name]
    centres = walls.frustum_sphere_centres(z_bottom, z_top, r_bottom, r_top, R_WALL)
    length = math.hypot(r_top - r_bottom, z_top - z_bottom)
    t_r, t_z = (r_top - r_bottom) / length, (z_top - z_bottom) / length
    s, a = np.meshgrid(np.linspace(0.05 * length, 0.95 * length, 300), np.linspace(0, 2 * math.pi, 1500))
    r_c, z_c = r_bottom + s * t_r + R_WALL * t_z, z_bottom + s * t_z - R_WALL * t_r
    points = np.c_[(r_c * np.cos(a)).ravel(), (r_c * np.sin(a)).ravel(), z_c.ravel()]
    hole = cKDTree(centres).query(points)[0].max() - R_WALL
    assert 0 < hole < 0.275 * R_WALL


def test_a_bad_sphere_size_is_refused_before_building(O):
    with pytest.raises(ValueError, match=r"nozzle_spheres=0.003: must be 0 \(a facet nozzle\) or in \[0.5, 2.36\] mm"):
        extrusion.build(O, "M1", 35, "test", nozzle_spheres=0.003)
    with pytest.raises(ValueError, match=r"nozzle_spheres=0.0002: must be 0"):
        extrusion.build(O, "M1", 15, "test", nozzle_spheres=0.0002)
    assert len(O.bodies) == 0


def test_an_extrusion_through_spheres_keeps_its_particles_inside_the_wall(O):
    """A `test` run through the 15 mm sphere nozzle: every particle stays inside the layer's outer envelope (none
    slips between the wall spheres), the concrete's mass is kept, and the nozzle's contacts are made with spheres."""
    import yade
    from extrudem.model import scene
    handle = extrusion.build(O, "M1", 15, "test", nozzle_spheres=extrusion.NOZZLE_SPHERES_READING)
    spheres = [i for i in handle.nozzle_ids if isinstance(O.bodies[i].shape, yade.Sphere)]
    assert len(spheres) > 300 and all(not O.bodies[i].dynamic for i in spheres)
    before = handle.concrete.mass(O)
    z_cone = extrusion.BARREL_DIAMETER / 2 - 0.015 / 2

    class Leaks(scene.Watchdog):
        """At every load-cell sample: the particles outside the layer's outer side, at any height from the lowest
        ring's bottom to the barrel (one that slipped through is there while it falls past the cone)."""
        outside = []

        def check(self, omega, message=""):
            super().check(omega, message)
            pos = np.array([omega.bodies[i].state.pos for i in handle.concrete.ids])
            near = (pos[:, 2] > -2 * R_WALL) & (pos[:, 2] < z_cone)
            outer = 0.0075 + np.maximum(pos[near, 2], 0) + 2 * R_WALL * math.sqrt(2)  # along the radius
            self.outside.append(int(np.sum(np.hypot(pos[near, 0], pos[near, 1]) > outer)))
    watch = Leaks("leaks")
    result = extrusion.run(O, handle, watchdog=watch)
    assert handle.concrete.mass(O) == pytest.approx(before, rel=1e-12)
    assert len(watch.outside) == len(result["time_s"]) and not any(watch.outside)
    assert result["extruded_mass_kg"][-1] > 0
    touching = [i for i in O.interactions if i.isReal and (i.id1 in spheres or i.id2 in spheres)]
    assert touching and all(isinstance(i.phys, yade.HcssPhys) and i.phys.wallContact for i in touching)


def test_a_campaign_with_a_sphere_nozzle_passes_it_to_its_extrusions_and_keeps_their_runs_apart(tmp_path):
    """The model's nozzle reaches every extrusion job (and no slump), and its runs live in a folder of their own, so a
    campaign never reuses a facet nozzle's result for a sphere nozzle; a facet model's jobs carry no such argument."""
    from extrudem.evidence import data
    from extrudem.runs import study
    observations = data.load_dataset(data.BUNDLED)[0]
    plans = {}
    for spheres in (0.0, extrusion.NOZZLE_SPHERES_READING):
        model = study.Model("test", nozzle_spheres=spheres)
        plans[spheres] = study.test_jobs(observations, model, tmp_path, tmp_path, planning=True)
    for spheres, jobs in plans.items():
        extrusions = [j for j in jobs if j.script.endswith("extrude.py")]
        assert extrusions and len(extrusions) < len(jobs)
        for job in jobs:
            given = "--nozzle-spheres" in job.args
            assert given == (spheres > 0 and job.script.endswith("extrude.py"))
            if given:
                assert float(job.args[job.args.index("--nozzle-spheres") + 1]) == spheres
    folders = [{j.out for j in jobs if j.script.endswith("extrude.py")} for jobs in plans.values()]
    assert not folders[0] & folders[1]
