/*************************************************************************
*  yade_ext — BulkResponse: the engine (see the .hpp); the contacts of   *
*  a step are gathered in BulkResponseContacts.cpp                       *
*************************************************************************/
#include "BulkResponse.hpp"
#include "BulkResponseFormulas.hpp"
#include "ElastoPlasticAdhesive.hpp"
#include "SphereContactLoop.hpp"
#include <core/InteractionLoop.hpp>
#include <core/Scene.hpp>
#include <cmath>
#ifdef YADE_OPENMP
#include <omp.h>
#endif
#include <sstream>

namespace yade {

YADE_PLUGIN((BulkResponse));
CREATE_LOGGER(BulkResponse);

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
	ownerBody.resize(nb, nullptr);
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
		// a new body, or another body under a reused id: a fresh state (after O.load the owner is re-bound).
		// The same body is the one at owner's address while owner has not expired (a new body can take a
		// dead one's address). Under owner's own control block (which our weak pointer keeps allocated,
		// so that no other body can have it) it has not: known without reading the block, whose count
		// (expired()) read for every body was a cache miss per body, a sixth of this engine's time in the die.
		const bool sameBlock = !owner[id].owner_before(b) && !b.owner_before(owner[id]);
		const bool sameOwner = ownerBody[id] == b.get() && (sameBlock || !owner[id].expired());
		const bool replaced  = bound[id] && !sameOwner; // erased or another body
		if (!(apparentRadius[id] > 0) || replaced || apparentRadius[id] < R) {
			apparentRadius[id]  = R;
			activated[id]       = 0;
			referenceVolume[id] = 0;
		}
		if (!bound[id] || !sameOwner) {
			owner[id]     = b;
			ownerBody[id] = b.get();
		}
		bound[id] = 1;
		const int   first = sideStart[id], n = sideStart[id + 1] - first;
		const Real* t     = sideHeight.data() + first; // the heights of its caps
		const Real  lawArea = bodyLawArea[id];
		const Real V   = 4 * pi * R * R * R / 3;
		Real       rho = apparentRadius[id];
		::epa::bulk::ParticleGeometry<Real> g;
		if (!activated[id]) {
			bool capped = false;
			rho         = ::epa::bulk::apparentRadius(V, rho, growthLimit * R, t, size_t(n), &capped);
			apparentRadius[id] = rho;
			g                  = ::epa::bulk::particleGeometry(rho, t, size_t(n)); // at the final rho: also the state below
			if (capped || ::epa::bulk::freeSurfaceRatio(g.freeArea, lawArea) < m->psiB) {
				activated[id] = 1;
				// the strain counts from here: V after an exact growth; less if no radius could hold V
				// (the disjoint-cap geometry's limit, counted in nCapped), so that U starts at 0
				referenceVolume[id] = std::min(V, g.volume);
				capped_[id]         = capped;
			}
		} else
			g = ::epa::bulk::particleGeometry(rho, t, size_t(n));
		freeSurfaceRatio[id]     = ::epa::bulk::freeSurfaceRatio(g.freeArea, lawArea);
		geometricVolume[id]      = g.volume;
		volumetricStrain[id]     = activated[id] ? ::epa::bulk::volumetricStrain(g.volume, referenceVolume[id]) : Real(0);
		pressure[id]             = ::epa::bulk::bulkModulus(m->young, m->poisson) * volumetricStrain[id];
		// Gershgorin row of the confined particle's stiffness per unit (A s) of a contact: (kappa / V) sum (A' s'),
		// A' the flat's area at this rho
		Real As = 0;
		if (activated[id])
			for (int j = first; j < first + n; ++j)
				As += ::epa::bulk::cap(rho, sideHeight[j]).flatArea * sideSlope[j];
		stiffnessRow[id] = activated[id] ? ::epa::bulk::bulkModulus(m->young, m->poisson) / referenceVolume[id] * As : Real(0);
	}
}

