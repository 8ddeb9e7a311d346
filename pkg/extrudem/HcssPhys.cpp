// extrudem — HcssPhys (its envelopes are inline in the header).
#include <pkg/extrudem/HcssPhys.hpp>

namespace yade {

YADE_PLUGIN((HcssPhys));

std::string HcssPhys::stageName() const
{
	static const char* names[] = { "untouched", "shellLoading", "coreLoading", "elastic", "tensionYield", "hardening", "softening" };
	return (stage >= 0 && stage <= softening) ? names[stage] : "invalid";
}

} // namespace yade
