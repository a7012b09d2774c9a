#include "BulkResponse.hpp"
#include "BulkResponseFormulas.hpp"
#include "ElastoPlasticAdhesive.hpp"
#include "SphereContactLoop.hpp"
#include <core/InteractionLoop.hpp>
#include <core/Scene.hpp>
#include <pkg/common/Sphere.hpp>
#include <pkg/dem/ScGeom.hpp>
#include <cmath>
#ifdef YADE_OPENMP
#include <omp.h>
#endif
#include <sstream>

namespace yade {

YADE_PLUGIN((BulkResponse));
CREATE_LOGGER(BulkResponse);

namespace {
	//! p as a T when it is one: the exact class by its class index first (the common case, without a
	//! dynamic_cast on the per-contact path), a subclass by dynamic_cast.
	template <typename T, typename B> T* asClass(B* p)
	{
		if (!p) return nullptr;
		if (p->getClassIndex() == T::getClassIndexStatic()) return static_cast<T*>(p);
		return dynamic_cast<T*>(p);
	}

	const Sphere* asSphere(const Body& b) { return asClass<const Sphere>(b.shape.get()); }

	//! The material of a body if it is a sphere with the bulk option, else nullptr (the material's
	//! answer cached: a scene has a few materials and thousands of bodies).
	struct BulkMaterialOf {
		const Material*                 key   = nullptr;
		const ElastoPlasticAdhesiveMat* value = nullptr;
		const ElastoPlasticAdhesiveMat* operator()(const Body& b)
		{
			if (!asSphere(b)) return nullptr;
			if (b.material.get() != key) {
				key       = b.material.get();
				const auto* m = dynamic_cast<const ElastoPlasticAdhesiveMat*>(key);
				value     = (m && m->highDensity == "bulk") ? m : nullptr;
			}
			return value;
		}
	};

