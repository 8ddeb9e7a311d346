// extrudem effect: the concrete's incompressibility, a pressure each particle's contacts share (one file: class,
// registration, code). Many-body: a particle's pressure sums the volume it lost over all its contacts; with a
// permeability, the paste flows from particle to particle down the pressure's gradient (endStep).
#include <core/Scene.hpp>
#include <pkg/common/InsertionSortCollider.hpp>
#include <pkg/dem/ScGeom.hpp>
#include <lib/high-precision/Constants.hpp>
#include <pkg/common/Sphere.hpp>
#include <pkg/extrudem/HcssEffect.hpp>
#include <pkg/extrudem/HcssMat.hpp>
#include <atomic>
#include <set>
#include <mutex>
#ifdef YADE_OPENMP
#include <omp.h>
#endif

namespace yade {

class HcssIncompressibility : public HcssEffect {
	// The caps' volume each body loses in this step, summed per thread (walls: the deepest cap, below) as the law
	// visits its contacts; at the first contact of the next step the sums become the bodies' pressures for that
	// step (one step behind, as YADE's explicit scheme is for every force).
	mutable std::vector<std::vector<Real>> capsBy, wallCapBy;            // [thread][body id] [m3]
	// per thread and body, how fast those caps grow with the body's own radius (the others' held) [m2]: what the
	// drainage's step limit needs to know of a transfer's effect on the pressures (endStep)
	mutable std::vector<std::vector<Real>> capRateBy, wallCapRateBy;
	mutable long                           sumsStep = -1;                // the step the sums belong to (-1: none yet)
	mutable std::vector<Real>              radius, volume, modulusCap;   // per body [m], [m3], [Pa]; 0 for walls
	mutable std::mutex                     stepLock;
	mutable std::atomic<long>              stepReady { -1 };
	void                                   beginStep(Scene* scene) const;
	void                                   prepareBody(Scene* scene, size_t id) const;
	// drainage (endStep): per body, the radius its bound was computed with and the step of that bound
	mutable std::vector<Real>              radiusAtBound;
	mutable std::vector<int>               boundIter;
	mutable std::vector<Real>              residualShells; // per body: the thinnest shell [m] drainage leaves
	//! the most of its drainable paste a giver may pass in one step along a contact that the transfer does not relieve
	static constexpr Real                  unrelievedShare = 0.01;
	void                                   prepareDrainage(Scene* scene) const;
	//! Per body, the caps' volume [m3] summed over the threads' sums of the step (walls: the deepest cap); with
	//! ``rates``, also their derivative by the body's own radius [m2].
	std::vector<Real>                      lostVolumes(size_t n, std::vector<Real>* rates = nullptr) const;
	//! A cap's volume [m3] of height c on a sphere of radius r, and its partial derivatives by c and by r [m2].
	static Real                            capVolume(Real c, Real r) { return Mathr::PI * c * c * (3 * r - c) / 3; }
	static Real                            capByHeight(Real c, Real r) { return Mathr::PI * c * (2 * r - c); }
	static Real                            capByRadius(Real c) { return Mathr::PI * c * c; }
	//! The caps two overlapping spheres lose at the ratio plane (class doc): heights c1, c2 [m] and the
	//! derivatives [m2] of cap 1 by r1 and by r2, at centre distance d.
	static void                            ratioCaps(Real r1, Real r2, Real d, Real& c1, Real& c2, Real& cap1ByR1, Real& cap1ByR2, Real& cap2ByR2, Real& cap2ByR1);
	//! Two overlapping spheres cut at their radical plane: the centres' distance d and the plane's distance x1 from
	//! centre 1 [m], for radii r1, r2 and overlap h.
	static void                            radicalPlane(Real r1, Real r2, Real h, Real& d, Real& x1);
	//! The paste's yield gradient tau0 / r_h [Pa/m] for a grain fraction, grain diameter [m] and yield stress [Pa].
	static Real                            yieldGradient(Real grains, Real diameter, Real yield);
	void                                   drainTo(Scene* scene, const std::vector<Real>& gain, const std::vector<Real>& massIn, const std::vector<Vector3r>& momentumIn, const std::vector<Real>& massOut) const;
	static int thread()
	{
#ifdef YADE_OPENMP
		return omp_get_thread_num();
#else
		return 0;
#endif
	}
	static int threads()
	{
#ifdef YADE_OPENMP
		return omp_get_max_threads();
#else
		return 1;
#endif
	}

public:
	void addForces(const HcssKinematics& k, const HcssPhys& phys, HcssForces& f, Real* state) const override;
	void endStep(Scene* scene) const override;
	//! Tangent modulus dp/dstrain [Pa] at volumetric strain [-], capped at ``cap`` [Pa] (0 below zero strain).
	Real tangentAt(Real strain, Real cap) const;
	//! Darcy flux [m3/s] between two particles: face [m2], pressure difference [Pa], centre distance [m], grain
	//! fraction [-], grain diameter [m], paste's yield stress [Pa] and plastic viscosity [Pa s].
	Real darcyFlux(Real face, Real dp, Real distance, Real grains, Real diameter, Real yield, Real viscosity) const;
	void postLoad(HcssIncompressibility&);
	//! Pressure [Pa] at volumetric strain [-] (> 0 compressed), the tangent modulus capped at ``cap`` [Pa].
	Real pressureAt(Real strain, Real cap) const;
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS_CTOR_PY(HcssIncompressibility, HcssEffect,
		"The concrete's incompressibility: a fresh concrete changes its volume only by compressing its entrapped "
		"air. The shells of the paper's law let their paste vanish where they overlap, so a confined column (the "
		"extruder's barrel) can halve its volume; this effect gives the volume back its pressure.\n\n"
		"**Strain.** Each particle *i* stands for the volume of concrete :math:`V_i=\\frac43\\pi r_i^3-L_i^0` "
		"[m³] it held when the effect started (the specimen as prepared: the sums of the first step in which the law "
		"called the effect, which is the step it is switched on in any specimen with a contact; a body without "
		"contacts then has :math:`L_i^0=0`, one added later its own first step), :math:`L_i` being the volume of the "
		"spherical caps it loses to its contacts (at a wall the cap of height *h*; a particle's wall contacts count "
		"as one cap, the deepest, since a facet mesh gives one contact per facet touched). Two particles' caps are "
		"cut at the plane that divides their centres' distance *d* in the ratio of their radii, "
		":math:`x_1=d\\,r_1/(r_1+r_2)` from centre 1: there both caps have the same height relative to their "
		"sphere, :math:`(r_1+r_2-d)/(r_1+r_2)`, so a uniform compression takes the same fraction of every "
		"particle's volume whatever its size (at the radical plane, the spheres' intersection circle, the smaller "
		"sphere would lose the larger share: in `quick`'s M1 barrel packings 1–3 its smallest third by core took "
		"1.53–1.56 times the largest third's strain, bench/strain_bias.py). Its volumetric strain is :math:`\\varepsilon_i=(L_i-L_i^0)/V_i` (> 0 compressed; the "
		"prepared state costs nothing, and a particle that loses contacts feels no suction: the paste bridge's "
		"tension is the law's).\n\n"
		"**Pressure.** The air, a volume fraction :math:`\\phi=p_0/K_0` of the concrete at the atmospheric "
		"pressure :math:`p_0`, follows Boyle's law: :math:`p_i=p_0\\varepsilon_i/(\\phi-\\varepsilon_i)` [Pa] "
		"(small-strain bulk modulus :math:`K_0`, the strength), stiffening without bound as the air is squeezed "
		"out. Below :math:`K_0=p_0` the air content would pass 1: there the law is read as what it tends to, "
		":math:`p\\approx K_0\\varepsilon`, so that the strength runs continuously down to 0 (no effect). Its tangent modulus is capped at :math:`K_{max,i}=k_{n,c}V_i/A_{ref}^2` with "
		":math:`A_{ref}=\\pi W(2r-W)` the contact face of two equal particles whose cores touch (W the larger of the "
		"shell now and the shell when the drainage started, below): the pressure "
		"term of a contact is then no stiffer than the two cores in series (:math:`k_{n,c}/2`, the stiffest "
		"element the law's time step is set for, extrudem.hcss.critical_timestep); beyond it the pressure rises at "
		":math:`K_{max,i}` (the model's rigid). The term couples a particle's Z contacts: pressed on all sides its "
		"breathing mode has :math:`\\omega^2\\approx(Z+1)k_{n,c}/(4m)`, so at the default step "
		"(:math:`\\omega\\Delta t=0.4` for one core contact) :math:`\\omega\\Delta t\\approx0.72` at Z = 12, "
		"within the scheme's limit of 2.\n\n"
		"**Force.** A contact whose shells overlap is pushed apart by :math:`\\frac12(p_1+p_2)\\pi a^2` [N] "
		"(a wall by :math:`p\\,\\pi a^2`), *a* the radius of its contact face. The pressure is the pore pressure "
		"of the paste, so it adds no friction (the effective-stress principle): the law's Coulomb terms see the "
		"shells' and cores' force only.\n\n"
		"**What is left of a bias by size.** The caps count the contacts a particle has, not the cell it fills: in a "
		"random packing a big particle has more neighbours (in `quick`'s M1 barrels 6.2–9.7 against 5.0–7.9 for the "
		"smallest third), so under one uniform compression the smallest third's strain is 0.74–0.87 of the largest "
		"third's (bench/strain_bias.py, packings 1–3; 0.756 in pressure at `test`, tests/test_drainage.py, xfail), "
		"where a Voronoi cell would give both the same; the strain's scatter among interior particles is 26–45 % "
		"of its mean (29–49 % at the radical plane). In a lattice whose particles all have six neighbours both "
		"sizes get one pressure (tests/test_drainage.py).\n\n"
		"**Drainage** (``permeabilityFactor`` > 0; off by default). The pressure is the paste's pore pressure, and "
		"the paste can flow through the grains down its gradient while they stand (liquid-phase migration, the "
		"self-filtration of a mix squeezed through a narrow outlet). Between two particles whose shells overlap, "
		"the paste flows from the higher pressure to the lower at Darcy's rate for a Bingham paste beyond its "
		"yield gradient, :math:`Q=\\frac{\\kappa}{\\mu_p}\\pi a^2\\,\\max(0,|p_1-p_2|/\\ell-G_y)` [m³/s], *a* the "
		"contact face's radius and :math:`\\ell` the centres' distance. The permeability is Kozeny–Carman's, "
		":math:`\\kappa=f\\,d^2(1-\\phi)^3/(180\\phi^2)` [m²] (*f* = ``permeabilityFactor``), with *d* the contact's "
		"core diameter :math:`2R^*` and :math:`\\phi` the grain fraction, the mean over the two particles of "
		":math:`\\frac43\\pi R^3/V_i` (each particle's own core in the concrete it holds, kept within [0.001, "
		"0.95]); the yield gradient is :math:`G_y=\\tau_0/r_h` with the hydraulic radius :math:`r_h=(1-\\phi)d/(6\\phi)` "
		"(a Bingham fluid flows in a capillary of radius :math:`2r_h` beyond :math:`2\\tau_0/(2r_h)`), "
		":math:`\\tau_0` and :math:`\\mu_p` the contact's; the pressures are those of the step's own caps (the state "
		"after every earlier transfer). A step moves :math:`Q\\Delta t` but never more than "
		"half of the volume that would bring the two pressures to the yield gradient's difference, divided by the "
		"larger number of draining contacts of the two, so that the explicit exchange stays stable at any "
		"permeability. That volume follows from how a transfer moves the two pressures: the giver's sphere shrinks, so its caps "
		"with all its contacts shrink, but the one with the taker grows as the taker does, and it holds less "
		"concrete; the taker the reverse (the caps' derivatives by the radii, summed as the law visits the "
		"contacts). A transfer that would not narrow the difference (a big particle giving to a small one can raise "
		"its own strain: the small one's caps grow faster) moves Darcy's volume, but at most 1 % of the giver's "
		"drainable paste (above its floor, below) per contact and step. "
		"A particle keeps ``residualShell`` of the shell it had when the drainage started (its mass then no less "
		"than :math:`((R+0.1W)/(R+W))^3`, about 0.4 for `quick`'s smallest grains at the default: the time step, set "
		"at the start for the lightest particle, then has :math:`\\omega\\Delta t` 1.6 times larger, within the "
		"scheme's limit of 2 up to about 25 core contacts at the default safety 0.4). The paste moves as "
		"volume of the YADE sphere (the core stays): the giver's radius shrinks, the receiver's grows, the mass "
		"moves at the giver's density and brings its momentum (so mass and momentum are conserved, but for an imposed "
		"velocity component, which stays imposed; the spin is "
		"kept, the inertia follows :math:`\\frac25mr^2`). Every particle gets its own copy of its material at the "
		"drainage's first step, whose ``shellThickness`` follows the radius, and each contact's shell thickness, "
		":math:`h_c` and shell slope follow it; the bridge's distances (Eqs. 3–4) keep their values from the "
		"contact's creation. When a sphere's growth since its bound was made plus its displacement reach 0.9 of the "
		"bound's ``sweepLength``, the collider is asked to run (``Scene.doSort``): YADE's collider watches "
		"displacements only. Only particle–particle contacts pass paste: walls "
		"hold it. **Not yet shown usable in a column** (docs/contact-law.md): with the caps cut at the radical plane "
		"(until 2026-12-18) a small particle took a larger strain than a big one under the same compression (5.25 "
		"times in a lattice of 2 and 3 mm spheres), and in a `quick` 15 mm extrusion one particle grew to 4.6 times "
		"its radius within 2.1 s as the paste flowed from small particles to big ones; the ratio plane removes that "
		"bias, and no column has run with it yet. Departure from the paper (whose particles carry their paste for ever); Kozeny–Carman and the "
		"yield gradient as in the filtration of fresh concrete and mortars (Perrot, Rangeard, Mélinge, Estellé & Lanos, "
		"*Extrusion criterion for firm cement-based materials*, Appl. Rheol. 19 (2009) 53042: the liquid phase "
		"migrating through the granular skeleton under the extrusion pressure).\n\n"
		"Departure from the paper: its law has no volume constraint. References: Boyle's law for the entrapped "
		"air of fresh concrete, as ASTM C231's pressure method reads the air content; a particle's force "
		"depending on the volume it loses to all its contacts, as in the multi-contact DEM of compressible "
		"grains (Brodu, Dijksman & Behringer, *Nat. Commun.* 6 (2015) 6361).",
		((Real, bulkModulus, 101325.0 / 0.03, Attr::triggerPostLoad, "Small-strain bulk modulus :math:`K_0=p_0/\\phi` [Pa] of the concrete, in [0, 1e8]; the default is 3 % of entrapped air (ACI 211.1, non-air-entrained concrete at its smallest tabulated aggregate, 9.5 mm). 0: no effect."))
		((Real, atmosphericPressure, 101325.0, Attr::triggerPostLoad, "Pressure :math:`p_0` [Pa] of the air in the prepared concrete, > 0."))
		((std::vector<Real>, referenceLoss, , Attr::readonly, "Per body id: the caps' volume :math:`L_i^0` [m³] the body had lost when the effect started, -1 before its first measured step and for walls (kept in saved scenes, so a resumed run keeps its reference)."))
		((std::vector<Real>, pressure, , Attr::readonly, "Per body id: the pressure :math:`p_i` [Pa] of the last step (0 for walls). A loaded scene applies the saved pressures in its first step, then its own."))
		((Real, permeabilityFactor, 0, Attr::triggerPostLoad, "Drainage: the factor *f* [-] on Kozeny–Carman's permeability, in [0, 100]; 0 (default): the paste stays in its particle."))
		((Real, residualShell, 0.1, Attr::triggerPostLoad, "Drainage: the fraction [-] of its shell a particle keeps, in (0, 1) (a shell drained away entirely would leave the law no film); never less than :math:`1.001\\cdot2F_{max,comp}/k_{n,s}`, the thinnest shell whose elastic slope is still at least its loading slope (HcssMat's own condition)."))
		((std::vector<Real>, coreRadii, , Attr::readonly, "Drainage: per body id, the core radius R [m] (the sphere's radius less the shell) when the drainage started; -1 for walls."))
		((std::vector<Real>, startShells, , Attr::readonly, "Drainage: per body id, the shell thickness [m] when the drainage started; -1 for walls."))
		((Real, drainedVolume, 0, Attr::readonly, "Drainage: the paste volume [m³] moved from particle to particle so far (every transfer counted once).")),
		/* ctor: the strength and its physical range, as data */
		strength = "bulkModulus"; strengthRange = Vector2r(0, 1e8);
		,
		.def("pressureAt", &HcssIncompressibility::pressureAt, (boost::python::arg("strain"), boost::python::arg("cap")), "Pressure [Pa] at volumetric strain [-] with the tangent modulus capped at ``cap`` [Pa].")
		.def("tangentAt", &HcssIncompressibility::tangentAt, (boost::python::arg("strain"), boost::python::arg("cap")), "Tangent modulus [Pa] at volumetric strain [-] with the cap ``cap`` [Pa].")
		.def("darcyFlux", &HcssIncompressibility::darcyFlux, (boost::python::arg("face"), boost::python::arg("dp"), boost::python::arg("distance"), boost::python::arg("grains"), boost::python::arg("diameter"), boost::python::arg("yield_"), boost::python::arg("viscosity")), "Drainage flux [m³/s] between two particles (see the class doc): contact face [m²], pressure difference [Pa], centre distance [m], grain fraction [-], grain diameter [m], yield stress [Pa], plastic viscosity [Pa s].")
	);
	// clang-format on
};
REGISTER_SERIALIZABLE(HcssIncompressibility);

YADE_PLUGIN((HcssIncompressibility));

void HcssIncompressibility::postLoad(HcssIncompressibility&)
{
	hcssRequireStrength(*this, bulkModulus, "HcssIncompressibility", "[Pa]");
	hcssRequire(atmosphericPressure > 0, "HcssIncompressibility", "atmosphericPressure", atmosphericPressure, "> 0 [Pa]");
	hcssRequire(permeabilityFactor >= 0 && permeabilityFactor <= 100, "HcssIncompressibility", "permeabilityFactor", permeabilityFactor, "in [0, 100]");
	hcssRequire(residualShell > 0 && residualShell < 1, "HcssIncompressibility", "residualShell", residualShell, "in (0, 1)");
}

Real HcssIncompressibility::pressureAt(Real strain, Real cap) const
{
	hcssRequire(cap > 0, "HcssIncompressibility", "pressureAt(cap)", cap, "> 0 [Pa]");
	if (bulkModulus <= 0 || strain <= 0) return 0;
	const Real p0 = atmosphericPressure, air = p0 / bulkModulus;
	// Boyle's tangent p0 air / (air - e)^2 reaches the cap at e = air - sqrt(p0 air / cap)
	const Real capped = math::max(Real(0), air - math::sqrt(p0 * air / cap));
	if (strain <= capped) return p0 * strain / (air - strain);
	return p0 * capped / (air - capped) + cap * (strain - capped);
}

void HcssIncompressibility::prepareBody(Scene* scene, size_t id) const
{
	radius[id] = volume[id] = modulusCap[id] = 0;
	const auto& b = Body::byId(id, scene);
	if (!b) return;
	const auto* sphere   = dynamic_cast<const Sphere*>(b->shape.get());
	const auto* material = dynamic_cast<const HcssMat*>(b->material.get());
	if (!sphere || !material) return; // a wall: it holds no concrete
	const Real r = sphere->radius, W = material->shellThickness, whole = 4.0 / 3.0 * Mathr::PI * r * r * r;
	radius[id]   = r;
	if (referenceLoss[id] < 0) return; // its reference comes with its first measured step
	// caps of several contacts may overlap one another: the floor keeps a deeply buried particle's volume positive
	volume[id]      = math::max(whole - referenceLoss[id], Real(0.01) * whole);
	// a drained shell keeps the face of its shell at the start: its contacts' faces stay as large as they were (the
	// centres do not move when paste leaves), and a cap from the thinner shell would make the pressure term many
	// times stiffer than the cores the time step is set for
	const Real shell = id < startShells.size() ? math::max(W, startShells[id]) : W;
	const Real face  = Mathr::PI * shell * (2 * r - shell);
	modulusCap[id]   = material->coreKn * volume[id] / (face * face);
}

void HcssIncompressibility::beginStep(Scene* scene) const
{
	std::lock_guard<std::mutex> guard(stepLock);
	if (stepReady.load(std::memory_order_relaxed) == scene->iter) return; // another thread did it
	auto&        self = const_cast<HcssIncompressibility&>(*this); // the saved history; this object is never const
	const size_t n    = scene->bodies->size();
	const bool   measured = sumsStep >= 0 && sumsStep == scene->iter - 1; // the last step summed every contact
	const bool   resumed  = sumsStep < 0 && self.pressure.size() == n;   // a loaded scene: its saved pressures
	const std::vector<Real> lost = measured ? lostVolumes(n) : std::vector<Real>(n, 0);
	if (radius.size() != n) { // bodies came, or the scene was loaded
		self.referenceLoss.resize(n, -1);
		radius.assign(n, 0);
		volume.assign(n, 0);
		modulusCap.assign(n, 0);
		for (size_t i = 0; i < n; i++)
			prepareBody(scene, i);
	}
	if (measured)
		for (size_t i = 0; i < n; i++)
			if (radius[i] > 0 && self.referenceLoss[i] < 0) { // its first measured step is its reference
				self.referenceLoss[i] = lost[i];
				prepareBody(scene, i);
			}
	if (!resumed) self.pressure.assign(n, 0); // not measured (the first step, or none in the last): none
	if (measured)
		for (size_t i = 0; i < n; i++)
			if (volume[i] > 0) self.pressure[i] = pressureAt((lost[i] - self.referenceLoss[i]) / volume[i], modulusCap[i]);
	for (auto* sums : { &capsBy, &wallCapBy, &capRateBy, &wallCapRateBy }) sums->resize(threads());
	for (auto* sums : { &capsBy, &wallCapBy, &capRateBy, &wallCapRateBy })
		for (auto& v : *sums)
			v.assign(n, 0);
	sumsStep = scene->iter;
	stepReady.store(scene->iter, std::memory_order_release);
}

void HcssIncompressibility::addForces(const HcssKinematics& k, const HcssPhys&, HcssForces& f, Real*) const
{
	if (bulkModulus <= 0) return;
	if (stepReady.load(std::memory_order_acquire) != k.scene->iter) beginStep(k.scene);
	if (k.overlap <= 0) return;
	const auto   n  = static_cast<Body::id_t>(radius.size());
	const Real   r1 = k.id1 < n ? radius[k.id1] : 0, r2 = k.id2 < n ? radius[k.id2] : 0;
	const Real   h  = k.overlap;
	Real         face2, p;
	if (r1 > 0 && r2 > 0) { // the face at the radical plane, x1 from centre 1; the caps at the radii's ratio plane
		Real d, x1, c1, c2, cap1ByR1, cap1ByR2, cap2ByR2, cap2ByR1;
		radicalPlane(r1, r2, h, d, x1);
		ratioCaps(r1, r2, d, c1, c2, cap1ByR1, cap1ByR2, cap2ByR2, cap2ByR1);
		auto& caps  = capsBy[thread()];
		auto& rates = capRateBy[thread()];
		caps[k.id1] += capVolume(c1, r1);
		caps[k.id2] += capVolume(c2, r2);
		rates[k.id1] += cap1ByR1;
		rates[k.id2] += cap2ByR2;
		face2 = r1 * r1 - x1 * x1;
		p     = Real(0.5) * (pressure[k.id1] + pressure[k.id2]);
	} else if (r1 > 0 || r2 > 0) { // a wall: the cap of height h; a facet mesh gives a contact per facet touched, so
		// a particle's wall caps count as one, the deepest (not their sum)
		const Body::id_t id = r1 > 0 ? k.id1 : k.id2;
		const Real       r  = math::max(r1, r2), c = math::min(h, 2 * r);
		Real& deepest = wallCapBy[thread()][id];
		if (capVolume(c, r) > deepest) {
			deepest                         = capVolume(c, r);
			wallCapRateBy[thread()][id] = c < 2 * r ? capByHeight(c, r) + capByRadius(c) : 0; // c = r - distance
		}
		face2 = c * (2 * r - c);
		p     = pressure[id];
	} else {
		return; // bodies the effect has not seen yet (appended in this step)
	}
	f.normal += p * Mathr::PI * math::max(face2, Real(0));
}

Real HcssIncompressibility::tangentAt(Real strain, Real cap) const
{
	hcssRequire(cap > 0, "HcssIncompressibility", "tangentAt(cap)", cap, "> 0 [Pa]");
	if (bulkModulus <= 0 || strain < 0) return 0;
	const Real p0 = atmosphericPressure, air = p0 / bulkModulus;
	const Real capped = math::max(Real(0), air - math::sqrt(p0 * air / cap));
	return strain <= capped ? p0 * air / ((air - strain) * (air - strain)) : cap;
}

std::vector<Real> HcssIncompressibility::lostVolumes(size_t n, std::vector<Real>* rates) const
{
	std::vector<Real> lost(n, 0);
	if (rates) rates->assign(n, 0);
	for (size_t t = 0; t < capsBy.size(); t++)
		for (size_t i = 0; i < n && i < capsBy[t].size(); i++) {
			lost[i] += capsBy[t][i];
			if (rates) (*rates)[i] += capRateBy[t][i];
		}
	for (size_t i = 0; i < n; i++) {
		Real deepest = 0, rate = 0;
		for (size_t t = 0; t < wallCapBy.size(); t++)
			if (i < wallCapBy[t].size() && wallCapBy[t][i] > deepest) {
				deepest = wallCapBy[t][i];
				rate    = wallCapRateBy[t][i];
			}
		lost[i] += deepest;
		if (rates) (*rates)[i] += rate;
	}
	return lost;
}

void HcssIncompressibility::ratioCaps(Real r1, Real r2, Real d, Real& c1, Real& c2, Real& cap1ByR1, Real& cap1ByR2, Real& cap2ByR2, Real& cap2ByR1)
{
	// c_i = r_i (1 - d/R), R = r1 + r2: a uniform compression takes the same fraction of both spheres
	const Real R = r1 + r2, s = 1 - d / R;
	auto       side = [&](Real ri, Real& c, Real& byOwn, Real& byOther) {
                c = ri * s;
                if (c <= 0 || c >= 2 * ri) { // not overlapping, or the whole sphere: clamped, no slope
                        c       = math::min(math::max(c, Real(0)), 2 * ri);
                        byOwn   = 0;
                        byOther = 0;
                        return;
                }
                const Real byHeight = capByHeight(c, ri);
                byOwn               = byHeight * (s + ri * d / (R * R)) + capByRadius(c);
                byOther             = byHeight * ri * d / (R * R);
	};
	side(r1, c1, cap1ByR1, cap1ByR2);
	side(r2, c2, cap2ByR2, cap2ByR1);
}

void HcssIncompressibility::radicalPlane(Real r1, Real r2, Real h, Real& d, Real& x1)
{
	d  = math::max(r1 + r2 - h, Real(1e-3) * (r1 + r2));
	x1 = math::min(math::max((d * d + r1 * r1 - r2 * r2) / (2 * d), -r1), r1);
}

Real HcssIncompressibility::yieldGradient(Real grains, Real diameter, Real yield)
{
	return 6 * grains * math::max(yield, Real(0)) / ((1 - grains) * diameter); // tau0 / r_h, r_h = (1 - phi) d / (6 phi)
}

Real HcssIncompressibility::darcyFlux(Real face, Real dp, Real distance, Real grains, Real diameter, Real yield, Real viscosity) const
{
	hcssRequire(distance > 0, "HcssIncompressibility", "darcyFlux(distance)", distance, "> 0 [m]");
	hcssRequire(grains > 0 && grains < 1, "HcssIncompressibility", "darcyFlux(grains)", grains, "in (0, 1)");
	hcssRequire(diameter > 0, "HcssIncompressibility", "darcyFlux(diameter)", diameter, "> 0 [m]");
	hcssRequire(viscosity > 0, "HcssIncompressibility", "darcyFlux(viscosity)", viscosity, "> 0 [Pa s]");
	const Real open = 1 - grains;
	const Real kappa = permeabilityFactor * diameter * diameter * open * open * open / (180 * grains * grains);
	const Real excess = math::abs(dp) / distance - yieldGradient(grains, diameter, yield);
	return excess > 0 ? kappa / viscosity * math::max(face, Real(0)) * excess : 0;
}

void HcssIncompressibility::prepareDrainage(Scene* scene) const
{
	auto&        self = const_cast<HcssIncompressibility&>(*this);
	const size_t n    = radius.size();
	if (self.coreRadii.size() != n) { self.coreRadii.resize(n, -1); self.startShells.resize(n, -1); }
	radiusAtBound.assign(n, 0);
	boundIter.assign(n, -1);
	residualShells.assign(n, 0);
	for (size_t i = 0; i < n; i++) {
		if (radius[i] <= 0) continue; // a wall
		const auto& b = Body::byId(i, scene);
		if (self.coreRadii[i] < 0) { // not prepared yet (a loaded scene's are)
			const auto& shared = *static_cast<const HcssMat*>(b->material.get());
			if (shared.plasticViscosity <= 0)
				throw std::invalid_argument("HcssIncompressibility.permeabilityFactor > 0 needs a paste viscosity: body #" + std::to_string(i)
				                            + " has HcssMat.plasticViscosity=" + std::to_string(double(shared.plasticViscosity)) + ", must be > 0 [Pa s]");
			// every particle its own material, so that its shell thickness can follow its radius
			auto own    = shared_ptr<HcssMat>(new HcssMat(shared));
			own->id     = -1;
			b->material = own;
			self.coreRadii[i]   = radius[i] - own->shellThickness;
			self.startShells[i] = own->shellThickness;
		}
		// HcssMat requires shellKn >= 2 F_max,comp / W (the elastic slope at least the virgin one): the floor keeps it
		const auto& mat   = *static_cast<const HcssMat*>(b->material.get());
		residualShells[i] = math::max(residualShell * startShells[i], Real(1.001) * 2 * mat.maxCompForce / mat.shellKn);
	}
}

void HcssIncompressibility::endStep(Scene* scene) const
{
	if (bulkModulus <= 0 || permeabilityFactor <= 0) return;
	if (stepReady.load(std::memory_order_acquire) != scene->iter) return; // the law met no contact in this step
	const size_t n = radius.size();
	if (pressure.size() != n || scene->bodies->size() != n) return; // bodies came: the next step prepares them
	if (coreRadii.size() != n || radiusAtBound.size() != n) prepareDrainage(scene);
	const Real dt = scene->dt;
	auto sphereVolume = [](Real r) { return 4.0 / 3.0 * Mathr::PI * r * r * r; };
	auto grainFraction = [&](size_t i) {
		return math::min(math::max(sphereVolume(coreRadii[i]) / volume[i], Real(1e-3)), Real(0.95));
	};
	std::vector<Real>       rates;
	const std::vector<Real> lost = lostVolumes(n, &rates); // this step's caps, as the next step's beginStep will sum them
	// the pressures of the state now: pressure[] is a step behind and misses the last step's transfers, which
	// would let two steps in a row take the same excess and overshoot the yield gradient
	std::vector<Real> now(n, 0), strain(n, 0), tangent(n, 0); // [Pa], [-], [Pa]
	for (size_t i = 0; i < n; i++)
		if (volume[i] > 0) {
			strain[i]  = (lost[i] - referenceLoss[i]) / volume[i];
			now[i]     = pressureAt(strain[i], modulusCap[i]);
			tangent[i] = tangentAt(strain[i], modulusCap[i]);
		}
	auto shell = [](Real r) { return 4 * Mathr::PI * r * r; }; // dV/dr of a sphere [m2]
	// how fast moving paste from g to t lowers p_g - p_t [Pa/m3]: the giver's sphere shrinks (its caps with all its
	// contacts shrink, the one with t grows as t does) and holds less concrete; the taker the reverse
	auto relief = [&](Body::id_t g, Body::id_t t, Real gByT, Real tByG) {
		const Real giver = (-rates[g] / shell(radius[g]) + gByT / shell(radius[t]) + strain[g]) / volume[g];
		const Real taker = (rates[t] / shell(radius[t]) - tByG / shell(radius[g]) - strain[t]) / volume[t];
		return tangent[t] * taker - tangent[g] * giver;
	};
	struct Transfer {
		Body::id_t from, to;
		Real       volume, ceiling;
	};
	std::vector<Transfer> transfers;
	std::vector<int>      draining(n, 0);
	for (const auto& I : *scene->interactions) {
		if (!I->isReal()) continue;
		const Body::id_t id1 = I->getId1(), id2 = I->getId2();
		if (id1 < 0 || id2 < 0 || size_t(id1) >= n || size_t(id2) >= n || volume[id1] <= 0 || volume[id2] <= 0) continue;
		const auto* geom = dynamic_cast<const ScGeom*>(I->geom.get());
		const auto* phys = dynamic_cast<const HcssPhys*>(I->phys.get());
		if (!geom || !phys || phys->wallContact || geom->penetrationDepth <= 0) continue;
		const Real r1 = radius[id1], r2 = radius[id2], h = geom->penetrationDepth;
		Real d, x1;
		radicalPlane(r1, r2, h, d, x1);
		const Real face = Mathr::PI * math::max(r1 * r1 - x1 * x1, Real(0));
		const Real dp = now[id1] - now[id2];
		const Real phi = 0.5 * (grainFraction(id1) + grainFraction(id2)), diameter = 2 * phys->coreRadius;
		const Real q = darcyFlux(face, dp, d, phi, diameter, phys->dynamicYieldStress, phys->plasticViscosity);
		if (q <= 0) continue;
		const Real yieldDrop = yieldGradient(phi, diameter, phys->dynamicYieldStress) * d;
		Real       c1, c2, cap1ByR1, cap1ByR2, cap2ByR2, cap2ByR1;
		ratioCaps(r1, r2, d, c1, c2, cap1ByR1, cap1ByR2, cap2ByR2, cap2ByR1);
		const Real rate    = dp > 0 ? relief(id1, id2, cap1ByR2, cap2ByR1) : relief(id2, id1, cap2ByR1, cap1ByR2);
		// the volume that would bring the pair to the yield gradient's difference; none if the transfer does not
		// relieve the pair: then Darcy's volume, but never more than a step's share of the giver's drainable paste
		const Body::id_t g         = dp > 0 ? id1 : id2;
		const Real       drainable = math::max(sphereVolume(radius[g]) - sphereVolume(coreRadii[g] + residualShells[g]), Real(0));
		const Real       ceiling   = rate > 0 ? (math::abs(dp) - yieldDrop) / rate : math::min(q * dt, unrelievedShare * drainable);
		transfers.push_back(dp > 0 ? Transfer { id1, id2, q * dt, ceiling } : Transfer { id2, id1, q * dt, ceiling });
		draining[id1]++;
		draining[id2]++;
	}
	if (transfers.empty()) return;
	std::vector<Real> outflow(n, 0);
	for (auto& t : transfers) {
		t.volume = math::min(t.volume, Real(0.5) * t.ceiling / math::max(draining[t.from], draining[t.to]));
		outflow[t.from] += t.volume;
	}
	std::vector<Real>     gain(n, 0), massIn(n, 0), massOut(n, 0);
	std::vector<Vector3r> momentumIn(n, Vector3r::Zero());
	auto& self = const_cast<HcssIncompressibility&>(*this);
	for (const auto& t : transfers) {
		const size_t i = t.from;
		const Real   floor = sphereVolume(coreRadii[i] + residualShells[i]);
		const Real   available = math::max(sphereVolume(radius[i]) - floor, Real(0));
		const Real   v = outflow[i] > available ? t.volume * available / outflow[i] : t.volume;
		if (v <= 0) continue;
		const State& giver = *Body::byId(t.from, scene)->state;
		const Real   dm    = giver.mass * v / sphereVolume(radius[i]);
		gain[t.from] -= v;
		gain[t.to] += v;
		massOut[t.from] += dm;
		massIn[t.to] += dm;
		momentumIn[t.to] += dm * giver.vel;
		self.drainedVolume += v;
	}
	drainTo(scene, gain, massIn, momentumIn, massOut);
}

void HcssIncompressibility::drainTo(
        Scene* scene, const std::vector<Real>& gain, const std::vector<Real>& massIn, const std::vector<Vector3r>& momentumIn, const std::vector<Real>& massOut) const
{
	const size_t      n = radius.size();
	std::vector<bool> changed(n, false);
	Real              verlet = 0;
	for (const auto& e : scene->engines)
		if (const auto* collider = dynamic_cast<const InsertionSortCollider*>(e.get())) verlet = math::max(collider->verletDist, Real(0));
	for (size_t i = 0; i < n; i++) {
		if (gain[i] == 0 && massIn[i] == 0 && massOut[i] == 0) continue;
		const auto& b      = Body::byId(i, scene);
		auto&       sphere = *static_cast<Sphere*>(b->shape.get());
		auto&       mat    = *static_cast<HcssMat*>(b->material.get());
		State&      st     = *b->state;
		if (b->bound && b->bound->lastUpdateIter != boundIter[i]) { // its bound was made this step, at this radius
			boundIter[i]     = b->bound->lastUpdateIter;
			radiusAtBound[i] = sphere.radius;
		}
		const Real r   = math::cbrt(math::max(sphere.radius * sphere.radius * sphere.radius + 3 * gain[i] / (4 * Mathr::PI), Real(0)));
		const Real m   = st.mass + massIn[i] - massOut[i];
		const Vector3r mixed = ((st.mass - massOut[i]) * st.vel + momentumIn[i]) / m;
		for (int axis = 0; axis < 3; axis++) // an imposed velocity stays imposed
			if (!(st.blockedDOFs & (State::DOF_X << axis))) st.vel[axis] = mixed[axis];
		st.mass        = m;
		st.inertia     = Vector3r::Constant(0.4 * m * r * r);
		sphere.radius  = r;
		mat.shellThickness = r - coreRadii[i];
		changed[i]     = true;
		// the bound holds the sphere while growth plus displacement stay within its margin: YADE's collider watches
		// the displacement only, so the growth asks it to run
		const Real moved = b->bound ? (st.pos - b->bound->refPos).norm() : Real(0);
		if (verlet > 0 && r > radiusAtBound[i] && (!b->bound || r - radiusAtBound[i] + moved >= Real(0.9) * b->bound->sweepLength))
			scene->doSort = true;
	}
	for (const auto& I : *scene->interactions) { // the contacts' shell thickness follows the radii
		if (!I->isReal()) continue;
		const Body::id_t id1 = I->getId1(), id2 = I->getId2();
		const bool       c1 = id1 >= 0 && size_t(id1) < n && changed[id1], c2 = id2 >= 0 && size_t(id2) < n && changed[id2];
		if (!c1 && !c2) continue;
		auto* phys = dynamic_cast<HcssPhys*>(I->phys.get());
		if (!phys) continue;
		auto shell = [&](Body::id_t id) {
			const auto* m = dynamic_cast<const HcssMat*>(Body::byId(id, scene)->material.get());
			return m ? m->shellThickness : Real(0);
		};
		phys->shellsThickness = shell(id1) + shell(id2); // a wall's material is no HcssMat: 0
		phys->coreOverlap     = 0.5 * phys->shellsThickness;
		phys->shellLoadingKn  = phys->maxCompForce / phys->coreOverlap;
	}
	for (size_t i = 0; i < n; i++)
		if (changed[i]) prepareBody(scene, i);
}

} // namespace yade
