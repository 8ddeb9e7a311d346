// extrudem — HcssPhys: the envelopes of the normal law (Sun et al., Fig. 4a).
#include <pkg/extrudem/HcssPhys.hpp>

namespace yade {

YADE_PLUGIN((HcssPhys));

Real HcssPhys::compressionEnvelope(Real overlap) const
{
	if (overlap <= 0) return 0;                                    // shells apart: no compression
	if (overlap <= coreOverlap) return shellLoadingKn * overlap;   // paste squeezed
	return maxCompForce + coreKn * (overlap - coreOverlap);        // cores carry the rest
}

Real HcssPhys::tensionEnvelope(Real gap) const
{
	if (wallContact || gap >= ruptureDistance) return 0;
	if (gap <= 0) return tensileYieldForce;                        // yield while shells still overlap
	if (gap < hardeningDistance) return tensileYieldForce + (maxTensileForce - tensileYieldForce) * gap / hardeningDistance;
	// softening from the peak at D1 to zero at Df (D1 >= Df: no softening branch, rupture at Df)
	return maxTensileForce * (ruptureDistance - gap) / (ruptureDistance - hardeningDistance);
}

std::string HcssPhys::stageName() const
{
	static const char* names[] = { "untouched", "shellLoading", "coreLoading", "elastic", "tensionYield", "hardening", "softening" };
	return (stage >= 0 && stage <= softening) ? names[stage] : "invalid";
}

} // namespace yade
