/*************************************************************************
*  yade_ext — SphereContactLoop: the pair list (neighbour-list builds,   *
*  the generic path's contacts taken over, histories kept apart)         *
*************************************************************************/
#include "SphereContactLoop.hpp"
#include "ElastoPlasticAdhesive.hpp"
#include "NeighbourGrid.hpp"
#include <core/Scene.hpp>
#include <pkg/dem/ScGeom.hpp>
#include <limits>

namespace yade {

// Contacts the generic path made between particles (a run started without this engine, a scene
// loaded from such a run): their state is parked for rebuild() and the interactions leave the container.
void SphereContactLoop::importGenericContacts()
{
	std::vector<std::pair<Body::id_t, Body::id_t>> drop;
	for (const auto& I : *scene->interactions) {
		if (!particlePair(I->getId1(), I->getId2())) continue;
		drop.emplace_back(I->getId1(), I->getId2());
		const auto* phys = dynamic_cast<const ElastoPlasticAdhesivePhys*>(I->phys.get());
		const auto* geom = dynamic_cast<const ScGeom*>(I->geom.get());
		if (!I->isReal() || !phys || !geom || !phys->started) continue;
		const long long  kk  = pairKey(I->getId1(), I->getId2()); // (smaller, larger) or (tool, particle)
		const Body::id_t id1 = firstOf(kk), id2 = secondOf(kk);
		const bool       same = I->getId1() == id1; // else the vectors on "body 2" point the other way
		Parked           q;
		q.v                       = phys->variables();
		if (!same) q.v.shearForce = -q.v.shearForce;
		q.v.normalForce           = phys->normalForce.dot(geom->normal);
		q.normal                  = same ? geom->normal : Vector3r(-geom->normal);
		q.contactPoint            = geom->contactPoint;
		q.active                  = true;
		q.bulkForce               = phys->bulkForce;
		q.bulkStiffness           = phys->bulkStiffness;
		q.body1                   = Body::byId(id1, scene);
		q.body2                   = Body::byId(id2, scene);
		parked[kk]                = q;
	}
	// erased one by one (each moves the container's last interaction into its slot), as since session 12:
	// removeParticlePairs' order would be as good, but would change the last bits of every run taken over
	// from the generic path (the 3D die's, from its fill), and with them chaotic outcomes (measured: a
	// punch's rebound in tests/test_die3d_trust.py, 1.706 R against 0.433 R)
	for (const auto& d : drop)
		scene->interactions->erase(d.first, d.second, -1);
	// the separated histories of particle pairs kept by the generic law
	for (const auto& p : law->separatedContacts()) {
		if (p->id1 < 0 || p->id2 < 0 || p->id1 >= (int)localOf.size() || p->id2 >= (int)localOf.size()) continue;
		if (!particlePair(p->id1, p->id2)) continue;
		const long long kk = pairKey(p->id1, p->id2);
		if (parked.count(kk)) continue;
		Parked q;
		q.v         = epa::keptHistory(p->variables());
		q.body1     = Body::byId(firstOf(kk), scene);
		q.body2     = Body::byId(secondOf(kk), scene);
		parked[kk]  = q;
	}
}

bool SphereContactLoop::isCurrent(const Parked& q) const
{
	const auto& bodies = *scene->bodies;
	auto        same   = [&](const boost::weak_ptr<Body>& ref) {
                const shared_ptr<Body> b = ref.lock();
                return b && b->id >= 0 && b->id < (Body::id_t)bodies.size() && bodies[b->id] == b;
	};
	return same(q.body1) && same(q.body2);
}

int SphereContactLoop::countSeparated() const
{
	int n = 0;
	for (const auto& p : pairList)
		if (p.hasHistory && !p.active) ++n;
	for (const auto& q : parked)
		if (!q.second.active && isCurrent(q.second)) ++n;
	return n;
}

// Before the particle table is rebuilt (bodies added, erased, resized), every pair with a history is
// parked, bound to the bodies of the old table.
void SphereContactLoop::parkAll()
{
	for (size_t k = 0; k < pairList.size(); ++k) {
		const Pair& p = pairList[k];
		if (!p.hasHistory) continue;
		Parked q;
		q.v            = variables(k);
		q.normal       = pairRecords[k].normal;
		q.contactPoint = pairRecords[k].contactPoint;
		q.active       = p.active;
		q.bulkForce     = pairRecords[k].bulkForce;
		q.bulkStiffness = pairRecords[k].bulkStiffness;
		q.body1        = localRefs[p.a];
		q.body2        = localRefs[p.b];
		parked[key(p.id1, p.id2)] = q;
	}
	pairList.clear();
	pairRecords.clear();
	firstToolPair = 0;
	posAtBuild.clear();
	pairIndexValid = false;
}

void SphereContactLoop::rebuild()
{
	Real rmin = std::numeric_limits<Real>::infinity();
	for (Real r : radius)
		rmin = std::min(rmin, r);
	skinUsed = skin > 0 ? skin : Real(0.3) * rmin;
	std::unordered_map<long long, size_t> old;
	old.reserve(2 * pairList.size());
	for (size_t k = 0; k < pairList.size(); ++k)
		old[key(pairList[k].id1, pairList[k].id2)] = k;
	// the Morton order on a grid of the smallest diameter, as InteractionOrder
	const auto         found = nbr::pairsWithin(pos, radius, skinUsed, 2 * rmin);
	std::vector<Pair>   newPairs;
	std::vector<Record> newRecords;
	newPairs.reserve(found.size());
	newRecords.reserve(found.size());
	std::vector<char>   kept(pairList.size(), 0);
	std::vector<size_t> needConstants;
	// a listed pair keeps its state; a pair new to the list resumes what was parked for it
	const auto carry = [&](Pair p) {
		const long long kk = key(p.id1, p.id2);
		const auto      o  = old.find(kk);
		if (o != old.end()) {
			const Pair& q = pairList[o->second];
			p.active = q.active;
			p.hasHistory = q.hasHistory;
			p.valid = q.valid;
			p.faulted = q.faulted;
			p.frictionModel = q.frictionModel;
			newPairs.push_back(p);
			newRecords.push_back(pairRecords[o->second]);
			kept[o->second] = 1;
			return;
		}
		Record     r;
		const auto pk = parked.find(kk);
		if (pk != parked.end()) {
			if (isCurrent(pk->second)) {
				r.carry(pk->second.v);
				r.normal       = pk->second.normal;
				r.contactPoint = pk->second.contactPoint;
				r.bulkForce     = pk->second.bulkForce;
				r.bulkStiffness = pk->second.bulkStiffness;
				p.active       = pk->second.active;
				p.hasHistory   = true;
			}
			parked.erase(pk);
		}
		newPairs.push_back(p);
		newRecords.push_back(r);
		if (p.active) needConstants.push_back(newPairs.size() - 1);
	};
	for (const auto& ab : found)
		carry(Pair { localIds[ab.first], localIds[ab.second], ab.first, ab.second, false, false, true, false, 0 });
	const size_t        sphereCount = newPairs.size();
	std::vector<Pair>   toolPairs;
	buildToolPairs(toolPairs);
	for (const auto& p : toolPairs)
		carry(p);
	// pairs that left the list keep their history, bound to their bodies
	for (size_t k = 0; k < pairList.size(); ++k) {
		if (kept[k] || !pairList[k].hasHistory) continue;
		Parked q;
		q.v     = pairRecords[k].carried();
		q.body1 = localRefs[pairList[k].a];
		q.body2 = localRefs[pairList[k].b];
		parked[key(pairList[k].id1, pairList[k].id2)] = q;
	}
	pairList.swap(newPairs);
	pairRecords.swap(newRecords);
	firstToolPair  = sphereCount;
	pairIndexValid = false;
	// constants of the contacts carried in (the others get theirs when they start)
	for (size_t k : needConstants)
		setConstants(k);
	// parked contacts whose pair is no longer near (a body was erased or replaced) and dead histories go
	for (auto it = parked.begin(); it != parked.end();)
		if (it->second.active || !isCurrent(it->second)) it = parked.erase(it);
		else ++it;
	posAtBuild = pos;
	for (auto& t : tools)
		t.se3AtBuild = t.se3;
	pairCount  = int(pairList.size());
	++rebuilds;
}

void SphereContactLoop::setConstants(size_t k)
{
	Pair&                   p  = pairList[k];
	const shared_ptr<Body>& b1 = (*scene->bodies)[p.id1];
	const shared_ptr<Body>& b2 = (*scene->bodies)[p.id2];
	shared_ptr<Interaction> I(new Interaction(p.id1, p.id2));
	ip2->go(b1->material, b2->material, I);
	const auto* phys = static_cast<const ElastoPlasticAdhesivePhys*>(I->phys.get());
	p.valid          = phys->valid;
	p.frictionModel  = phys->frictionModel;
	if (!p.valid) return;
	// the constants but R0 are those of the pair's materials: shared, found by value
	const epa::PairConstants<Real>& c = phys->constants();
	Record&                         r = pairRecords[k];
	r.R0                              = c.R0;
	r.materials                       = materialIndex(c);
}

int SphereContactLoop::materialIndex(const epa::PairConstants<Real>& c)
{
	for (size_t i = 0; i < materialConstants.size(); ++i) {
		const auto& m = materialConstants[i].k;
		if (m.Estar == c.Estar && m.Gstar == c.Gstar && m.sigmaY == c.sigmaY && m.c2 == c.c2 && m.w == c.w && m.mu == c.mu) return int(i);
	}
	// epa::derive's factors, as it writes them
	MaterialPair m;
	m.k             = c;
	m.hertzFactor   = Real(4) / Real(3) * c.Estar;
	m.plasticFactor = Real(6) * epa::pi<Real>() * c.c2 * c.sigmaY;
	m.yieldFactor   = Real(9) * epa::pi<Real>() * c.c2 * c.sigmaY / (Real(2) * c.Estar);
	materialConstants.push_back(m);
	return int(materialConstants.size() - 1);
}

} // namespace yade
