#include "BulkResponse.hpp"
#include "BulkResponseFormulas.hpp"
#include "ElastoPlasticAdhesive.hpp"
#include "SphereContactLoop.hpp"
#include <core/InteractionLoop.hpp>
#include <core/Scene.hpp>
#include <pkg/common/Sphere.hpp>
#include <pkg/dem/ScGeom.hpp>
#include <cmath>
#include <sstream>

namespace yade {

YADE_PLUGIN((BulkResponse));
CREATE_LOGGER(BulkResponse);

namespace {
	//! The material of a body if it is a sphere with the bulk option, else nullptr.
	const ElastoPlasticAdhesiveMat* bulkMaterial(const Body& b)
	{
		if (!dynamic_cast<const Sphere*>(b.shape.get())) return nullptr;
		const auto* m = dynamic_cast<const ElastoPlasticAdhesiveMat*>(b.material.get());
		return (m && m->highDensity == "bulk") ? m : nullptr;
	}

	Real sphereRadius(const Body& b)
	{
		const auto* s = dynamic_cast<const Sphere*>(b.shape.get());
		return s ? s->radius : 0;
	}
}

boost::python::list BulkResponse::toList(const std::vector<Real>& v)
{
	boost::python::list l;
	for (const Real x : v)
		l.append(x);
	return l;
}

bool BulkResponse::anyBulkMaterial() const
{
	for (const auto& m : scene->materials) {
		const auto* e = dynamic_cast<const ElastoPlasticAdhesiveMat*>(m.get());
		if (e && e->highDensity == "bulk") return true;
	}
	return false;
}

// The contacts whose sides take part: for each, the plane of each bulk sphere's side.
void BulkResponse::gather()
{
	const size_t nb = scene->bodies->size();
	sides.clear();
	contacts.clear();
	if (sidesOfBody.size() < nb) sidesOfBody.resize(nb);
	for (auto& v : sidesOfBody)
		v.clear();
	// per body once (not per contact side): its bulk material (nullptr: none) and its sphere radius
	bodyMaterial.assign(nb, nullptr);
	bodyRadius.assign(nb, 0);
	for (size_t id = 0; id < nb; ++id) {
		const shared_ptr<Body>& b = (*scene->bodies)[id];
		if (!b) continue;
		bodyMaterial[id] = bulkMaterial(*b);
		bodyRadius[id]   = sphereRadius(*b);
	}
	for (const auto& I : *scene->interactions) {
		if (!I->isReal()) continue;
		const Body::id_t id[2] = { I->getId1(), I->getId2() };
		if (static_cast<size_t>(std::max(id[0], id[1])) >= nb) continue;
		auto* phys = dynamic_cast<ElastoPlasticAdhesivePhys*>(I->phys.get());
		if (!phys) continue;
		phys->bulkForce = phys->bulkStiffness = 0;
		const ElastoPlasticAdhesiveMat* m[2] = { bodyMaterial[id[0]], bodyMaterial[id[1]] };
		if (!m[0] && !m[1]) continue; // no bulk side
		auto* geom = dynamic_cast<ScGeom*>(I->geom.get());
		if (!geom || !phys->valid) continue;
		const Real R[2] = { bodyRadius[id[0]], bodyRadius[id[1]] };
		Contact    c    = { I.get(), -1, { id[0], id[1] }, { -1, -1 }, { R[0] == 0, R[1] == 0 } };
		addSides(c, m, R, geom->penetrationDepth, phys->contactRadius);
	}
	// the particle pairs of SphereContactLoop, which are not in the container (two spheres each)
	if (auto* loop = SphereContactLoop::mutableOf(*scene)) {
		const auto& pairs   = loop->pairs();
		auto&       records = loop->mutableRecords();
		for (size_t k = 0; k < pairs.size(); ++k) {
			auto& r         = records[k];
			r.bulkForce     = 0;
			r.bulkStiffness = 0;
			if (!pairs[k].active || !pairs[k].valid) continue;
			const Body::id_t                id[2] = { pairs[k].id1, pairs[k].id2 };
			const ElastoPlasticAdhesiveMat* m[2]  = { bodyMaterial[id[0]], bodyMaterial[id[1]] };
			if (!m[0] && !m[1]) continue;
			const Real R[2] = { bodyRadius[id[0]], bodyRadius[id[1]] };
			Contact    c    = { nullptr, long(k), { id[0], id[1] }, { -1, -1 }, { false, false } };
			addSides(c, m, R, r.v.overlap, r.v.contactRadius);
		}
	}
}

// The sides of one contact (h its overlap, a the thesis's contact radius), one per bulk sphere.
void BulkResponse::addSides(Contact& c, const ElastoPlasticAdhesiveMat* const m[2], const Real R[2], Real h, Real contactRadius)
{
	const bool pair = R[0] > 0 && R[1] > 0;
	const Real d    = R[0] + R[1] - h; // centre distance of a sphere pair
	for (int k = 0; k < 2; ++k) {
		if (!m[k]) continue;
		const Real Ri = R[k], Rj = R[1 - k];
		Side       s;
		s.body = c.id[k];
		// the thesis's contact area (eq. 2.6 with its pile-up), for the free-surface ratio
		s.lawArea = ::epa::bulk::pi<Real>() * contactRadius * contactRadius;
		if (pair) {
			s.c = Ri - ::epa::bulk::radicalPlaneDistance(Ri, Rj, d);
			s.s = ::epa::bulk::radicalPlaneShare(Ri, Rj, d);
		} else {
			s.c = h; // the flat body's surface
			s.s = 1;
		}
		c.side[k] = static_cast<int>(sides.size());
		sidesOfBody[s.body].push_back(c.side[k]);
		sides.push_back(s);
	}
	contacts.push_back(c);
}

void BulkResponse::updateParticles()
{
	const long nb = static_cast<long>(scene->bodies->size());
	apparentRadius.resize(nb, 0);
	activated.resize(nb, 0);
	referenceVolume.resize(nb, 0);
	capped_.resize(nb, 0);
	freeSurfaceRatio.assign(nb, 0);
	geometricVolume.assign(nb, 0);
	volumetricStrain.assign(nb, 0);
	pressure.assign(nb, 0);
	owner.resize(nb);
	bound.resize(nb, 0);
	stiffnessRow.assign(nb, 0);
	const Real pi = ::epa::bulk::pi<Real>();
	// per body: the planes of its contacts; one thread per body writes only that body's state
#ifdef YADE_OPENMP
#pragma omp parallel for schedule(static)
#endif
	for (long id = 0; id < nb; ++id) {
		const ElastoPlasticAdhesiveMat* m = bodyMaterial[id];
		if (!m) continue;
		const shared_ptr<Body>& b = (*scene->bodies)[id];
		const Real              R = bodyRadius[id];
		// a new body, or another body under a reused id: a fresh state (after O.load the owner is re-bound)
		const bool replaced = bound[id] && owner[id].lock() != b; // erased (expired) or another body
		if (!(apparentRadius[id] > 0) || replaced || apparentRadius[id] < R) {
			apparentRadius[id]  = R;
			activated[id]       = 0;
			referenceVolume[id] = 0;
		}
		owner[id] = b;
		bound[id] = 1;
		static thread_local std::vector<Real> t;
		t.clear();
		Real lawArea = 0;
		for (const int k : sidesOfBody[id]) {
			t.push_back(sides[k].c);
			lawArea += sides[k].lawArea;
		}
		const Real V   = 4 * pi * R * R * R / 3;
		Real       rho = apparentRadius[id];
		if (!activated[id]) {
			bool capped = false;
			rho         = ::epa::bulk::apparentRadius(V, rho, growthLimit * R, t.data(), t.size(), &capped);
			apparentRadius[id] = rho;
			const auto g       = ::epa::bulk::particleGeometry(rho, t.data(), t.size());
			if (capped || ::epa::bulk::freeSurfaceRatio(g.freeArea, lawArea) < m->psiB) {
				activated[id] = 1;
				// the strain counts from here: V after an exact growth; less if no radius could hold V
				// (the disjoint-cap geometry's limit, counted in nCapped), so that U starts at 0
				referenceVolume[id] = std::min(V, g.volume);
				capped_[id]         = capped;
			}
		}
		const auto g             = ::epa::bulk::particleGeometry(rho, t.data(), t.size());
		freeSurfaceRatio[id]     = ::epa::bulk::freeSurfaceRatio(g.freeArea, lawArea);
		geometricVolume[id]      = g.volume;
		volumetricStrain[id]     = activated[id] ? ::epa::bulk::volumetricStrain(g.volume, referenceVolume[id]) : Real(0);
		pressure[id]             = ::epa::bulk::bulkModulus(m->young, m->poisson) * volumetricStrain[id];
		// Gershgorin row of the confined particle's stiffness per unit (A s) of a contact: (kappa / V) sum (A' s')
		Real As = 0;
		if (activated[id])
			for (const int k : sidesOfBody[id])
				As += ::epa::bulk::cap(rho, sides[k].c).flatArea * std::abs(sides[k].s);
		stiffnessRow[id] = activated[id] ? ::epa::bulk::bulkModulus(m->young, m->poisson) / referenceVolume[id] * As : Real(0);
	}
}

void BulkResponse::applyForces()
{
	const long         nc   = static_cast<long>(contacts.size());
	SphereContactLoop* loop = SphereContactLoop::mutableOf(*scene);
#ifdef YADE_OPENMP
#pragma omp parallel for schedule(static)
#endif
	for (long ic = 0; ic < nc; ++ic) {
		const Contact& c = contacts[ic];
		Real           F = 0, k = 0;
		for (int j = 0; j < 2; ++j) {
			if (c.side[j] < 0) continue;
			const Side& s   = sides[c.side[j]];
			const Real  rho = apparentRadius[s.body];
			const Real  A   = ::epa::bulk::cap(rho, s.c).flatArea;
			F += pressure[s.body] * A * s.s;
			k += stiffnessRow[s.body] * A * std::abs(s.s);
		}
		Vector3r normal, contactPoint;
		if (c.I) {
			auto*       phys = static_cast<ElastoPlasticAdhesivePhys*>(c.I->phys.get());
			const auto* geom = static_cast<const ScGeom*>(c.I->geom.get());
			phys->bulkForce     = F;
			phys->bulkStiffness = k;
			normal              = geom->normal;
			contactPoint        = geom->contactPoint;
		} else {
			auto& r         = loop->mutableRecords()[c.pair];
			r.bulkForce     = F;
			r.bulkStiffness = k;
			normal          = r.normal;
			contactPoint    = r.contactPoint;
		}
		if (F == 0) continue;
		const Vector3r f = F * normal; // on body 2, away from body 1
		scene->forces.addForce(c.id[1], f);
		scene->forces.addForce(c.id[0], -f);
		// a sphere's force is central; a flat body takes the torque of the force at the contact point
		for (int j = 0; j < 2; ++j) {
			if (!c.flat[j]) continue;
			const Vector3r arm = contactPoint - Body::byId(c.id[j], scene)->state->pos;
			scene->forces.addTorque(c.id[j], arm.cross(j == 0 ? Vector3r(-f) : f));
		}
	}
}

void BulkResponse::action()
{
	if (!(growthLimit > 1)) throw std::invalid_argument("BulkResponse.growthLimit=" + std::to_string(double(growthLimit)) + " must be > 1");
	if (!anyBulkMaterial()) return;
	// the bulk response needs this step's overlaps: an InteractionLoop must have run before it
	bool loopBefore = false;
	for (const auto& e : scene->engines) {
		if (e.get() == this) break;
		if (dynamic_cast<const InteractionLoop*>(e.get())) loopBefore = true;
	}
	if (!loopBefore) throw std::invalid_argument("BulkResponse must come after InteractionLoop in O.engines (it needs this step's overlaps)");
	gather();
	updateParticles();
	applyForces();
	// sums in body order (reproducible whatever the threads)
	const long nb = static_cast<long>(apparentRadius.size());
	Real       U = 0, growth = 0;
	int        nAct = 0, nPart = 0, nCap = 0;
	for (long id = 0; id < nb; ++id) {
		const auto* m = id < static_cast<long>(bodyMaterial.size()) ? bodyMaterial[id] : nullptr;
		if (!m) continue;
		const Real R = bodyRadius[id];
		U += ::epa::bulk::bulkModulus(m->young, m->poisson) * referenceVolume[id] * volumetricStrain[id] * volumetricStrain[id] / 2;
		growth = std::max(growth, apparentRadius[id] / R - 1);
		nAct += activated[id];
		nCap += capped_[id];
		++nPart;
	}
	stored        = U;
	largestGrowth = growth;
	nActivated    = nAct;
	nParticles    = nPart;
	nCapped       = nCap;
	if (scene->trackEnergy) scene->energy->add(U, "bulkStored", energyIx, /*reset every step*/ true);
	for (const Real p : pressure) {
		if (!std::isfinite(p)) {
			std::ostringstream o;
			o << "BulkResponse: non-finite bulk pressure at step " << scene->iter;
			ElastoPlasticAdhesiveFaultCheck::report(o.str());
			break;
		}
	}
}

} // namespace yade
