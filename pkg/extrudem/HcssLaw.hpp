// extrudem — the hard-core/soft-shell contact law (Sun et al., Sec. 3.2, Fig. 4).
#pragma once

#include <core/Dispatching.hpp>
#include <pkg/dem/ScGeom.hpp>
#include <pkg/extrudem/HcssEffect.hpp>
#include <pkg/extrudem/HcssPhys.hpp>

namespace yade {

class Law2_ScGeom_HcssPhys_HardCoreSoftShell : public LawFunctor {
public:
	bool go(shared_ptr<IGeom>& ig, shared_ptr<IPhys>& ip, Interaction* I) override;
	FUNCTOR2D(ScGeom, HcssPhys);
	// The named parts of the force, in the order go() calls them (inline: not interposable, so the
	// compiler can fold them into go()).
	HcssKinematics kinematics(const ScGeom& geom, const HcssPhys& phys, const Interaction& I) const;
	static bool    ruptured(const HcssKinematics& k, const HcssPhys& phys);
	static HcssStrength strength(const HcssKinematics& k, const HcssPhys& phys);
	static Real     normalForce(const HcssKinematics& k, const HcssStrength& s, HcssPhys& phys);  // shell, core, bridge, viscosity
	static Vector3r shearForce(const HcssKinematics& k, const HcssStrength& s, Real normal, ScGeom& geom, HcssPhys& phys);
	void            applyForces(const HcssForces& f, const ScGeom& geom, HcssPhys& phys, const Interaction& I);
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS(Law2_ScGeom_HcssPhys_HardCoreSoftShell, LawFunctor,
		"Two-phase contact law of fresh concrete (Sun et al., Sec. 3.2, Eqs. 1–4, Fig. 4): a rigid core inside a "
		"soft paste shell. Symbols: :math:`h` the shell overlap (:yref:`ScGeom.penetrationDepth` of spheres of "
		"outer radius :math:`r=R+W`), :math:`s=-h` the gap between the shells; :math:`h_c` = ``coreOverlap`` "
		"(:math:`(W_1+W_2)/2`, :math:`W/2` at a wall). Forces positive in compression.\n\n"
		"**Normal (Fig. 4a).** An elasto-plastic force :math:`F_e` lives between two envelopes. Compression "
		"envelope: :math:`C(h)=0` for :math:`h\\le0`, :math:`k_{n,s}h` for :math:`0<h\\le h_c` (shells squeezed, "
		":math:`k_{n,s}=F_{max,comp}/h_c`), :math:`F_{max,comp}+k_{n,c}(h-h_c)` beyond (cores). Tension envelope "
		"(magnitude, particles only): :math:`T=F_0` for :math:`s\\le0` (the paste yields while shells still "
		"overlap), rising linearly to :math:`F_{max,ten}` at :math:`s=D_1` (hardening), falling linearly to 0 at "
		":math:`s=D_f` (softening), where the interaction is deleted. Each step "
		":math:`F_e\\leftarrow\\mathrm{clamp}(F_e+k_e\\,\\Delta h,\\,-T(s),\\,C(h))` with the elastic stiffness "
		":math:`k_e` = ``kn`` (shell) or ``coreKn`` (:math:`h>h_c`): loading follows :math:`C`, unloading and "
		"reloading are elastic and steeper, so compression, unloading into tension, yield, hardening, softening "
		"and rupture follow one another with history; a loop dissipates its enclosed area. A new contact forms "
		"when the shells touch again (:math:`s=0`, cores :math:`W_1+W_2` apart). A viscous force "
		":math:`c_n\\,\\dot h` adds to :math:`F_e`.\n\n"
		"::\n\n"
		"      F (compression +)\n"
		"      |                        / core: slope k_nc\n"
		"  Fmax,comp ------------------*\n"
		"      |                  ,-'  .  shell loading: slope Fmax,comp/h_c\n"
		"      |             ,-'   /   .\n"
		"      |        ,-'      / unloading (kn)\n"
		"  ----+---'------------/---------------------- h (overlap)\n"
		"      |  D_f   D_1    /0      h_c\n"
		"      |   \\   .--.---*--- -F_0 (tension yield, s<=0)\n"
		"      |    \\ /    hardening to -Fmax,ten at s=D_1, softening to 0 at s=D_f\n\n"
		"**Tangential (Fig. 4b).** Incremental elastic force (``ks``) up to a yield force, then plastic flow: at rest "
		"the limit is :math:`\\tau_sA`; once flowing it is the Bingham force :math:`\\tau_0A+\\mu_pA\\,v_t/\\delta` "
		"(:math:`v_t` the sliding speed, :math:`\\delta` the paste film between cores, bounded below by "
		":math:`h_c/2`), scaled by :math:`1-s/D_f` across an open bridge; plus Coulomb friction "
		":math:`\\tan\\varphi\\,\\max(0,F_e-F_{max,comp})` on the part carried by touching cores. At a wall: "
		"Coulomb friction ``wallFriction`` on the whole normal force (the paper's walls), plus what effects put "
		"in ``HcssStrength.wallYield`` [N] and ``wallViscosity`` [N·s/m] (zero by default).\n\n"
		"**Effects.** ``effects`` lists optional :yref:`HcssEffect` objects, called with the kinematics and the "
		"contact state before (strengths) and after (forces, torques) the parts above.",
		((std::vector<shared_ptr<HcssEffect>>, effects, , , "Optional physical effects (:yref:`HcssEffect` subclasses), applied in order."))
		((int, normalDissipIx, -1, (Attr::hidden | Attr::noSave), "Index for the energy tracker."))
		((int, shearDissipIx, -1, (Attr::hidden | Attr::noSave), "Index for the energy tracker."))
		((int, elastPotentialIx, -1, (Attr::hidden | Attr::noSave), "Index for the energy tracker."))
	);
	// clang-format on
	DECLARE_LOGGER;
};
REGISTER_SERIALIZABLE(Law2_ScGeom_HcssPhys_HardCoreSoftShell);

} // namespace yade
