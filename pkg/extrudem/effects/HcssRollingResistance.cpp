// extrudem effect: rolling resistance of angular aggregates (one file: class, registration, code).
#include <pkg/extrudem/HcssEffect.hpp>

namespace yade {

class HcssRollingResistance : public HcssEffect {
public:
	int  stateSize() const override { return 3; } // the rolling moment vector [N m]
	void addForces(const HcssKinematics& k, const HcssPhys& phys, HcssForces& f, Real* state) const override;
	void postLoad(HcssRollingResistance&);
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS_CTOR(HcssRollingResistance, HcssEffect,
		"Rolling resistance of angular aggregates, the elastic–plastic rolling spring of Iwashita & Oda (1998) "
		"as classified by Ai et al. (2011, *Powder Technol.* 206, 269, model type C without damping). The "
		"relative rolling rotation :math:`\\Delta\\theta=(\\omega_2-\\omega_1)_t\\,\\Delta t` (tangential part; "
		"twisting excluded) loads a moment :math:`M\\leftarrow M-k_r\\Delta\\theta` with "
		":math:`k_r=\\beta_r k_s R^{*2}` [N·m/rad], capped at :math:`|M|\\le\\mu_r R^*\\max(F_n,0)`. Body 2 gets "
		":math:`+M`, body 1 :math:`-M`. Spheres roll freely; angular grains do not, which raises the "
		"mixture's resistance to flow (Sun et al., Sec. 5).",
		((Real, coefficient, 0.1, Attr::triggerPostLoad, "Rolling friction coefficient :math:`\\mu_r` [-], in [0, 1]."))
		((Real, stiffnessRatio, 1.0, Attr::triggerPostLoad, "Rolling stiffness ratio :math:`\\beta_r` [-], > 0.")),
		/* ctor: the strength and its physical range, as data */
		strength = "coefficient"; strengthRange = Vector2r(0, 1);
	);
	// clang-format on
};
REGISTER_SERIALIZABLE(HcssRollingResistance);

YADE_PLUGIN((HcssRollingResistance));

void HcssRollingResistance::postLoad(HcssRollingResistance&)
{
	hcssRequireStrength(*this, coefficient, "HcssRollingResistance", "");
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
