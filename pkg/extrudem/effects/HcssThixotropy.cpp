// extrudem effect: thixotropic structural build-up of the paste at rest (one file: class, registration, code).
#include <pkg/extrudem/HcssEffect.hpp>

namespace yade {

class HcssThixotropy : public HcssEffect {
public:
	int  stateSize() const override { return 1; } // +1: the contact carries the batch's rest; -1: it does not
	void adjustStrength(const HcssKinematics& k, const HcssPhys& phys, HcssStrength& s, Real* state) const override;
	void postLoad(HcssThixotropy&);
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS(HcssThixotropy, HcssEffect,
		"Structural build-up at rest (Roussel, *Cem. Concr. Res.* 36 (2006) 1797): the static yield stress of "
		"the paste grows linearly with the time the contact has been at rest, "
		":math:`\\tau_s(t)=\\tau_s+A_{thix}\\,t_{rest}`, so the contact's break-away force is "
		":math:`(\\tau_s+A_{thix}t_{rest})A`. Here :math:`t_{rest}` is :yref:`HcssPhys.restAge` (the time since "
		"the contact last slid), plus ``restBefore`` for the contacts that exist when the effect is switched on: "
		"the batch rested that long before the test began (mixing to lifting the cone, filling to extruding), "
		"a time no simulation spends. Flow (a sliding step) destroys the structure: the contact loses "
		"``restBefore`` and its rest time restarts from zero. The flowing (Bingham) force is unchanged.",
		((Real, rate, 2.0, Attr::triggerPostLoad, "Structuration rate :math:`A_{thix}` [Pa/s], in [0, 1000] (Roussel: 0.1–0.5 for self-compacting concrete, above 0.5 for thixotropic mixes; printable mixes reach several Pa/s)."))
		((Real, restBefore, 600.0, Attr::triggerPostLoad, "Rest of the batch before the test [s], in [0, 3600] (default: the ten minutes from mixing to testing)."))
	);
	// clang-format on
};
REGISTER_SERIALIZABLE(HcssThixotropy);

YADE_PLUGIN((HcssThixotropy));

void HcssThixotropy::postLoad(HcssThixotropy&)
{
	hcssRequire(rate >= 0 && rate <= 1000, "HcssThixotropy", "rate", rate, "in [0, 1000] [Pa/s]");
	hcssRequire(restBefore >= 0 && restBefore <= 3600, "HcssThixotropy", "restBefore", restBefore, "in [0, 3600] [s]");
}

void HcssThixotropy::adjustStrength(const HcssKinematics&, const HcssPhys& phys, HcssStrength& s, Real* state) const
{
	// first call: a contact older than this step existed when the effect was switched on
	if (state[0] == 0) state[0] = phys.age > 0 ? 1 : -1;
	else if (phys.sliding) state[0] = -1; // it flowed in the last step: the batch's structure is gone
	const Real rest = phys.restAge + (state[0] > 0 ? restBefore : 0);
	s.shearYieldStatic += rate * rest * phys.pasteArea;
}

} // namespace yade
