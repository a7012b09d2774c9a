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
	const int written = ompThreadsFor(interactionLoopThreads); // what the last step wrote
	const int value   = ompThreadsFor(threads);
	interactionLoopThreads = threads;
	// this step's managed loops: the stale entries of replaced engines drop out
	std::vector<const Engine*> managed;
	for (const auto& e : scene->engines) {
		auto* loop = dynamic_cast<InteractionLoop*>(e.get());
		if (!loop) continue;
		const bool wroteIt = loop->ompThreads == written && std::find(managedLoops.begin(), managedLoops.end(), loop) != managedLoops.end();
		if (loop->ompThreads > 0 && !wroteIt) continue; // the user's choice
		loop->ompThreads = value;
		managed.push_back(loop);
	}
	managedLoops.swap(managed);
}

void ThreadBudget::preSave(ThreadBudget&)
{
	if (!scene) return;
	const int written = ompThreadsFor(interactionLoopThreads);
	for (const auto& e : scene->engines) {
		auto* loop = dynamic_cast<InteractionLoop*>(e.get());
		if (loop && loop->ompThreads == written && std::find(managedLoops.begin(), managedLoops.end(), loop) != managedLoops.end())
			loop->ompThreads = -1;
	}
}

} // namespace yade