	Real sphereRadius(const Body& b)
	{
		const auto* s = asSphere(b);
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
void BulkResponse::gather(Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive* law)
{
	const size_t nb = scene->bodies->size();
	contacts.clear();
	sideStart.assign(nb + 1, 0); // counts of each body's sides at [id + 1] until indexSides
	bodyLawArea.assign(nb, 0);
	// per body once (not per contact side): its bulk material (nullptr: none) and its sphere radius
	bodyMaterial.assign(nb, nullptr);
	bodyRadius.assign(nb, 0);
	BulkMaterialOf bulkMaterial;
	for (size_t id = 0; id < nb; ++id) {
		const shared_ptr<Body>& b = (*scene->bodies)[id];
		if (!b) continue;
		bodyMaterial[id] = bulkMaterial(*b);
		bodyRadius[id]   = sphereRadius(*b);
	}
	// this step's contacts of the container: as the law recorded them (in the container's order; the law
	// has set the bulk force of each to 0), or by a walk
	lawRecorded = !scanContainer && law && law->bulkEntriesOf(scene->iter, entries);
	if (lawRecorded) {
		for (const auto& e : entries)
			addContact(e.phys, -1, e.id1, e.id2, e.overlap, e.contactRadius, e.normal, e.contactPoint);
	} else
		for (const auto& I : *scene->interactions) {
			if (!I->isReal()) continue;
			auto* phys = asClass<ElastoPlasticAdhesivePhys>(I->phys.get());
			if (!phys) continue;
			phys->bulkForce = phys->bulkStiffness = 0;
			const auto* geom = asClass<const ScGeom>(I->geom.get());
			if (!geom || !phys->valid) continue;
			addContact(phys, -1, I->getId1(), I->getId2(), geom->penetrationDepth, phys->contactRadius, geom->normal, geom->contactPoint);
		}
	// the particle pairs of SphereContactLoop, which are not in the container (two spheres each): as the
	// loop recorded them (in its pairs' order; it has set their bulk force to 0), or by a walk of its records.
	// A sphere pair's contact point is not needed (only a flat body takes a torque).
	if (auto* loop = SphereContactLoop::mutableOf(*scene)) {
		const auto* blocks = scanContainer ? nullptr : loop->bulkEntriesOf(scene->iter);
		if (blocks) {
			for (const auto& block : *blocks)
				for (const auto& e : block)
					addContact(nullptr, e.pair, e.id1, e.id2, e.overlap, e.contactRadius, e.normal, Vector3r::Zero());
		} else {
			lawRecorded         = false;
			const auto& pairs   = loop->pairs();
			auto&       records = loop->mutableRecords();
			for (size_t k = 0; k < pairs.size(); ++k) {
				auto& r         = records[k];
				r.bulkForce     = 0;
				r.bulkStiffness = 0;
				if (pairs[k].active && pairs[k].valid)
					addContact(nullptr, long(k), pairs[k].id1, pairs[k].id2, r.v.overlap, r.v.contactRadius, r.normal, Vector3r::Zero());
			}
		}
	}
	indexSides(nb);
}

// One contact (h its overlap, a the thesis's contact radius) with a side per bulk sphere, written in place
// (a record built aside and copied in cost a store-forwarding stall); none when neither body has the option.
void BulkResponse::addContact(
        ElastoPlasticAdhesivePhys* phys, long pair, Body::id_t id1, Body::id_t id2, Real h, Real contactRadius, const Vector3r& normal, const Vector3r& contactPoint)
{
	if (static_cast<size_t>(std::max(id1, id2)) >= bodyMaterial.size()) return;
	const bool has[2] = { bodyMaterial[id1] != nullptr, bodyMaterial[id2] != nullptr };
	if (!has[0] && !has[1]) return;
	const Real R[2] = { bodyRadius[id1], bodyRadius[id2] };
	// the thesis's contact area (eq. 2.6 with its pile-up), for the free-surface ratio
	const Real lawArea = ::epa::bulk::pi<Real>() * contactRadius * contactRadius;
	::epa::bulk::RadicalPlanes<Real> planes { { h, h }, { 1, 1 } }; // against a flat body: its surface
	if (R[0] > 0 && R[1] > 0) planes = ::epa::bulk::radicalPlanes(R[0], R[1], R[0] + R[1] - h);
	Contact& c     = contacts.emplace_back();
	c.phys         = phys;
	c.pair         = pair;
	c.id[0]        = id1;
	c.id[1]        = id2;
	c.normal       = normal;
	c.contactPoint = contactPoint;
	for (int k = 0; k < 2; ++k) {
		c.hasSide[k] = has[k];
		c.flat[k]    = R[k] == 0;
		c.c[k]       = planes.c[k];
		c.s[k]       = planes.s[k];
		if (!has[k]) continue;
		++sideStart[c.id[k] + 1];
		bodyLawArea[c.id[k]] += lawArea;
	}
}

// Each body's sides in one array (a counting sort, stable: in the order they were found).
void BulkResponse::indexSides(size_t nb)
{
	for (size_t id = 0; id < nb; ++id)
		sideStart[id + 1] += sideStart[id];
	sideHeight.resize(sideStart[nb]);
	sideSlope.resize(sideStart[nb]);
	std::vector<int>& next = scratch;
	next.assign(sideStart.begin(), sideStart.end() - 1);
	for (const Contact& c : contacts)
		for (int k = 0; k < 2; ++k) {
			if (!c.hasSide[k]) continue;
			const int at   = next[c.id[k]]++;
			sideHeight[at] = c.c[k];
			sideSlope[at]  = std::abs(c.s[k]);
		}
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
		// a new body, or another body under a reused id: a fresh state (after O.load the owner is re-bound)
		const bool replaced = bound[id] && (owner[id].expired() || ownerBody[id] != b.get()); // erased or another body
		if (!(apparentRadius[id] > 0) || replaced || apparentRadius[id] < R) {
			apparentRadius[id]  = R;
			activated[id]       = 0;
			referenceVolume[id] = 0;
		}
		if (!bound[id] || owner[id].expired() || ownerBody[id] != b.get()) {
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
			scene->forces.addTorque(c.id[j], arm.cross(j == 0 ? Vector3r(-f) : f));
		}
	}
	for (size_t id = 0; id < bodyForce.size(); ++id)
		if (bodyForce[id] != Vector3r::Zero()) scene->forces.addForce(Body::id_t(id), bodyForce[id]);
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
