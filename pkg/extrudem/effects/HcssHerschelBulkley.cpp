// extrudem effect: shear-rate dependence of the paste, Herschel–Bulkley (one file: class, registration, code).
#include <pkg/extrudem/HcssEffect.hpp>

namespace yade {

class HcssHerschelBulkley : public HcssEffect {
public:
	void adjustStrength(const HcssKinematics& k, const HcssPhys& phys, HcssStrength& s, Real* state) const override;
	void postLoad(HcssHerschelBulkley&);
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS_CTOR(HcssHerschelBulkley, HcssEffect,
		"Shear-rate dependence of the paste: the Herschel–Bulkley law :math:`\\tau=\\tau_0+K\\dot\\gamma^{\\,n}` "
		"(Herschel & Bulkley, *Kolloid-Z.* 39 (1926) 291; for concrete de Larrard et al., *Mater. Struct.* 31 "
		"(1998) 494, who found n > 1, shear thickening) in place of Bingham's :math:`\\tau_0+\\mu_p\\dot\\gamma`. "
		"The consistency is tied to the measured plastic viscosity at a reference shear rate, "
		":math:`K=\\mu_p\\dot\\gamma_{ref}^{\\,1-n}`, so both laws agree at :math:`\\dot\\gamma_{ref}`. In the "
		"flowing contact the film's shear rate is :math:`\\dot\\gamma=v_s/\\delta` (sliding speed over film "
		"thickness) and the viscous force :math:`\\mu_pA v_s/\\delta` is multiplied by "
		":math:`(\\dot\\gamma/\\dot\\gamma_{ref})^{n-1}`. The static and dynamic yield forces are unchanged. "
		"Strength: ``indexExcess`` :math:`=n-1` (0: Bingham, the base model).",
		((Real, indexExcess, 0.6, Attr::triggerPostLoad, "Flow index minus one, :math:`n-1` [-], in [-0.7, 1] (> 0 shear thickening, < 0 shear thinning)."))
		((Real, referenceShearRate, 10.0, Attr::triggerPostLoad, "Shear rate :math:`\\dot\\gamma_{ref}` [1/s] at which the Bingham viscosity :math:`\\mu_p` holds, in [0.01, 1e4] (a rheometer's mid range).")),
		/* ctor: the strength and its physical range, as data */
		strength = "indexExcess"; strengthRange = Vector2r(-0.7, 1);
	);
	// clang-format on
};
REGISTER_SERIALIZABLE(HcssHerschelBulkley);

YADE_PLUGIN((HcssHerschelBulkley));

void HcssHerschelBulkley::postLoad(HcssHerschelBulkley&)
{
	hcssRequireStrength(*this, indexExcess, "HcssHerschelBulkley", "");
	hcssRequire(
	        referenceShearRate >= 0.01 && referenceShearRate <= 1e4,
	        "HcssHerschelBulkley",
	        "referenceShearRate",
	        referenceShearRate,
	        "in [0.01, 1e4] [1/s]");
}

void HcssHerschelBulkley::adjustStrength(const HcssKinematics& k, const HcssPhys&, HcssStrength& s, Real*) const
{
	if (k.wall || k.shearSpeed <= 0 || indexExcess == 0) return; // no film at a wall; no rate, no viscous force
	const Real shearRate = k.shearSpeed / k.filmThickness;
	s.shearViscosity *= math::pow(shearRate / referenceShearRate, indexExcess);
}

} // namespace yade
