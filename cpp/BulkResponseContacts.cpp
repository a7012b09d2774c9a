/*************************************************************************
*  yade_ext — BulkResponse: the contacts and their sides of a step       *
*  (gather, addContact, indexSides; the engine is in BulkResponse.cpp)   *
*************************************************************************/
#include "BulkResponse.hpp"
#include "BulkResponseFormulas.hpp"
#include "ElastoPlasticAdhesive.hpp"
#include "SphereContactLoop.hpp"
#include <core/Scene.hpp>
#include <pkg/common/Sphere.hpp>
#include <pkg/dem/ScGeom.hpp>
#include <cmath>

namespace yade {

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
		const ElastoPlasticAdhesiveMat* operator()(const Body& b) { return asSphere(b) ? of(b.material.get()) : nullptr; }
		//! The same for a sphere's material.
		const ElastoPlasticAdhesiveMat* of(const Material* material)
		{
			if (material != key) {
				key           = material;
				const auto* m = dynamic_cast<const ElastoPlasticAdhesiveMat*>(key);
				value         = (m && m->highDensity == "bulk") ? m : nullptr;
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
	// SphereContactLoop's particles as its gather read them this step (spheres; their Body, Shape and
	// Material read again here were a fifth of this engine's time in the die), the other bodies from their Body
	BulkMaterialOf           bulkMaterial;
	const SphereContactLoop* gathered = SphereContactLoop::of(*scene);
	if (gathered && !gathered->gatheredIn(scene->iter)) gathered = nullptr;
	for (size_t id = 0; id < nb; ++id) {
		if (gathered) {
			const int l = gathered->particleIndex(Body::id_t(id));
			if (l >= 0) {
				bodyMaterial[id] = bulkMaterial.of(gathered->gatheredMaterial(l));
				bodyRadius[id]   = gathered->particleRadius(l);
				continue;
			}
		}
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
	} else {
		const SphereContactLoop* mirrorsOf = SphereContactLoop::of(*scene); // its contacts mirrored in the container: below
		for (const auto& I : *scene->interactions) {
			if (!I->isReal() || (mirrorsOf && mirrorsOf->holds(I->getId1(), I->getId2()))) continue;
			auto* phys = asClass<ElastoPlasticAdhesivePhys>(I->phys.get());
			if (!phys) continue;
			phys->bulkForce = phys->bulkStiffness = 0;
			const auto* geom = asClass<const ScGeom>(I->geom.get());
			if (!geom || !phys->valid) continue;
			addContact(phys, -1, I->getId1(), I->getId2(), geom->penetrationDepth, phys->contactRadius, geom->normal, geom->contactPoint);
		}
	}
	// the contacts SphereContactLoop holds, which are not in the container (particle pairs, then the
	// particles' contacts with the tools it holds): as the loop recorded them (in its pairs' order; it has
	// set their bulk force to 0), or by a walk of its records. Only a flat body takes a torque: a tool
	// contact's point is read from its record (this step's), a sphere pair's is not needed.
	if (auto* loop = SphereContactLoop::mutableOf(*scene)) {
		const auto* blocks      = scanContainer ? nullptr : loop->bulkEntriesOf(scene->iter);
		auto&       records     = loop->mutableRecords();
		const auto  pointOfPair = [&](size_t k) { return loop->isToolPair(k) ? records[k].contactPoint : Vector3r(Vector3r::Zero()); };
		if (blocks) {
			for (const auto& block : *blocks)
				for (const auto& e : block)
					addContact(nullptr, e.pair, e.id1, e.id2, e.overlap, e.contactRadius, e.normal, pointOfPair(size_t(e.pair)));
		} else {
			lawRecorded       = false;
			const auto& pairs = loop->pairs();
			for (size_t k = 0; k < pairs.size(); ++k) {
				auto& r         = records[k];
				r.bulkForce     = 0;
				r.bulkStiffness = 0;
				if (pairs[k].active && pairs[k].valid) {
					const auto v = loop->variables(k);
					addContact(nullptr, long(k), pairs[k].id1, pairs[k].id2, v.overlap, v.contactRadius, r.normal, pointOfPair(k));
				}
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

} // namespace yade
