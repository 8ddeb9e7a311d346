// extrudem — per-contact parameters and state of the hard-core/soft-shell law.
#pragma once

#include <pkg/dem/FrictPhys.hpp>

namespace yade {

/*! Parameters (set once by an Ip2 functor) and history (updated by the law) of one contact.

Sign convention: forces are positive in compression. ``normalForce``/``shearForce`` (inherited) hold
the total force vectors as YADE's other laws do, so YADE's tools (unbalancedForce, VTK export,
stress computations) work unchanged.
*/
class HcssPhys : public FrictPhys {
public:
	enum Stage { untouched = 0, shellLoading, coreLoading, elastic, tensionYield, hardening, softening };
	//! Compression envelope C(h) [N] at shell overlap h [m] (virgin loading path).
	Real compressionEnvelope(Real overlap) const;
	//! Tension envelope T(s) [N] (magnitude, >= 0) at gap s = -h [m]; 0 for wall contacts.
	Real tensionEnvelope(Real gap) const;
	//! Elastic (unloading/reloading) normal stiffness [N/m] at overlap h.
	Real elasticKn(Real overlap) const { return overlap > coreOverlap ? coreKn : kn; }
	std::string stageName() const;
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS_CTOR_PY(HcssPhys, FrictPhys,
		"Contact of the hard-core/soft-shell law (:yref:`Law2_ScGeom_HcssPhys_HardCoreSoftShell`): its parameters, "
		"derived from the two materials by :yref:`Ip2_HcssMat_HcssMat_HcssPhys` or "
		":yref:`Ip2_FrictMat_HcssMat_HcssPhys`, and its history. Inherited ``kn`` is the elastic shell stiffness "
		"[N/m] (unloading, reloading, tension before yield), ``ks`` the tangential stiffness [N/m], "
		"``tangensOfFrictionAngle`` the Coulomb friction of touching cores (of the wall, for wall contacts).",
		// parameters
		((bool, wallContact, false, Attr::readonly, "The other body is a wall (facet, box, plane, wall): one shell, no tension bridge."))
		((bool, wallIsFirst, false, Attr::readonly, "For wall contacts: the wall is body 1 of the interaction."))
		((Real, shellLoadingKn, 0, , "Virgin loading slope of the shell(s) :math:`k_{n,s}=F_{max,comp}/h_c` [N/m]."))
		((Real, coreKn, 0, , "Normal stiffness once cores are in contact :math:`k_{n,c}` [N/m]."))
		((Real, coreOverlap, 0, , "Shell overlap :math:`h_c` [m] at which :math:`F_{max,comp}` is reached and the cores take over: :math:`(W_1+W_2)/2` between particles, :math:`W/2` at a wall."))
		((Real, shellsThickness, 0, , "Total paste thickness between the cores at first touch :math:`W_1+W_2` [m] (:math:`W` at a wall)."))
		((Real, maxCompForce, 0, , ":math:`F_{max,comp}` [N]."))
		((Real, maxTensileForce, 0, , ":math:`F_{max,ten}` [N]."))
		((Real, tensileYieldForce, 0, , ":math:`F_0` [N]."))
		((Real, hardeningDistance, 0, , ":math:`D_1` [m], gap between the shells where the bridge force peaks (Eq. 3)."))
		((Real, ruptureDistance, 0, , ":math:`D_f` [m], gap between the shells where the bridge breaks and the interaction is deleted (Eq. 4)."))
		((Real, coreRadius, 0, , "Core radius of the contact :math:`R^*=2R_1R_2/(R_1+R_2)` [m] (the particle's core radius at a wall)."))
		((Real, pasteArea, 0, , "Sheared paste area :math:`A=\\pi R^{*2}` [m²], :math:`R^*` the harmonic-mean core radius (the core radius at a wall)."))
		((Real, staticYieldStress, 0, , ":math:`\\tau_s` [Pa]."))
		((Real, dynamicYieldStress, 0, , ":math:`\\tau_0` [Pa]."))
		((Real, plasticViscosity, 0, , ":math:`\\mu_p` [Pa·s]."))
		((Real, normalDamping, 0, , "Viscous normal damping coefficient :math:`c_n=2\\beta\\sqrt{m^*k_n}` [N·s/m]."))
		((Real, wallFriction, 0, , "Coulomb friction coefficient on the whole normal force at a wall [-]."))
		// history
		((int, stage, 0, Attr::readonly, "Stage of the normal law after the last step: 0 untouched, 1 shell loading, 2 core loading, 3 elastic (unloading/reloading), 4 tension yield, 5 hardening, 6 softening; see ``stageName``."))
		((Real, elastoPlasticForce, 0, Attr::readonly, "Rate-independent normal force :math:`F_e` [N], positive in compression (the viscous part excluded)."))
		((Real, viscousNormalForce, 0, Attr::readonly, "Viscous normal force [N] of the last step, positive in compression."))
		((Real, prevOverlap, 0, Attr::readonly, "Shell overlap :math:`h` [m] in the previous step (0 at creation: shells just touched)."))
		((Real, maxOverlap, 0, Attr::readonly, "Largest shell overlap reached [m]."))
		((bool, sliding, false, Attr::readonly, "The contact yielded in shear in the last step (plastic flow)."))
		((Real, age, 0, Attr::readonly, "Time since the contact formed [s]."))
		((Real, restAge, 0, Attr::readonly, "Time since the contact last flowed in shear [s] (for effects such as structural build-up)."))
		((Real, accumulatedSlip, 0, Attr::readonly, "Plastic tangential slip accumulated over the contact's life [m]."))
		((Real, normalDissipation, 0, Attr::readonly, "Energy dissipated in the normal direction (hysteresis and viscosity) [J]."))
		((Real, shearDissipation, 0, Attr::readonly, "Energy dissipated in shear flow [J]."))
		((std::vector<Real>, effectState, , Attr::readonly, "State of the law's effects, each effect owning a slice (see :yref:`HcssEffect`)."))
		,
		createIndex();
		,
		.def("compressionEnvelope", &HcssPhys::compressionEnvelope, (boost::python::arg("overlap")), "Virgin compression force [N] at shell overlap [m].")
		.def("tensionEnvelope", &HcssPhys::tensionEnvelope, (boost::python::arg("gap")), "Magnitude of the largest tensile force [N] at gap [m] between the shells (negative gap = overlap).")
		.def("stageName", &HcssPhys::stageName, "Name of ``stage``.")
	);
	// clang-format on
	REGISTER_CLASS_INDEX(HcssPhys, FrictPhys);
};
REGISTER_SERIALIZABLE(HcssPhys);

inline Real HcssPhys::compressionEnvelope(Real overlap) const
{
	if (overlap <= 0) return 0;                                    // shells apart: no compression
	if (overlap <= coreOverlap) return shellLoadingKn * overlap;   // paste squeezed
	return maxCompForce + coreKn * (overlap - coreOverlap);        // cores carry the rest
}

inline Real HcssPhys::tensionEnvelope(Real gap) const
{
	if (wallContact || gap >= ruptureDistance) return 0;
	if (gap <= 0) return tensileYieldForce;                        // yield while shells still overlap
	if (gap < hardeningDistance) return tensileYieldForce + (maxTensileForce - tensileYieldForce) * gap / hardeningDistance;
	// softening from the peak at D1 to zero at Df (D1 >= Df: no softening branch, rupture at Df)
	return maxTensileForce * (ruptureDistance - gap) / (ruptureDistance - hardeningDistance);
}

} // namespace yade
