#include "StepRunner.hpp"
#include <core/Omega.hpp>
#include <core/Scene.hpp>

namespace yade {

YADE_PLUGIN((StepRunner));
CREATE_LOGGER(StepRunner);

long StepRunner::run(long n)
{
	if (n < 0) throw std::invalid_argument("StepRunner.run: n=" + std::to_string(n) + " must be >= 0");
	if (Omega::instance().isRunning())
		throw std::runtime_error("StepRunner.run: the simulation thread is running (O.run() without waiting); O.pause() first");
	Scene* scene = Omega::instance().getScene().get();
	if (!scene) throw std::logic_error("StepRunner.run: no scene");
	// as SimulationFlow::singleAction: whole steps
	scene->subStepping = false;
	for (long i = 0; i < n; ++i) {
		scene->moveToNextTimeStep();
		// Ctrl-C: Python's handler only sets a flag; raise it here (cheap: a flag test)
		if ((i & 63) == 63 && PyErr_CheckSignals() != 0) boost::python::throw_error_already_set();
	}
	if (PyErr_CheckSignals() != 0) boost::python::throw_error_already_set();
	return n;
}

} // namespace yade
