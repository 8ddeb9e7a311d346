// extrudem effect: wall slip through a lubricating paste layer (one file: class, registration, code).
#include <pkg/extrudem/HcssEffect.hpp>

namespace yade {

class HcssWallSlip : public HcssEffect {
public:
	void adjustStrength(const HcssKinematics& k, const HcssPhys& phys, HcssStrength& s, Real* state) const override;
	void postLoad(HcssWallSlip&);
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS_CTOR(HcssWallSlip, HcssEffect,
		"Wall slip through the lubricating layer of paste that forms at the wall of a pipe or nozzle "
		"(Kaplan's tribology of pumped concrete, *ACI Mater. J.* 98 (2001) 301; Choi et al., *Cem. Concr. Res.* "
		"49 (2013) 1): the wall shear stress is :math:`\\tau_w=\\tau_{0,i}+\\eta_i v` with the interface yield "
		"stress :math:`\\tau_{0,i}` [Pa] and viscous constant :math:`\\eta_i` [Pa·s/m], v the sliding speed. "
		"On the particle's paste area A it adds :math:`\\tau_{0,i}A+\\eta_iAv` to the wall contact's Coulomb "
		"friction. Applies at walls only.",
		((Real, yieldStress, 250.0, Attr::triggerPostLoad, "Interface yield stress :math:`\\tau_{0,i}` [Pa], in [0, 1e4]."))
		((Real, viscousConstant, 0.0, Attr::triggerPostLoad, "Interface viscous constant :math:`\\eta_i` [Pa·s/m], in [0, 1e6].")),
		/* ctor: the strength and its physical range, as data */
		strength = "yieldStress"; strengthRange = Vector2r(0, 1e4);
	);
	// clang-format on
};
REGISTER_SERIALIZABLE(HcssWallSlip);

YADE_PLUGIN((HcssWallSlip));

void HcssWallSlip::postLoad(HcssWallSlip&)
{
	hcssRequireStrength(*this, yieldStress, "HcssWallSlip", "[Pa]");
	hcssRequire(viscousConstant >= 0 && viscousConstant <= 1e6, "HcssWallSlip", "viscousConstant", viscousConstant, "in [0, 1e6] [Pa s/m]");
}

void HcssWallSlip::adjustStrength(const HcssKinematics& k, const HcssPhys& phys, HcssStrength& s, Real*) const
{
	if (!k.wall) return;
	s.wallYield += yieldStress * phys.pasteArea;
	s.wallViscosity += viscousConstant * phys.pasteArea;
}

} // namespace yade
