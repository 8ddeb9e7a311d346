// extrudem — Ip2 functors of the hard-core/soft-shell law.
#include <pkg/extrudem/HcssIp2.hpp>
#include <core/Scene.hpp>
#include <lib/high-precision/Constants.hpp>
#include <pkg/dem/ScGeom.hpp>

namespace yade {

YADE_PLUGIN((Ip2_HcssMat_HcssMat_HcssPhys)(Ip2_FrictMat_HcssMat_HcssPhys));
CREATE_LOGGER(Ip2_HcssMat_HcssMat_HcssPhys);
CREATE_LOGGER(Ip2_FrictMat_HcssMat_HcssPhys);

namespace {
	Real series(Real a, Real b) { return a * b / (a + b); }
	Real harmonicMean(Real a, Real b) { return 2 * a * b / (a + b); }
	Real peakTension(const HcssMat& m) { return m.maxTensileForce < 0 ? m.maxCompForce : m.maxTensileForce; }
	Real mass(const Interaction& I, bool first, Scene* scene)
	{
		return Body::byId(first ? I.getId1() : I.getId2(), scene)->state->mass;
	}
	// Core radius; a sphere not larger than its shell is a set-up error (extrudem.hcss.check_scene
	// rejects it before a run): kept finite here, and reported by the caller.
	Real coreRadius(Real outer, Real shell, bool& bad)
	{
		if (outer > shell) return outer - shell;
		bad = true;
		return 0.01 * outer;
	}
}

void Ip2_HcssMat_HcssMat_HcssPhys::go(const shared_ptr<Material>& m1, const shared_ptr<Material>& m2, const shared_ptr<Interaction>& I)
{
	if (I->phys) return;
	const HcssMat& a    = *static_cast<HcssMat*>(m1.get());
	const HcssMat& b    = *static_cast<HcssMat*>(m2.get());
	const ScGeom&  geom = *YADE_CAST<ScGeom*>(I->geom.get());
	auto           p    = shared_ptr<HcssPhys>(new HcssPhys());

	p->kn                     = series(a.shellKn, b.shellKn);
	p->ks                     = series(a.shellKs, b.shellKs);
	p->coreKn                 = series(a.coreKn, b.coreKn);
	p->shellsThickness        = a.shellThickness + b.shellThickness;
	p->coreOverlap            = 0.5 * p->shellsThickness;
	p->maxCompForce           = 0.5 * (a.maxCompForce + b.maxCompForce);
	p->shellLoadingKn         = p->maxCompForce / p->coreOverlap;
	p->maxTensileForce        = 0.5 * (peakTension(a) + peakTension(b));
	p->tensileYieldForce      = 0.5 * (a.tensileYieldForce + b.tensileYieldForce);
	p->staticYieldStress      = 0.5 * (a.staticYieldStress + b.staticYieldStress);
	p->dynamicYieldStress     = 0.5 * (a.dynamicYieldStress + b.dynamicYieldStress);
	p->plasticViscosity       = 0.5 * (a.plasticViscosity + b.plasticViscosity);
	p->tangensOfFrictionAngle = math::tan(math::min(a.frictionAngle, b.frictionAngle));
	bool bad                  = false;
	p->coreRadius             = harmonicMean(coreRadius(geom.radius1, a.shellThickness, bad), coreRadius(geom.radius2, b.shellThickness, bad));
	if (bad) LOG_ERROR("bodies #" << I->getId1() << ", #" << I->getId2() << ": a sphere radius is not larger than its shellThickness");
	p->pasteArea              = Mathr::PI * p->coreRadius * p->coreRadius;

	// Eqs. (3)-(4), dimensionless in the particle radius (see the class doc).
	const Real r        = harmonicMean(geom.radius1, geom.radius2);
	const Real volume   = 0.5 * (a.liquidVolume + b.liquidVolume) / (r * r * r);
	const Real angle    = 0.5 * (a.contactAngle + b.contactAngle);
	const Real unit     = 0.5 * (a.eq3StressUnit + b.eq3StressUnit);
	p->hardeningDistance = 0.0375 * math::min(p->dynamicYieldStress / unit + 9, Real(18)) * volume * r;
	p->ruptureDistance   = (1 + 0.5 * angle) * math::cbrt(volume) * r;

	const Real m1m = mass(*I, true, scene), m2m = mass(*I, false, scene);
	const Real reducedMass = (m1m > 0 && m2m > 0) ? m1m * m2m / (m1m + m2m) : math::max(m1m, m2m);
	p->normalDamping       = (a.normalDampingRatio + b.normalDampingRatio) * math::sqrt(reducedMass * p->kn);
	I->phys                = p;
}

void Ip2_FrictMat_HcssMat_HcssPhys::go(const shared_ptr<Material>& wallMat, const shared_ptr<Material>& particleMat, const shared_ptr<Interaction>& I)
{
	if (I->phys) return;
	const HcssMat& m    = *static_cast<HcssMat*>(particleMat.get());
	const ScGeom&  geom = *YADE_CAST<ScGeom*>(I->geom.get());
	auto           p    = shared_ptr<HcssPhys>(new HcssPhys());
	(void)wallMat;

	p->wallContact       = true;
	p->wallIsFirst       = Body::byId(I->getId1(), scene)->material != particleMat;
	const Real outer     = p->wallIsFirst ? geom.radius2 : geom.radius1;

	p->kn                = series(m.shellKn, wallKn);
	p->ks                = series(m.shellKs, wallKs);
	p->coreKn            = series(m.coreKn, wallKn);
	p->shellsThickness   = m.shellThickness;
	p->coreOverlap       = 0.5 * m.shellThickness;
	p->maxCompForce      = m.maxCompForce;
	p->shellLoadingKn    = p->maxCompForce / p->coreOverlap;
	p->maxTensileForce   = p->tensileYieldForce = 0; // no bridge at a wall
	p->hardeningDistance = p->ruptureDistance = 0;
	p->staticYieldStress  = m.staticYieldStress;
	p->dynamicYieldStress = m.dynamicYieldStress;
	p->plasticViscosity   = m.plasticViscosity;
	p->wallFriction = p->tangensOfFrictionAngle = wallFriction;
	bool bad                                    = false;
	p->coreRadius                               = coreRadius(outer, m.shellThickness, bad);
	if (bad) LOG_ERROR("interaction #" << I->getId1() << "+#" << I->getId2() << ": the sphere radius is not larger than its shellThickness");
	p->pasteArea                                = Mathr::PI * p->coreRadius * p->coreRadius;
	p->normalDamping = 2 * wallDampingRatio * math::sqrt(mass(*I, !p->wallIsFirst, scene) * p->kn);
	I->phys          = p;
}

} // namespace yade
