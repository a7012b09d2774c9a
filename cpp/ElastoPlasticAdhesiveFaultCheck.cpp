/*************************************************************************
*  yade_ext — elasto-plastic adhesive contact law: fault check engine  *
*  (the family is declared in ElastoPlasticAdhesive.hpp)                *
*************************************************************************/
#include "ElastoPlasticAdhesive.hpp"
#include <core/InteractionLoop.hpp>
#include <core/Omega.hpp>
#include <core/Scene.hpp>
#include <atomic>
#include <mutex>

namespace yade {

CREATE_LOGGER(ElastoPlasticAdhesiveFaultCheck);

// One pending fault for the whole process: the first one reported is the one raised.
namespace {
	std::mutex        faultMutex;
	std::string       faultMessage;
	std::string       raisedMessage; // last fault thrown by the engine, for runner.run_steps
	std::atomic<bool> faultPending { false };
} // namespace

void ElastoPlasticAdhesiveFaultCheck::report(const std::string& message)
{
	const std::lock_guard<std::mutex> lock(faultMutex);
	if (!faultPending) {
		faultMessage = message;
		faultPending = true;
	}
	// Stop even if the FaultCheck engine is missing from O.engines: no silent garbage.
	Scene* scene = Omega::instance().getScene().get();
	if (scene) scene->stopAtIter = scene->iter + 1;
	LOG_ERROR(message);
}

bool ElastoPlasticAdhesiveFaultCheck::pending() { return faultPending; }

std::string ElastoPlasticAdhesiveFaultCheck::take()
{
	const std::lock_guard<std::mutex> lock(faultMutex);
	faultPending = false;
	std::string m;
	m.swap(faultMessage);
	return m;
}

std::string ElastoPlasticAdhesiveFaultCheck::takeRaised()
{
	const std::lock_guard<std::mutex> lock(faultMutex);
	std::string                       m;
	m.swap(raisedMessage);
	return m;
}

void ElastoPlasticAdhesiveFaultCheck::action()
{
	if (faultPending) {
		std::string m = take();
		{
			const std::lock_guard<std::mutex> lock(faultMutex);
			raisedMessage = m;
		}
		throw std::runtime_error(m);
	}
	// A serial point after the interaction loop: purge the histories of erased bodies now and then.
	for (const auto& e : scene->engines) {
		const auto* loop = dynamic_cast<const InteractionLoop*>(e.get());
		if (!loop) continue;
		for (const auto& f : loop->lawDispatcher->functors) {
			auto* law = dynamic_cast<Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive*>(f.get());
			if (law && law->historyPurgeInterval > 0 && scene->iter % law->historyPurgeInterval == 0) law->purgeHistory();
		}
	}
}

} // namespace yade
