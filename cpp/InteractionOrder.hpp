/*************************************************************************
*  yade_ext — InteractionOrder: the interaction container in space order *
*************************************************************************/
#pragma once

#include <core/GlobalEngine.hpp>

namespace yade {

/*! YADE's InteractionLoop walks the interaction container in the order the collider appended the
    pairs; after some compaction that order is unrelated to where the bodies are, and with two
    OpenMP threads each thread's share of the loop (schedule(guided): consecutive blocks) touches
    bodies all over the packing. Reordered along a Morton (Z-order) curve of the pairs' positions,
    consecutive pairs share bodies and each thread's blocks are regions of the packing: at
    compaction density (3000 particles, 18 800 pairs) 2 threads ran a step 1.4-2.4x (median 2.15, five
    runs) faster than 1 with this order, 1.0-1.2x without it (benchmarks/bench_die3d.py denseOnly=True).

    The physics is unchanged, but the order in which each body's forces are summed is not, hence
    the last bits of every result. By default it therefore reorders only where the order already
    differs from a one-thread run's (more than one thread runs the step) and only scenes of at
    least minBodies bodies (below, the container fits in a core's cache and nothing is gained):
    one-thread runs, the tests and the stored references are bit for bit what they were. */
class InteractionOrder : public GlobalEngine {
public:
	void action() override;
	//! Reorder now (from Python between steps, or from action()).
	void sortNow();
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS_CTOR_PY(InteractionOrder,GlobalEngine,"Reorder the interaction container along a Morton (Z-order) curve of the pairs' positions every ``iterPeriod`` steps, so that InteractionLoop visits pairs of nearby bodies one after another and each OpenMP thread a region of the packing. Put it after the collider. The physics is unchanged; the order in which each body's forces are summed changes (rounding), so by default only multi-threaded steps of scenes with at least ``minBodies`` bodies are reordered.",
		((int,iterPeriod,1000,,"Steps between reorderings; 0 = never (sortNow() still works)."))
		((int,minBodies,1000,,"Scenes with fewer bodies are not reordered (their interactions fit in a core's cache)."))
		((bool,onlyWithThreads,true,,"Reorder only when more than one OpenMP thread runs the step (a one-thread run keeps the collider's order, bit for bit)."))
		((Real,cellSize,0,,"Edge of the Morton grid's cells [m]; 0 = the smallest sphere diameter."))
		((long,lastSortIter,-1,(Attr::readonly | Attr::noSave),"Iteration of the last reordering (-1: none yet)."))
		((long,sorts,0,(Attr::readonly | Attr::noSave),"Reorderings done."))
		, /*ctor*/
		, .def("sortNow",&InteractionOrder::sortNow,"Reorder the interaction container now (whatever minBodies and the threads).")
	);
	// clang-format on
	DECLARE_LOGGER;
};
REGISTER_SERIALIZABLE(InteractionOrder);

} // namespace yade
