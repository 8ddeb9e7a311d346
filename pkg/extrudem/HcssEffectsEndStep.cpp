// extrudem — the engine that gives the law's effects their end-of-step hook (one file: class, registration, code).
#include <core/GlobalEngine.hpp>
#include <core/Scene.hpp>
#include <core/InteractionLoop.hpp>
#include <pkg/extrudem/HcssLaw.hpp>

namespace yade {

class HcssEffectsEndStep : public GlobalEngine {
public:
	void action() override;
	// clang-format off
	YADE_CLASS_BASE_DOC(HcssEffectsEndStep, GlobalEngine,
		"Calls :yref:`HcssEffect`'s ``endStep`` for every enabled effect of every "
		":yref:`Law2_ScGeom_HcssPhys_HardCoreSoftShell` in the scene's interaction loops. Put it after the "
		":yref:`InteractionLoop` and before the :yref:`NewtonIntegrator` (``extrudem.hcss.engines`` does): an effect "
		"that changes bodies (their radius, mass, material) must not do it while the interaction loop's threads read "
		"them. Without such an effect it costs a look through the engine list per step."
	);
	// clang-format on
};
REGISTER_SERIALIZABLE(HcssEffectsEndStep);
YADE_PLUGIN((HcssEffectsEndStep));

void HcssEffectsEndStep::action()
{
	for (const auto& engine : scene->engines) {
		const auto* loop = dynamic_cast<const InteractionLoop*>(engine.get());
		if (!loop) continue;
		for (const auto& functor : loop->lawDispatcher->functors) {
			const auto* law = dynamic_cast<const Law2_ScGeom_HcssPhys_HardCoreSoftShell*>(functor.get());
			if (!law) continue;
			for (const auto& effect : law->effects)
				if (effect->enabled) effect->endStep(scene);
		}
	}
}

} // namespace yade
