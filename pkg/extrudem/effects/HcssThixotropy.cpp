// extrudem effect: thixotropic structural build-up of the paste at rest (one file: class, registration, code).
#include <pkg/extrudem/HcssEffect.hpp>

namespace yade {

class HcssThixotropy : public HcssEffect {
public:
	void adjustStrength(const HcssKinematics& k, const HcssPhys& phys, HcssStrength& s, Real* state) const override;
	void postLoad(HcssThixotropy&);
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS(HcssThixotropy, HcssEffect,
		"Structural build-up at rest (Roussel, *Cem. Concr. Res.* 36 (2006) 1797): the static yield stress of "
		"the paste grows linearly with the time the contact has been at rest, "
		":math:`\\tau_s(t)=\\tau_s+A_{thix}\\,t_{rest}`, so the contact's break-away force is "
		":math:`(\\tau_s+A_{thix}t_{rest})A`. Flow (a sliding step) destroys the structure: "
		":yref:`HcssPhys.restAge` restarts from zero. The flowing (Bingham) force is unchanged.",
		((Real, rate, 0.5, Attr::triggerPostLoad, "Structuration rate :math:`A_{thix}` [Pa/s], in [0, 1000] (Roussel: about 0.1–2 for self-compacting concrete, more for printable mixes)."))
	);
	// clang-format on
};
REGISTER_SERIALIZABLE(HcssThixotropy);

YADE_PLUGIN((HcssThixotropy));

void HcssThixotropy::postLoad(HcssThixotropy&) { hcssRequire(rate >= 0 && rate <= 1000, "HcssThixotropy", "rate", rate, "in [0, 1000] [Pa/s]"); }

void HcssThixotropy::adjustStrength(const HcssKinematics&, const HcssPhys& phys, HcssStrength& s, Real*) const
{
	s.shearYieldStatic += rate * phys.restAge * phys.pasteArea;
}

} // namespace yade