// Each contact's bulk force, summed per body in the contacts' order (one addForce per body instead of
// two per contact: those were a fifth of the option's cost in the die).
void BulkResponse::applyForces()
{
	const long         nc   = static_cast<long>(contacts.size());
	SphereContactLoop* loop = SphereContactLoop::mutableOf(*scene);
	bodyForce.assign(bodyMaterial.size(), Vector3r::Zero());
	// With SphereContactLoop the contact forces are already in the container's sums (the loop adds them
	// there, SphereContactLoop.cpp): add ours to them too (this runs in one thread), so that the container
	// stays synced and NewtonIntegrator has no sum to make, and each body's force is the same additions in
	// the same order as when both went through one thread's buffer. On the generic path the contact forces
	// are still in the threads' buffers: ours go there as before.
	const bool direct = loop != nullptr;
	if (direct && !bodyForce.empty()) {
		scene->forces.addMaxId(Body::id_t(bodyForce.size() - 1));
		scene->forces.syncSizesOfContainers();
	}
	for (long ic = 0; ic < nc; ++ic) {
		const Contact& c = contacts[ic];
		Real           F = 0, k = 0;
		for (int j = 0; j < 2; ++j) {
			// a side of an unconfined body adds 0 to F and k (its pressure and stiffness row are 0)
			if (!c.hasSide[j] || !activated[c.id[j]]) continue;
			const Body::id_t b = c.id[j];
			const Real       A = ::epa::bulk::cap(apparentRadius[b], c.c[j]).flatArea; // the flat at the body's rho (updateParticles)
			F += pressure[b] * A * c.s[j];
			k += stiffnessRow[b] * A * std::abs(c.s[j]);
		}
		if (F == 0 && k == 0) continue; // the law and the loop have set both to 0 when they recorded the contact
		if (c.phys) {
			c.phys->bulkForce     = F;
			c.phys->bulkStiffness = k;
		} else {
			auto& r         = loop->mutableRecords()[c.pair];
			r.bulkForce     = F;
			r.bulkStiffness = k;
		}
		if (F == 0) continue;
		const Vector3r f = F * c.normal; // on body 2, away from body 1
		bodyForce[c.id[1]] += f;
		bodyForce[c.id[0]] -= f;
		// a sphere's force is central; a flat body takes the torque of the force at the contact point
		for (int j = 0; j < 2; ++j) {
			if (!c.flat[j]) continue;
			const Vector3r arm = c.contactPoint - Body::byId(c.id[j], scene)->state->pos;
			const Vector3r torque = arm.cross(j == 0 ? Vector3r(-f) : f);
			if (direct) scene->forces.addTorqueUnsynced(c.id[j], torque);
			else scene->forces.addTorque(c.id[j], torque);
		}
	}
	for (size_t id = 0; id < bodyForce.size(); ++id) {
		if (bodyForce[id] == Vector3r::Zero()) continue;
		if (direct) scene->forces.addForceUnsynced(Body::id_t(id), bodyForce[id]);
		else scene->forces.addForce(Body::id_t(id), bodyForce[id]);
	}
}

Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive* BulkResponse::lawOf(const Scene& scene)
{
	for (const auto& e : scene.engines)
		if (const auto* loop = dynamic_cast<const InteractionLoop*>(e.get()))
			for (const auto& f : loop->lawDispatcher->functors)
				if (auto* l = dynamic_cast<Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive*>(f.get())) return l;
	return nullptr;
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
	auto* law = lawOf(*scene); // records the contacts for gather (armed below for the next step)
	gather(law);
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
	// the law and the loop record the next step's contacts for gather
	if (law) {
#ifdef YADE_OPENMP
		law->armBulkRecording(scene->iter, omp_get_max_threads());
#else
		law->armBulkRecording(scene->iter, 1);
#endif
	}
	if (auto* loop = SphereContactLoop::mutableOf(*scene)) loop->armBulkRecording(scene->iter);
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
