#include "StateArrays.hpp"
#include "SphereContactLoop.hpp"
#include <core/Omega.hpp>
#include <core/Scene.hpp>
#include <core/State.hpp>
#include <core/Cell.hpp>
#include <lib/high-precision/Constants.hpp>
#include <pkg/common/NormShearPhys.hpp>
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
		// an aspherical body rotating freely (a clump): NewtonIntegrator advances its world angular
		// momentum, L(n+1/2) = L(n-1/2) + T dt; the frame-free pairing 1/2 w(n+1/2).(L(n+1/2) - T dt) is
		// the rotational twin of the translational one (the principal moments with world components of w
		// are not, for a rotated body)
		const bool freeAspherical = b->isAspherical() && !(s.blockedDOFs & State::DOF_RXRYRZ);
		for (int i = 0; i < 3; ++i) {
			const Real v      = s.vel[i];
			const Real freeT  = (s.blockedDOFs & State::axisDOF(i, false)) ? 0 : 1;
			total            += 0.5 * s.mass * v * (v - freeT * f[i] * dt / s.mass);
			if (freeAspherical) continue;
			const Real w      = s.angVel[i];
			const Real freeR  = (s.blockedDOFs & State::axisDOF(i, true)) ? 0 : 1;
			if (s.inertia[i] > 0) total += 0.5 * s.inertia[i] * w * (w - freeR * t[i] * dt / s.inertia[i]);
		}
		if (freeAspherical) total += 0.5 * s.angVel.dot(s.angMom - t * dt);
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

Real StateArrays::rotationalKinetic(const std::vector<int>& ids)
{
	const Scene& scene = *Omega::instance().getScene();
	Real         total = 0;
	for (size_t k = 0; k < ids.size(); ++k) {
		const State&   s     = *bodyOrThrow(scene, ids, k, "rotationalKinetic").state;
		const Vector3r local = s.ori.conjugate() * s.angVel; // inertia is diagonal in the principal frame
		total += 0.5 * (s.inertia[0] * local[0] * local[0] + s.inertia[1] * local[1] * local[1] + s.inertia[2] * local[2] * local[2]);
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
	const auto* mirrorsOf = SphereContactLoop::of(scene); // its contacts mirrored in the container are read from it below
	for (const auto& I : *scene.interactions) {
		if (!I->isReal() || (mirrorsOf && mirrorsOf->holds(I->getId1(), I->getId2()))) continue;
		const auto* geom = dynamic_cast<const ScGeom*>(I->geom.get());
		if (!geom) continue;
		const Body::id_t id1 = I->getId1(), id2 = I->getId2();
		const Real       d   = geom->penetrationDepth;
		const Real       r   = std::min(radius[id1], radius[id2]);
		if (d / r > maxOverRadius) maxOverRadius = d / r;
		if (listed[id1] && listed[id2] && d > 0) ++particleContacts;
	}
	if (const auto* loop = SphereContactLoop::of(scene)) { // the particle-particle contacts it holds
		const auto& pairs   = loop->pairs();
		const auto& records = loop->records();
		for (size_t k = 0; k < pairs.size(); ++k) {
			if (!pairs[k].active) continue;
			const Body::id_t id1 = pairs[k].id1, id2 = pairs[k].id2;
			const Real       d   = records[k].prevOverlap; // the overlap of the last step (variables(k).overlap)
			const Real       r   = std::min(radius[id1], radius[id2]);
			if (d / r > maxOverRadius) maxOverRadius = d / r;
			if (listed[id1] && listed[id2] && d > 0) ++particleContacts;
		}
	}
	return boost::python::make_tuple(maxOverRadius, particleContacts);
}

boost::python::object StateArrays::stressTraces(const std::vector<int>& ids)
{
	const Scene&      scene = *Omega::instance().getScene();
	std::vector<long>     slot(scene.bodies->size(), -1); // position in ids by body id
	std::vector<Vector3r> position(ids.size());           // gathered once: the loop below is memory-bound
	for (size_t k = 0; k < ids.size(); ++k) {
		const Body& b       = bodyOrThrow(scene, ids, k, "stressTraces");
		slot[b.id]          = long(k);
		position[k]         = b.state->pos;
	}
	// the diagonal of Shop::getStressLWForEachBody's sums, term by term as it computes them:
	// sigma -= (3 / (4 pi r1^3)) f (x_c - x_1)^T on body 1, += ... (x_c - x_2)^T on body 2
	std::vector<Vector3r> diagonal(ids.size(), Vector3r::Zero());
	const auto*           mirrorsOf = SphereContactLoop::of(scene); // its contacts mirrored in the container are read from it below
	for (const auto& I : *scene.interactions) {
		if (!I->isReal() || (mirrorsOf && mirrorsOf->holds(I->getId1(), I->getId2()))) continue;
		const auto* geom = dynamic_cast<const GenericSpheresContact*>(I->geom.get());
		const auto* phys = dynamic_cast<const NormShearPhys*>(I->phys.get());
		if (!geom || !phys) continue;
		const Vector3r f  = phys->normalForce + phys->shearForce;
		const long     k1 = slot[I->getId1()], k2 = slot[I->getId2()];
		if (k1 >= 0) {
			const Vector3r af = (3.0 / (4.0 * Mathr::PI * pow(geom->refR1, 3))) * f;
			const Vector3r l  = geom->contactPoint - position[k1];
			for (int i = 0; i < 3; ++i)
				diagonal[k1][i] -= af[i] * l[i];
		}
		if (k2 >= 0) {
			const Vector3r af  = (3.0 / (4.0 * Mathr::PI * pow(geom->refR2, 3))) * f;
			Vector3r       pos = position[k2];
			if (scene.isPeriodic) pos += scene.cell->hSize * I->cellDist.cast<Real>();
			const Vector3r l = geom->contactPoint - pos;
			for (int i = 0; i < 3; ++i)
				diagonal[k2][i] += af[i] * l[i];
		}
	}
	if (const auto* loop = SphereContactLoop::of(scene)) { // the particle-particle contacts it holds, likewise
		const auto& pairs   = loop->pairs();
		const auto& records = loop->records();
		for (size_t c = 0; c < pairs.size(); ++c) {
			if (!pairs[c].active) continue;
			const auto&    r  = records[c];
			const Vector3r f  = loop->normalForceOf(c, loop->variables(c)) + r.shearForce;
			const long     k1 = slot[pairs[c].id1], k2 = slot[pairs[c].id2];
			if (k1 >= 0) {
				const Vector3r af = (3.0 / (4.0 * Mathr::PI * pow(loop->particleRadius(pairs[c].a), 3))) * f;
				const Vector3r l  = r.contactPoint - position[k1];
				for (int i = 0; i < 3; ++i)
					diagonal[k1][i] -= af[i] * l[i];
			}
			if (k2 >= 0) {
				const Vector3r af = (3.0 / (4.0 * Mathr::PI * pow(loop->particleRadius(pairs[c].b), 3))) * f;
				const Vector3r l  = r.contactPoint - position[k2];
				for (int i = 0; i < 3; ++i)
					diagonal[k2][i] += af[i] * l[i];
			}
		}
	}
	std::vector<double> trace(ids.size());
	for (size_t k = 0; k < ids.size(); ++k)
		trace[k] = static_cast<double>(diagonal[k][0] + diagonal[k][1] + diagonal[k][2]);
	PyObject* bytes = PyBytes_FromStringAndSize(reinterpret_cast<const char*>(trace.data()), trace.size() * sizeof(double));
	if (!bytes) boost::python::throw_error_already_set();
	return boost::python::object(boost::python::handle<>(bytes));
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
