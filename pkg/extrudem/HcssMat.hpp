// extrudem — material of a hard-core/soft-shell concrete particle (Sun et al., Sec. 3.2).
#pragma once

#include <pkg/dem/FrictPhys.hpp>

namespace yade {

/*! Material of a two-phase concrete particle: a rigid aggregate core inside a shell of paste.

The YADE sphere radius is the *outer* radius r = R + W (core radius R plus shell thickness W),
so YADE's collider finds an interaction as soon as two shells touch. All inputs are checked when
set; a bad value raises ValueError naming the attribute, its value and the allowed range.
*/
class HcssMat : public FrictMat {
public:
	//! Throws std::invalid_argument (Python ValueError) naming a bad attribute, its value and range.
	void postLoad(HcssMat&);
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS_CTOR(HcssMat, FrictMat,
		"Hard-core/soft-shell material of fresh concrete (Sun et al., *Extrudability analysis of 3D printable "
		"concrete as a two-phase discrete flow*, Sec. 3.2). Each particle is a rigid aggregate core of radius "
		":math:`R` inside a paste shell of uniform thickness :math:`W` (``shellThickness``); the YADE "
		":yref:`Sphere` radius is the outer radius :math:`r=R+W`. Uniform thickness follows the excess-paste "
		"picture: the paste in excess of the voids coats every aggregate with a film of the same thickness.\n\n"
		"Inherited: ``density`` [kg/m³] of the two-phase particle, ``frictionAngle`` [rad] — the Coulomb "
		"friction between *cores* (used only once cores are in stiff contact). ``young`` and ``poisson`` are not "
		"used by :yref:`Law2_ScGeom_HcssPhys_HardCoreSoftShell`.\n\n"
		"The contact law is documented in :yref:`Law2_ScGeom_HcssPhys_HardCoreSoftShell`; parameters are "
		"derived from rheology by ``extrudem.hcss.contact_parameters``.",
		((Real, shellThickness, 0.5e-3, Attr::triggerPostLoad, "Paste shell thickness :math:`W` [m], :math:`0<W<r`."))
		((Real, coreKn, 1e6, Attr::triggerPostLoad, "Normal stiffness of the aggregate core [N/m]; two cores act in series (:math:`k_{n,c}`)."))
		((Real, shellKn, 1e5, Attr::triggerPostLoad, "Elastic normal stiffness of one paste shell [N/m], for unloading, reloading and tension before yield; two shells act in series. Must be at least the shell's virgin loading slope :math:`2F_{max,comp}/W`."))
		((Real, shellKs, 5e4, Attr::triggerPostLoad, "Elastic tangential stiffness of one paste shell [N/m] (series at the contact)."))
		((Real, maxCompForce, 0.01, Attr::triggerPostLoad, "Compressive force :math:`F_{max,comp}` [N] reached when the shells have been squeezed by :math:`W` (particle–particle) — calibrated on the slump test (Sec. 3.3.1)."))
		((Real, maxTensileForce, -1, Attr::triggerPostLoad, "Peak tensile force :math:`F_{max,ten}` [N] of the paste bridge; negative means equal to ``maxCompForce`` (the paper's 'in theory' equality, read literally). ``extrudem.hcss.contact_parameters`` sets the paste's von Mises tension :math:`\\sqrt{3}\\tau_0\\pi R^2`, which the slump calibration of ``maxCompForce`` leaves alone (docs/contact-law.md)."))
		((Real, tensileYieldForce, 0.003, Attr::triggerPostLoad, "Tensile yield force :math:`F_0` [N] of the paste bridge, :math:`0\\le F_0\\le F_{max,ten}`."))
		((Real, staticYieldStress, 1000, Attr::triggerPostLoad, "Static yield stress of the paste :math:`\\tau_s` [Pa]: shear strength of a contact at rest."))
		((Real, dynamicYieldStress, 300, Attr::triggerPostLoad, "Dynamic (Bingham) yield stress :math:`\\tau_0` [Pa]: shear strength of a flowing contact, also :math:`\\tau_0` of Eq. (3); :math:`\\tau_0\\le\\tau_s`."))
		((Real, eq3StressUnit, 1, Attr::triggerPostLoad, "The unit [Pa] in which Eq. (3)'s :math:`\\min(\\tau_0+9,18)` takes :math:`\\tau_0`, which the paper gives without one: 1 (default) reads it in Pa, so the min() is 18 for every paste with :math:`\\tau_0\\ge` 9 Pa; 1000 reads it in kPa (M1's 338.8 Pa: 9.34, so :math:`D_1` about half as long). > 0."))
		((Real, plasticViscosity, 100, Attr::triggerPostLoad, "Bingham plastic viscosity of the paste :math:`\\mu_p` [Pa·s]."))
		((Real, liquidVolume, 1e-9, Attr::triggerPostLoad, "Paste volume of one contact bridge :math:`V_{liq}` [m³] (Eqs. 3–4)."))
		((Real, contactAngle, 0, Attr::triggerPostLoad, "Contact angle :math:`\\varnothing` of the paste on the aggregate [rad], in [0, π/2] (Eq. 4)."))
		((Real, normalDampingRatio, 0.2, Attr::triggerPostLoad, "Viscous normal damping as a fraction of critical damping [-], in [0, 1] (as PFC's linear-model damping)."))
		,
		createIndex();
		frictionAngle = math::atan(Real(0.5));
	);
	// clang-format on
	REGISTER_CLASS_INDEX(HcssMat, FrictMat);
};
REGISTER_SERIALIZABLE(HcssMat);

} // namespace yade
