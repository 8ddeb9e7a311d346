// extrudem — HcssRollingResistance.
#include <pkg/extrudem/HcssRollingResistance.hpp>

namespace yade {

YADE_PLUGIN((HcssRollingResistance));

void HcssRollingResistance::postLoad(HcssRollingResistance&)
{
	hcssRequire(coefficient >= 0 && coefficient <= 1, "HcssRollingResistance", "coefficient", coefficient, "in [0, 1]");
	hcssRequire(stiffnessRatio > 0, "HcssRollingResistance", "stiffnessRatio", stiffnessRatio, "> 0");
}

void HcssRollingResistance::addForces(const HcssKinematics& k, const HcssPhys& phys, HcssForces& f, Real* state) const
{
	Eigen::Map<Vector3r> moment(state);
	const Vector3r       rolling = k.relAngVel - k.relAngVel.dot(k.normal) * k.normal;
	moment -= moment.dot(k.normal) * k.normal; // keep it in the contact plane as the normal turns
	moment -= stiffnessRatio * phys.ks * k.coreRadius * k.coreRadius * rolling * k.dt;
	const Real limit = coefficient * k.coreRadius * math::max(f.normal, Real(0));
	const Real size  = moment.norm();
	if (size > limit) moment *= limit / size;
	f.torque2 += moment;
	f.torque1 -= moment;
}

} // namespace yade
