#include "StateArrays.hpp"
#include <core/Omega.hpp>
#include <core/Scene.hpp>
#include <core/State.hpp>
#include <pkg/dem/ScGeom.hpp>
#include <limits>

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

boost::python::tuple StateArrays::contactStats(const std::vector<int>& ids, const std::vector<Real>& radii)
{
	const Scene& scene = *Omega::instance().getScene();
	if (radii.size() != ids.size())
		throw std::invalid_argument("StateArrays.contactStats: radii has " + std::to_string(radii.size()) + " entries, ids " + std::to_string(ids.size()));
	// radius by body id; infinite for bodies not listed (walls, facets, punches)
	std::vector<Real> radius(scene.bodies->size(), std::numeric_limits<Real>::infinity());
	std::vector<char> listed(scene.bodies->size(), 0);
	for (size_t k = 0; k < ids.size(); ++k) {
		const int id = bodyOrThrow(scene, ids, k, "contactStats").id;
		if (!(radii[k] > 0)) throw std::invalid_argument("StateArrays.contactStats: radii[" + std::to_string(k) + "]=" + std::to_string(double(radii[k])) + " must be > 0");
		radius[id] = radii[k];
		listed[id] = 1;
	}
	Real maxOverRadius = 0;
	long particleContacts = 0;
	for (const auto& I : *scene.interactions) {
		if (!I->isReal()) continue;
		const auto* geom = dynamic_cast<const ScGeom*>(I->geom.get());
		if (!geom) continue;
		const Body::id_t id1 = I->getId1(), id2 = I->getId2();
		const Real       d   = geom->penetrationDepth;
		const Real       r   = std::min(radius[id1], radius[id2]);
		if (d / r > maxOverRadius) maxOverRadius = d / r;
		if (listed[id1] && listed[id2] && d > 0) ++particleContacts;
	}
	return boost::python::make_tuple(maxOverRadius, particleContacts);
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
