"""Mixes, gradings and packing: grading matches the fineness modulus, RSA leaves no overlaps,
the settled packing is at the target porosity."""
import math

import numpy as np
import pytest
from scipy.spatial.distance import pdist

from extrudem.model import mix, packing
from extrudem.validate import ParameterError


@pytest.mark.parametrize("name, fm", [("M1", 3.3), ("M2", 2.9), ("M3", 2.5)])
def test_grading_matches_the_fineness_modulus(name, fm):
    g = mix.get_mix(name).grading
    retained = g.cumulative_retained_percent()
    # the standard definition, worked by hand from the sieve values
    assert sum(retained[s] for s in (4.75, 2.36, 1.18, 0.6, 0.3, 0.15)) / 100 == pytest.approx(fm, abs=1e-9)
    assert retained[4.75] == 0  # maximum aggregate size 4.75 mm (paper Sec. 2.1)
    values = [retained[s] for s in mix.SIEVES_MM]
    assert values == sorted(values)  # cumulative retained grows on finer sieves


def test_mix_data_are_the_papers():
    assert mix.get_mix("M1").rheology.static_yield_stress == 1118.7  # Table 2
    assert mix.get_mix("M2").rheology.dynamic_yield_stress == 319.8
    assert mix.get_mix("M3").rheology.plastic_viscosity == 90.0
    m = mix.get_mix("M1")
    assert (m.water_binder, m.sand_binder) == (0.35, 1.25)  # Sec. 2.1
    with pytest.raises(ParameterError, match=r"mix='M9': must be one of \['M1', 'M2', 'M3'\]"):
        mix.get_mix("M9")


def test_core_sizes_follow_the_grading_and_fill_the_volume():
    m = mix.get_mix("M1")
    volume = 2e-4
    c = mix.core_sizes(m, volume, d_cut_mm=1.18, seed=3)
    d = c.diameters * 1e3
    assert d.min() >= 1.18 and d.max() <= 4.75
    # mass fractions between sieves match the grading's (sampling error of a few percent)
    g = m.grading
    coarse = 1 - g.passing(1.18)
    for lo, hi in ((1.18, 2.36), (2.36, 4.75)):
        expected = (g.passing(hi) - g.passing(lo)) / coarse
        got = np.sum(d[(d >= lo) & (d < hi)] ** 3) / np.sum(d ** 3)
        assert got == pytest.approx(expected, abs=0.03)
    # cores + shells fill (1 - porosity) of the volume
    cores = np.sum(math.pi / 6 * c.diameters ** 3)
    particles = np.sum(4 / 3 * math.pi * c.outer_radii ** 3)
    assert particles == pytest.approx((1 - 0.1) * volume, rel=0.02)
    assert cores == pytest.approx(c.core_fraction * volume, rel=0.02)


def test_rsa_places_without_overlap_inside_the_container():
    cone = packing.Frustum(0.0, 0.3, 0.1, 0.05)
    radii = np.full(400, 0.008)
    centres, placed = packing.rsa(packing.extend_upwards(cone, 3), radii, seed=2)
    assert len(placed) > 300
    gaps = pdist(centres) - pdist(placed[:, None], lambda a, b: a + b)
    assert gaps.min() >= 0
    assert packing.extend_upwards(cone, 3).contains(centres, placed).all()


def test_void_fraction_of_known_arrangements():
    box = packing.Frustum(0.0, 1.0, 1.0, 1.0)  # a cylinder of radius 1, height 1
    one = packing.void_fraction(box, np.array([[0.0, 0.0, 0.5]]), np.array([0.5]), samples=400000)
    assert one == pytest.approx(1 - (4 / 3 * math.pi * 0.125) / math.pi, abs=0.005)
    # two identical overlapping spheres cover what one covers
    two = packing.void_fraction(box, np.array([[0.0, 0.0, 0.5], [0.0, 0.0, 0.5]]), np.array([0.5, 0.5]), samples=400000)
    assert two == pytest.approx(one, abs=0.005)


SPECIMEN = """
import json, sys
from extrudem.model import mix, packing
c = mix.core_sizes(mix.get_mix("M1"), 2e-4, d_cut_mm=1.18, seed=3)
cone = packing.Frustum(0.0, 0.3, 0.1, 0.05)
centres, placed = packing.rsa(packing.extend_upwards(cone, 3), c.outer_radii[:150], seed=2)
print(json.dumps([c.shell_thickness, *c.diameters.tolist(), *centres.ravel().tolist()]))
"""


def test_the_specimen_does_not_depend_on_numpy_s_vector_maths():
    """numpy picks its loops by the processor (AVX-512's SVML power differs from the C library's in the last bits),
    and a packing turns last bits into another specimen: the sizes, the shell and the RSA positions must be the
    same to the bit with numpy's every dispatched CPU feature switched off (its baseline loops)."""
    import os
    import subprocess
    import sys
    from numpy.core._multiarray_umath import __cpu_dispatch__, __cpu_features__
    have = [f for f in __cpu_dispatch__ if __cpu_features__.get(f)]
    runs = []
    for disabled in ([], have):
        env = dict(os.environ, NPY_DISABLE_CPU_FEATURES=" ".join(disabled))
        proc = subprocess.run([sys.executable, "-c", SPECIMEN], env=env, capture_output=True, text=True, timeout=120)
        assert proc.returncode == 0, proc.stderr[-2000:]
        runs.append(proc.stdout)
    assert have, "numpy dispatches no CPU feature here: nothing to compare"
    assert runs[0] == runs[1]
