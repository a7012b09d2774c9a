/*************************************************************************
*  yade_ext — ThreadBudget: fewer OpenMP threads for small scenes       *
*************************************************************************/
#pragma once

#include <core/GlobalEngine.hpp>

namespace yade {

/*! YADE's engines open several OpenMP parallel regions per step; below a few hundred bodies the
    cost of starting and joining the threads at each region exceeds the work shared (a 100-particle
    2D run was 30 % slower with 2 threads than with 1). This engine, first in O.engines, lowers the
    number of threads of the simulation thread to what the scene can use, at every step:
    min(threads requested, max(1, bodies / minBodiesPerThread)). It only lowers it (per-thread
    buffers sized for the requested threads stay valid). */
class ThreadBudget : public GlobalEngine {
public:
	void   action() override;
	size_t countedBodies = 0;
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS(ThreadBudget,GlobalEngine,"Use at most max(1, bodies / minBodiesPerThread) of the requested OpenMP threads (applied at every step in the thread that runs the engines; never more than requested). Put it first in O.engines. Set minBodiesPerThread = 0 to keep every requested thread.",
		((int,minBodiesPerThread,450,,"Bodies per thread below which a thread does not pay (idle machine, YADE with the two false-sharing patches and MAX_LOG_LEVEL=4: the 104-body 2D random case 3.4x slower with 2 threads, the 996-body 2D hex 1.10-1.54x faster (median 1.30), a 1200-particle 3D die 1.10-1.21x, 3000 particles at compaction density 1.4-2.4x (median 2.15) with InteractionOrder). 0 = no limit."))
		((int,threadsRequested,0,(Attr::readonly | Attr::noSave),"Threads available when the engine first ran (the -j / OMP_NUM_THREADS value)."))
		((int,threadsUsed,0,(Attr::readonly | Attr::noSave),"Threads the simulation thread uses since the first step."))
	);
	// clang-format on
	DECLARE_LOGGER;
};
REGISTER_SERIALIZABLE(ThreadBudget);

} // namespace yade
