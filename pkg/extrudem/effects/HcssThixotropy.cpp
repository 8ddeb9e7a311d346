// extrudem effect: thixotropic structural build-up of the paste and its breakdown by flow (one file).
#include <pkg/extrudem/HcssEffect.hpp>

namespace yade {

class HcssThixotropy : public HcssEffect {
public:
	int  stateSize() const override { return 2; } // [0] structural yield stress [Pa]; [1] 1 once initialised
	void adjustStrength(const HcssKinematics& k, const HcssPhys& phys, HcssStrength& s, Real* state) const override;
	void postLoad(HcssThixotropy&);
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS_CTOR(HcssThixotropy, HcssEffect,
		"Thixotropy after Roussel (*Cem. Concr. Res.* 36 (2006) 1797): the paste's yield stress carries a "
		"structural part :math:`\\Delta\\tau=\\lambda\\tau_0` that builds up at rest at the rate "
		":math:`A_{thix}=\\tau_0/T` and is broken down by flow, "
		":math:`\\mathrm{d}\\Delta\\tau/\\mathrm{d}t=A_{thix}-\\alpha\\,\\Delta\\tau\\,\\dot\\gamma`, with "
		":math:`\\dot\\gamma=v_s/\\delta` the film's shear rate while the contact slides (0 at rest); each step "
		"integrates this exactly. :math:`\\Delta\\tau` [Pa] adds to the static and the dynamic yield stress of the "
		"contact (force :math:`\\Delta\\tau A`). A contact that exists when the effect is switched on starts with "
		":math:`A_{thix}(t_{before}+t_{rest})`: the batch rested ``restBefore`` before the test (mixing to lifting "
		"the cone, filling to extruding), plus :yref:`HcssPhys.restAge`; a contact formed later starts at 0. "
		"Under steady flow the structure tends to :math:`A_{thix}/(\\alpha\\dot\\gamma)`.",
		((Real, rate, 1.0, Attr::triggerPostLoad, "Structuration rate :math:`A_{thix}` [Pa/s], in [0, 1000] (Roussel: 0.1–0.5 for self-compacting concrete, above 0.5 for thixotropic mixes; printable mixes reach several Pa/s)."))
		((Real, restBefore, 600.0, Attr::triggerPostLoad, "Rest of the batch before the test [s], in [0, 3600] (default: the ten minutes from mixing to testing)."))
		((Real, breakdown, 0.005, Attr::triggerPostLoad, "Destruction parameter :math:`\\alpha` [-] per unit shear strain, in [0, 1] (Roussel: 0.005).")),
		/* ctor: the strength and its physical range, as data */
		strength = "rate"; strengthRange = Vector2r(0, 1000);
	);
	// clang-format on
};
REGISTER_SERIALIZABLE(HcssThixotropy);

YADE_PLUGIN((HcssThixotropy));

void HcssThixotropy::postLoad(HcssThixotropy&)
{
	hcssRequireStrength(*this, rate, "HcssThixotropy", "[Pa/s]");
	hcssRequire(restBefore >= 0 && restBefore <= 3600, "HcssThixotropy", "restBefore", restBefore, "in [0, 3600] [s]");
	hcssRequire(breakdown >= 0 && breakdown <= 1, "HcssThixotropy", "breakdown", breakdown, "in [0, 1]");
}

void HcssThixotropy::adjustStrength(const HcssKinematics& k, const HcssPhys& phys, HcssStrength& s, Real* state) const
{
	Real& structure = state[0];
	if (state[1] == 0) { // first call: a contact older than this step existed when the effect was switched on
		structure = phys.age > 0 ? rate * (restBefore + phys.restAge) : 0;
		state[1]  = 1;
	}
	const Real shearRate = phys.sliding ? k.shearSpeed / k.filmThickness : 0;
	const Real decay     = breakdown * shearRate;
	if (decay > 0) { // exact step of d(structure)/dt = rate - decay * structure
		const Real steady = rate / decay;
		structure         = steady + (structure - steady) * math::exp(-decay * k.dt);
	} else {
		structure += rate * k.dt;
	}
	s.shearYieldStatic += structure * phys.pasteArea;
	s.shearYieldDynamic += structure * phys.pasteArea;
}

} // namespace yade
