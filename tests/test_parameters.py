"""Bad parameters raise a Python error naming the parameter, its value and the allowed range,
before any step runs."""
import math

import pytest
import yade
from yade import utils

from extrudem.model import hcss
from extrudem.validate import ParameterError


@pytest.mark.parametrize("attr, value, message", [
    ("shellThickness", 0.0, "HcssMat.shellThickness=0: must be > 0"),
    ("shellThickness", -1e-3, "HcssMat.shellThickness=-0.001: must be > 0"),
    ("coreKn", -1.0, "HcssMat.coreKn=-1: must be > 0"),
    ("shellKs", -5.0, "HcssMat.shellKs=-5: must be > 0"),
    ("shellKn", -10.0, "HcssMat.shellKn=-10: must be >= 2*maxCompForce/shellThickness"),
    ("plasticViscosity", -1.0, "HcssMat.plasticViscosity=-1: must be >= 0"),
    ("maxCompForce", math.nan, "HcssMat.maxCompForce=nan: must be > 0"),
    ("liquidVolume", math.nan, "HcssMat.liquidVolume=nan: must be > 0"),
    ("maxTensileForce", math.nan, "HcssMat.maxTensileForce=nan: must be a number"),
    ("dynamicYieldStress", 2000.0, "HcssMat.staticYieldStress=1000: must be >= dynamicYieldStress"),
    ("tensileYieldForce", 1.0, "HcssMat.tensileYieldForce=1: must be in [0, maxTensileForce]"),
    ("normalDampingRatio", 1.5, "HcssMat.normalDampingRatio=1.5: must be in [0, 1]"),
    ("eq3StressUnit", 0.0, "HcssMat.eq3StressUnit=0: must be > 0"),
])
def test_material_rejects_bad_values_at_construction_and_assignment(attr, value, message):
    with pytest.raises(ValueError) as err:
        yade.HcssMat(**{attr: value})
    assert message in str(err.value)
    m = yade.HcssMat()
    with pytest.raises(ValueError) as err:
        setattr(m, attr, value)
    assert message in str(err.value)


def test_bridge_that_breaks_before_it_softens_is_rejected(O):
    mat = yade.HcssMat(liquidVolume=5e-8)  # V/r^3 = 3.2 for r = 2.5 mm: D_1 > D_f
    with pytest.raises(ParameterError, match=r"liquidVolume=5e-08: must be small enough that D_f > D_1"):
        hcss.particle((0, 0, 0), 2e-3, mat)
    assert O.iter == 0


def test_shell_thicker_than_the_particle_is_rejected_before_a_step(O):
    mat = O.materials.append(yade.HcssMat(shellThickness=0.5e-3))
    O.bodies.append(utils.sphere((0, 0, 0), 0.4e-3, material=O.materials[mat]))
    with pytest.raises(ParameterError, match=r"body #0: radius=0.0004: must be > shellThickness=0.0005 m"):
        hcss.check_scene()
    assert O.iter == 0


def test_effect_parameters_are_validated():
    with pytest.raises(ValueError, match=r"HcssRollingResistance.coefficient=-0.1: must be in \[0, 1\]"):
        yade.HcssRollingResistance(coefficient=-0.1)
    with pytest.raises(ValueError, match=r"HcssRollingResistance.stiffnessRatio=0: must be > 0"):
        yade.HcssRollingResistance(stiffnessRatio=0)


def test_rheology_helper_names_bad_inputs():
    with pytest.raises(ParameterError, match=r"static_yield_stress=100: must be >= dynamic_yield_stress"):
        hcss.Rheology(100.0, 300.0, 50.0)
    with pytest.raises(ParameterError, match=r"plastic_viscosity=-1: must be >= 0"):
        hcss.Rheology(1000.0, 300.0, -1)
    with pytest.raises(ParameterError, match=r"core_radius=0: must be > 0"):
        hcss.contact_parameters(hcss.Rheology(1000.0, 300.0, 50.0), 0, 1e-3, 2300)


def test_parameters_from_rheology_build_a_valid_material_with_the_stated_steps():
    rheology = hcss.Rheology(1118.7, 338.8, 139.0)  # mix M1, paper Table 2
    R, W = 2e-3, 0.5e-3
    attrs = hcss.contact_parameters(rheology, R, W, density=2300.0)
    mat = yade.HcssMat(**attrs)  # passes the material's own checks
    area = math.pi * R ** 2
    assert mat.maxCompForce == pytest.approx(math.sqrt(3) * 338.8 * area)
    assert mat.tensileYieldForce == pytest.approx(338.8 * area)
    assert mat.liquidVolume == pytest.approx(2 / 6 * 4 / 3 * math.pi * ((R + W) ** 3 - R ** 3))
    d1, df = hcss.bridge_distances(mat, R + W)
    assert 0 < d1 < df
