// extrudem — HcssMat: parameter checks.
#include <pkg/extrudem/HcssEffect.hpp>
#include <pkg/extrudem/HcssMat.hpp>
#include <lib/high-precision/Constants.hpp>

namespace yade {

YADE_PLUGIN((HcssMat));

void HcssMat::postLoad(HcssMat&)
{
	const char* k = "HcssMat";
	hcssRequire(shellThickness > 0, k, "shellThickness", shellThickness, "> 0 [m]");
	hcssRequire(coreKn > 0, k, "coreKn", coreKn, "> 0 [N/m]");
	hcssRequire(shellKs > 0, k, "shellKs", shellKs, "> 0 [N/m]");
	hcssRequire(maxCompForce > 0, k, "maxCompForce", maxCompForce, "> 0 [N]");
	hcssRequire(shellKn >= 2 * maxCompForce / shellThickness, k, "shellKn", shellKn,
	            ">= 2*maxCompForce/shellThickness (the shell's loading slope) [N/m]");
	const Real peakTension = maxTensileForce < 0 ? maxCompForce : maxTensileForce;
	hcssRequire(!math::isnan(maxTensileForce), k, "maxTensileForce", maxTensileForce, "a number (< 0 means maxCompForce) [N]");
	hcssRequire(tensileYieldForce >= 0 && tensileYieldForce <= peakTension, k, "tensileYieldForce", tensileYieldForce,
	            "in [0, maxTensileForce] (maxTensileForce<0 means maxCompForce) [N]");
	hcssRequire(dynamicYieldStress >= 0, k, "dynamicYieldStress", dynamicYieldStress, ">= 0 [Pa]");
	hcssRequire(staticYieldStress >= dynamicYieldStress, k, "staticYieldStress", staticYieldStress, ">= dynamicYieldStress [Pa]");
	hcssRequire(eq3StressUnit > 0, k, "eq3StressUnit", eq3StressUnit, "> 0 [Pa] (1: tau_0 in Pa, 1000: in kPa)");
	hcssRequire(plasticViscosity >= 0, k, "plasticViscosity", plasticViscosity, ">= 0 [Pa s]");
	hcssRequire(liquidVolume > 0, k, "liquidVolume", liquidVolume, "> 0 [m^3]");
	hcssRequire(contactAngle >= 0 && contactAngle <= Mathr::HALF_PI, k, "contactAngle", contactAngle, "in [0, pi/2] [rad]");
	hcssRequire(normalDampingRatio >= 0 && normalDampingRatio <= 1, k, "normalDampingRatio", normalDampingRatio, "in [0, 1]");
	hcssRequire(frictionAngle >= 0 && frictionAngle < Mathr::HALF_PI, k, "frictionAngle", frictionAngle, "in [0, pi/2) [rad]");
	hcssRequire(density > 0, k, "density", density, "> 0 [kg/m^3]");
}

} // namespace yade
