// extrudem — Ip2 functors: contact parameters of the hard-core/soft-shell law from the materials.
#pragma once

#include <core/Dispatching.hpp>
#include <pkg/extrudem/HcssMat.hpp>
#include <pkg/extrudem/HcssPhys.hpp>

namespace yade {

class Ip2_HcssMat_HcssMat_HcssPhys : public IPhysFunctor {
public:
	void go(const shared_ptr<Material>& m1, const shared_ptr<Material>& m2, const shared_ptr<Interaction>& I) override;
	FUNCTOR2D(HcssMat, HcssMat);
	// clang-format off
	YADE_CLASS_BASE_DOC(Ip2_HcssMat_HcssMat_HcssPhys, IPhysFunctor,
		"Particle–particle :yref:`HcssPhys` from two :yref:`HcssMat`. Per-particle stiffnesses act in series "
		"(:math:`k=k_1k_2/(k_1+k_2)`); forces, stresses, viscosity, bridge volume, contact angle and damping ratio "
		"are averaged; friction is the smaller one. :math:`h_c=(W_1+W_2)/2`, "
		":math:`k_{n,s}=F_{max,comp}/h_c`, :math:`R^*=2R_1R_2/(R_1+R_2)` with :math:`R_i=r_i-W_i`, "
		":math:`A=\\pi R^{*2}`, :math:`c_n=2\\beta\\sqrt{m^*k_n}`.\n\n"
		"Bridge distances, Eqs. (3)–(4) of the paper read as dimensionless distances in units of the particle "
		"radius, with :math:`r` the harmonic-mean *outer* radius :math:`r^*=2r_1r_2/(r_1+r_2)` [m], "
		":math:`\\tau_0` the dynamic yield stress in the unit ``HcssMat.eq3StressUnit`` (averaged; 1 Pa by default, so the min() equals 18 for every :math:`\\tau_0\\ge` 9 Pa), "
		":math:`\\varnothing` in radians: :math:`D_1=0.0375\\min(\\tau_0+9,18)\\,(V_{liq}/r^{*3})\\,r^*` and "
		":math:`D_f=(1+0.5\\varnothing)\\,(V_{liq}/r^{*3})^{1/3}\\,r^*` (Lian et al.'s rupture distance); both [m], "
		"measured as the gap between the shells.");
	// clang-format on
	DECLARE_LOGGER;
};
REGISTER_SERIALIZABLE(Ip2_HcssMat_HcssMat_HcssPhys);

class Ip2_FrictMat_HcssMat_HcssPhys : public IPhysFunctor {
public:
	void go(const shared_ptr<Material>& m1, const shared_ptr<Material>& m2, const shared_ptr<Interaction>& I) override;
	FUNCTOR2D(FrictMat, HcssMat);
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS(Ip2_FrictMat_HcssMat_HcssPhys, IPhysFunctor,
		"Particle–wall :yref:`HcssPhys` (facets, boxes, planes and walls of nozzle, cone, piston, base, conveyor, "
		"with any :yref:`FrictMat`). Defaults are the paper's wall values (Sec. 3.3.1). One shell meets the wall: "
		":math:`h_c=W/2` (the shell squeezed to the same fraction as between two particles), "
		":math:`k_{n,s}=F_{max,comp}/h_c`; the wall's stiffness acts in series with the shell's and the core's; "
		"no tension bridge (the contact ends when the shell leaves the wall); Coulomb friction ``wallFriction`` on "
		"the whole normal force.",
		((Real, wallKn, 1e10, , "Normal stiffness of the wall [N/m] (paper: 1e10)."))
		((Real, wallKs, 1e10, , "Shear stiffness of the wall [N/m] (paper: 1e10)."))
		((Real, wallDampingRatio, 0.2, , "Viscous coefficient of the wall contact, as a fraction of critical damping [-] (paper: 0.2)."))
		((Real, wallFriction, 0.05, , "Friction coefficient between particle and wall [-] (paper: 0.05)."))
	);
	// clang-format on
	DECLARE_LOGGER;
};
REGISTER_SERIALIZABLE(Ip2_FrictMat_HcssMat_HcssPhys);

} // namespace yade
