#include "ThreadBudget.hpp"
#include <core/InteractionContainer.hpp>
#include <core/InteractionLoop.hpp>
#include <core/Scene.hpp>
#include <algorithm>
#include <stdexcept>
#include <string>
#ifdef YADE_OPENMP
#include <omp.h>
#endif

namespace yade {

YADE_PLUGIN((ThreadBudget));
CREATE_LOGGER(ThreadBudget);

void ThreadBudget::action()
{
#ifdef YADE_OPENMP
	// Every O.run starts a new simulation thread, with the requested number of threads again: the
	// limit is applied (cheaply) at every step, in the thread that runs the engines.
	if (threadsUsed == 0 || countedBodies != scene->bodies->size()) {
		if (threadsRequested == 0) threadsRequested = omp_get_max_threads();
		int n = threadsRequested;
		if (minBodiesPerThread > 0) {
			long bodies = 0;
			for (const auto& b : *scene->bodies)
				if (b) ++bodies;
			n = static_cast<int>(std::max(1L, std::min<long>(threadsRequested, bodies / minBodiesPerThread)));
		}
		if (n < threadsRequested && n != threadsUsed)
			LOG_INFO("ThreadBudget: " << n << " of " << threadsRequested << " threads for this scene (minBodiesPerThread=" << minBodiesPerThread << ")");
		threadsUsed   = n;
		countedBodies = scene->bodies->size();
	}
	if (omp_get_max_threads() > threadsUsed) omp_set_num_threads(threadsUsed);
	budgetInteractionLoops();
#else
	threadsRequested = threadsUsed = 1;
#endif
}

void ThreadBudget::budgetInteractionLoops()
{
	if (minInteractionsPerThread < 0)
		throw std::invalid_argument("ThreadBudget.minInteractionsPerThread=" + std::to_string(minInteractionsPerThread) + " must be >= 0 (0: no limit)");
	int threads = 0; // 0: every thread used (YADE's default ompThreads = -1)
	if (minInteractionsPerThread > 0 && threadsUsed > 1) {
		const long interactions = long(scene->interactions->size()); // what its loop walks: real and potential
		const long fit          = std::max(1L, interactions / minInteractionsPerThread);
		if (fit < threadsUsed) threads = int(fit);
	}
	interactionLoopThreads = threads;
	for (const auto& e : scene->engines) {
		auto* loop = dynamic_cast<InteractionLoop*>(e.get());
		if (!loop) continue;
		auto written = std::find_if(loopThreadsWritten.begin(), loopThreadsWritten.end(), [&](const auto& w) { return w.first == loop; });
		const bool ours = loop->ompThreads <= 0 || (written != loopThreadsWritten.end() && loop->ompThreads == written->second);
		if (!ours) continue; // the user's choice
		const int value = threads > 0 ? threads : -1;
		if (loop->ompThreads != value) loop->ompThreads = value;
		if (written == loopThreadsWritten.end()) loopThreadsWritten.emplace_back(loop, value);
		else written->second = value;
	}
}

void ThreadBudget::preSave(ThreadBudget&)
{
	if (!scene) return;
	for (const auto& e : scene->engines) {
		auto* loop = dynamic_cast<InteractionLoop*>(e.get());
		if (!loop) continue;
		for (auto& w : loopThreadsWritten)
			if (w.first == loop && loop->ompThreads == w.second) loop->ompThreads = w.second = -1;
	}
}

} // namespace yade
