#include "StateArrays.hpp"
#include <core/Omega.hpp>
#include <core/Scene.hpp>
#include <core/State.hpp>

namespace yade {

YADE_PLUGIN((StateArrays));
CREATE_LOGGER(StateArrays);

Real StateArrays::kineticOnStep()
{
	Scene* scene = Omega::instance().getScene().get();
	scene->forces.sync();
	const Real dt    = scene->dt;
	Real       total = 0;
	for (const auto& b : *scene->bodies) {
		if (!b || !b->isDynamic() || b->isClumpMember()) continue;
		const State&    s = *b->state;
		const Vector3r& f = scene->forces.getForce(b->id);
		const Vector3r& t = scene->forces.getTorque(b->id);
		for (int i = 0; i < 3; ++i) {
			const Real v      = s.vel[i];
			const Real freeT  = (s.blockedDOFs & State::axisDOF(i, false)) ? 0 : 1;
			total            += 0.5 * s.mass * v * (v - freeT * f[i] * dt / s.mass);
			const Real w      = s.angVel[i];
			const Real freeR  = (s.blockedDOFs & State::axisDOF(i, true)) ? 0 : 1;
			if (s.inertia[i] > 0) total += 0.5 * s.inertia[i] * w * (w - freeR * t[i] * dt / s.inertia[i]);
		}
	}
	return total;
}

namespace {
	const Body& bodyOrThrow(const Scene& scene, const std::vector<int>& ids, size_t k, const char* caller)
	{
		const int id = ids[k];
		if (id < 0 || id >= (int)scene.bodies->size() || !(*scene.bodies)[id])
			throw std::invalid_argument(std::string("StateArrays.") + caller + ": ids[" + std::to_string(k) + "]=" + std::to_string(id) + " is not a body");
		return *(*scene.bodies)[id];
	}
}

Real StateArrays::translationalKinetic(const std::vector<int>& ids)
{
	const Scene& scene = *Omega::instance().getScene();
	Real         total = 0;
	for (size_t k = 0; k < ids.size(); ++k) {
		const State& s = *bodyOrThrow(scene, ids, k, "translationalKinetic").state;
		total += 0.5 * s.mass * s.vel.squaredNorm();
	}
	return total;
}

boost::python::object StateArrays::positions(const std::vector<int>& ids)
{
	Scene*              scene = Omega::instance().getScene().get();
	std::vector<double> xyz(3 * ids.size());
	for (size_t k = 0; k < ids.size(); ++k) {
		const Vector3r& p = bodyOrThrow(*scene, ids, k, "positions").state->pos;
		for (int i = 0; i < 3; ++i)
			xyz[3 * k + i] = static_cast<double>(p[i]);
	}
	PyObject* bytes = PyBytes_FromStringAndSize(reinterpret_cast<const char*>(xyz.data()), xyz.size() * sizeof(double));
	if (!bytes) boost::python::throw_error_already_set();
	return boost::python::object(boost::python::handle<>(bytes));
}

} // namespace yade
