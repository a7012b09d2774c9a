#include "ThreadBudget.hpp"
#include <core/Scene.hpp>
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
#else
	threadsRequested = threadsUsed = 1;
#endif
}

} // namespace yade
