/*************************************************************************
*  yade_ext — ThreadBudget: fewer OpenMP threads for small scenes       *
*************************************************************************/
#pragma once

#include <core/GlobalEngine.hpp>
#include <vector>

namespace yade {

/*! YADE's engines open several OpenMP parallel regions per step; below a few hundred bodies the
    cost of starting and joining the threads at each region exceeds the work shared (a 100-particle
    2D run was 30 % slower with 2 threads than with 1). This engine, first in O.engines, lowers the
    number of threads of the simulation thread to what the scene can use, at every step:
    min(threads requested, max(1, bodies / minBodiesPerThread)). It only lowers it (per-thread
    buffers sized for the requested threads stay valid).

    It also gives each InteractionLoop of the scene at most max(1, interactions / minInteractionsPerThread)
    threads (its ``ompThreads``): with SphereContactLoop the generic loop keeps only the few contacts
    the own loop does not take, and its parallel region over them cost 54-74 us of a 1300-2800 us dense
    step with 2 threads (waking the sleeping thread and joining it, for no work), against 2-6 us with
    one. An InteractionLoop whose ompThreads the user set (> 0, and not the value this engine wrote)
    is left alone. */
class ThreadBudget : public GlobalEngine {
public:
	void   action() override;
	size_t countedBodies = 0;
	//! the InteractionLoops whose ompThreads this engine wrote at the last step (the value: interactionLoopThreads)
	std::vector<const Engine*> managedLoops;
	void                       budgetInteractionLoops();
	//! an InteractionLoop's ompThreads for a budget of ``threads`` (0: every thread, YADE's default -1)
	static int ompThreadsFor(int threads) { return threads > 0 ? threads : -1; }
	//! O.save: the InteractionLoops whose ompThreads this engine set are written with YADE's default (-1),
	//! so that a loaded scene does not take the value for the user's and keep it when its contacts grow
	//! (this engine is saved first, being first in O.engines; its next step sets the value again)
	void preSave(ThreadBudget&);
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS(ThreadBudget,GlobalEngine,"Use at most max(1, bodies / minBodiesPerThread) of the requested OpenMP threads (applied at every step in the thread that runs the engines; never more than requested). Put it first in O.engines. Set minBodiesPerThread = 0 to keep every requested thread.",
		((int,minBodiesPerThread,450,,"Bodies per thread below which a thread does not pay (idle machine, YADE with the two false-sharing patches and MAX_LOG_LEVEL=4: the 104-body 2D random case 3.4x slower with 2 threads, the 996-body 2D hex 1.10-1.54x faster (median 1.30), a 1200-particle 3D die 1.10-1.21x, 3000 particles at compaction density 1.4-2.4x (median 2.15) with InteractionOrder). 0 = no limit."))
		((int,minInteractionsPerThread,256,Attr::noSave,"Interactions per thread below which an InteractionLoop's parallel region does not pay: each InteractionLoop of the scene whose ompThreads the user did not set gets min(threads used, max(1, interactions / minInteractionsPerThread)) threads (YADE's default -1 when that is all of them). Its region costs 50-75 us per step with 2 threads under bin/yade's passive waits (docs/performance.rst); 256 keeps 2 threads from 512 interactions. 0 = no limit. Not saved (O.save files written before it existed load unchanged): set it again after O.load."))
		((int,interactionLoopThreads,0,(Attr::readonly | Attr::noSave),"Threads given to the InteractionLoops at the last step (0: not limited: every thread used)."))
		((int,threadsRequested,0,(Attr::readonly | Attr::noSave),"Threads available when the engine first ran (the -j / OMP_NUM_THREADS value)."))
		((int,threadsUsed,0,(Attr::readonly | Attr::noSave),"Threads the simulation thread uses since the first step."))
	);
	// clang-format on
	DECLARE_LOGGER;
};
REGISTER_SERIALIZABLE(ThreadBudget);

} // namespace yade
