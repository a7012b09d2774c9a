/*************************************************************************
*  yade_ext — StepRunner: run n steps in the calling thread             *
*************************************************************************/
#pragma once

#include <lib/serialization/Serializable.hpp>

namespace yade {

/*! ``O.run(n, True)`` starts YADE's simulation thread and then polls it every 40 ms
    (pyOmega::wait() sleeps with nanosleep(40 ms) until the run ends), so each call costs up to 40 ms
    of wall clock beyond its steps: a scenario that samples its state every ~100 steps spent most of
    its time asleep (a 60-particle 3D impact: 132 s of wall clock for 28 s of CPU). StepRunner.run(n)
    does what SimulationFlow::singleAction does, n times, in the calling thread: no thread start,
    no polling, and an exception of a step (a fault of the contact law) reaches the caller. It holds
    the GIL like O.step() (a PyRunner in O.engines takes it again, which is allowed) and looks for
    Ctrl-C between steps. */
class StepRunner : public Serializable {
public:
	//! Run n steps of the current scene (n >= 0); returns the number of steps run.
	static long run(long n);
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS_CTOR_PY(StepRunner,Serializable,"Run steps of O.scene in the calling thread (``StepRunner.run(n)``): the same steps as ``O.run(n, True)`` without its 40 ms polling of the simulation thread, and the step's exception raised to the caller. Refused while the simulation thread runs (``O.run()`` without waiting).",
		/*attrs*/,
		/*ctor*/,
		.def("run",&StepRunner::run,(boost::python::arg("n")),"Run n steps now, in this thread; returns n. Raises what a step raises; KeyboardInterrupt between steps on Ctrl-C.").staticmethod("run")
	);
	// clang-format on
	DECLARE_LOGGER;
};
REGISTER_SERIALIZABLE(StepRunner);

} // namespace yade
