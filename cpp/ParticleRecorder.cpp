#include "ParticleRecorder.hpp"
#include "ElastoPlasticAdhesive.hpp"
#include "SphereContactLoop.hpp"
#include <core/Clump.hpp>
#include <core/InteractionLoop.hpp>
#include <core/Scene.hpp>
#include <pkg/common/Sphere.hpp>

namespace yade {

YADE_PLUGIN((ParticleRecorder));
static_assert(sizeof(Real) == sizeof(double), "ParticleRecorder exports float64");

void ParticleRecorder::buildColumns()
{
	column.assign(scene->bodies->size(), -1);
	for (size_t c = 0; c < ids.size(); ++c) {
		if (ids[c] < 0 || ids[c] >= static_cast<int>(column.size()) || !Body::byId(ids[c], scene))
			throw std::invalid_argument("ParticleRecorder: ids[" + std::to_string(c) + "]=" + std::to_string(ids[c]) + " is not a body");
		column[ids[c]] = static_cast<int>(c);
	}
}

namespace {
	bool isSphere(Scene* scene, int id)
	{
		const auto& b = Body::byId(id, scene);
		return b && dynamic_cast<const Sphere*>(b->shape.get());
	}
	// Deformation of a contact: its overlap while closed, its permanent deformation once open.
	// (of an ElastoPlasticAdhesivePhys or of SphereContactLoop's per-pair variables: the same members)
	template <class C> Real contactDeformation(const C& c, bool closed) { return closed ? math::max(c.overlap, Real(0)) : (c.yielded ? c.residualOverlap : Real(0)); }
}

void ParticleRecorder::action()
{
	if (column.size() != scene->bodies->size()) buildColumns();
	scene->forces.sync();
	const size_t n    = ids.size();
	const size_t base = data.size();
	data.resize(base + n * nValues, 0.0);
	times.push_back(scene->time);
	for (size_t c = 0; c < n; ++c) {
		const auto& b = Body::byId(ids[c], scene);
		if (!b) throw std::runtime_error("ParticleRecorder: recorded body " + std::to_string(ids[c]) + " was erased");
		const State& s = *b->state;
		Vector3r        f = scene->forces.getForce(ids[c]);
		if (b->isClump()) { // a clump's force is that of its members (NewtonIntegrator sums them itself)
			for (const auto& m : YADE_CAST<const Clump*>(b->shape.get())->members)
				f += scene->forces.getForce(m.first);
		}
		Real*           d = &data[base + c * nValues];
		for (int k = 0; k < 3; ++k) {
			d[k]     = s.pos[k];
			d[3 + k] = s.vel[k];
			d[6 + k] = f[k];
		}
	}
	auto addShare = [&](int id1, int id2, Real def) {
		if (def <= 0) return;
		const bool s1 = isSphere(scene, id1), s2 = isSphere(scene, id2);
		const Real share1 = s1 && s2 ? 0.5 : (s1 ? 1.0 : 0.0);
		const Real share2 = s1 && s2 ? 0.5 : (s2 ? 1.0 : 0.0);
		if (id1 < static_cast<int>(column.size()) && column[id1] >= 0) data[base + column[id1] * nValues + 9] += share1 * def;
		if (id2 < static_cast<int>(column.size()) && column[id2] >= 0) data[base + column[id2] * nValues + 9] += share2 * def;
	};
	const auto* ownLoop = SphereContactLoop::of(*scene); // its contacts mirrored in the container are read from it below
	for (const auto& I : *scene->interactions) {
		if (!I->isReal() || (ownLoop && ownLoop->holds(I->getId1(), I->getId2()))) continue;
		const auto* p = dynamic_cast<const ElastoPlasticAdhesivePhys*>(I->phys.get());
		if (p) addShare(I->getId1(), I->getId2(), contactDeformation(*p, p->branch != 0));
	}
	// the particle pairs of our own contact loop, which are not in the container (contactLoop='own')
	if (const auto* loop = ownLoop)
		loop->forEachContactState([&](Body::id_t id1, Body::id_t id2, const auto& v, bool closed) { addShare(id1, id2, contactDeformation(v, closed)); });
	// contacts whose interaction was deleted keep their permanent deformation
	for (const auto& e : scene->engines) {
		const auto* loop = dynamic_cast<const InteractionLoop*>(e.get());
		if (!loop) continue;
		for (const auto& f : loop->lawDispatcher->functors) {
			auto* law = dynamic_cast<Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive*>(f.get());
			if (!law) continue;
			for (const auto& p : law->separatedContacts()) // purged: histories of erased bodies do not count
				addShare(p->id1, p->id2, contactDeformation(*p, false));
		}
	}
}

boost::python::object ParticleRecorder::rawBytes() const
{
	return boost::python::object(boost::python::handle<>(
	        PyBytes_FromStringAndSize(reinterpret_cast<const char*>(data.data()), static_cast<Py_ssize_t>(data.size() * sizeof(Real)))));
}

boost::python::object ParticleRecorder::timesBytes() const
{
	return boost::python::object(boost::python::handle<>(
	        PyBytes_FromStringAndSize(reinterpret_cast<const char*>(times.data()), static_cast<Py_ssize_t>(times.size() * sizeof(Real)))));
}

} // namespace yade
