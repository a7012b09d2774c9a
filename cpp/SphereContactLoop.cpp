/*************************************************************************
*  yade_ext — SphereContactLoop (see the .hpp)                          *
*************************************************************************/
#include "SphereContactLoop.hpp"
#include "ElastoPlasticAdhesive.hpp"
#include "NeighbourGrid.hpp"
#include "TangentialMass.hpp"
#include <core/Clump.hpp>
#include <core/InteractionLoop.hpp>
#include <core/Scene.hpp>
#include <pkg/common/Collider.hpp>
#include <pkg/common/Sphere.hpp>
#include <sstream>
#ifdef YADE_OPENMP
#include <omp.h>
#endif

namespace yade {

YADE_PLUGIN((SphereContactLoop));
CREATE_LOGGER(SphereContactLoop);

namespace {
	const std::string elasticStoredName       = "elasticStored";
	const std::string plasticDissipationName  = "plasticDissipation";
	const std::string adhesionWorkName        = "adhesionWork";
	const std::string frictionDissipationName = "frictionDissipation";

	const ElastoPlasticAdhesiveMat* particleMaterial(const Body& b)
	{
		if (!b.shape || !b.material || b.isClumpMember() || b.isClump()) return nullptr;
		if (!dynamic_cast<const Sphere*>(b.shape.get())) return nullptr;
		return dynamic_cast<const ElastoPlasticAdhesiveMat*>(b.material.get());
	}

	// ScGeom::rotate: the shear force carried with the contact (normal change, then twist).
	inline void rotateShear(Vector3r& Ft, const Vector3r& orthonormalAxis, const Vector3r& twistAxis)
	{
		Ft -= Ft.cross(orthonormalAxis);
		Ft -= Ft.cross(twistAxis);
	}

	int threadCount()
	{
#ifdef YADE_OPENMP
		return omp_get_max_threads();
#else
		return 1;
#endif
	}

	// The variables packed for O.save, in a fixed order (unpack reads the same).
	constexpr int variableReals = 21;
	void          pack(std::vector<Real>& out, const SphereContactLoop::Variables& v)
	{
		for (int i = 0; i < 3; ++i)
			out.push_back(v.shearForce[i]);
		for (Real x : { v.ks, Real(v.yielded), v.maxOverlap, v.maxContactRadius, v.residualOverlap, v.plasticDissipation, v.adhesionWork,
		                v.frictionDissipation, v.prevOverlap, v.prevAdhesionForce, v.overlap, v.contactRadius, Real(v.branch),
		                v.normalForceNoAdhesion, v.adhesionForce, v.kn, v.normalForce, v.elasticEnergy })
			out.push_back(x);
	}
	const Real* unpack(const Real* p, SphereContactLoop::Variables& v)
	{
		for (int i = 0; i < 3; ++i)
			v.shearForce[i] = *p++;
		v.ks                    = *p++;
		v.yielded               = *p++ != 0;
		v.maxOverlap            = *p++;
		v.maxContactRadius      = *p++;
		v.residualOverlap       = *p++;
		v.plasticDissipation    = *p++;
		v.adhesionWork          = *p++;
		v.frictionDissipation   = *p++;
		v.prevOverlap           = *p++;
		v.prevAdhesionForce     = *p++;
		v.overlap               = *p++;
		v.contactRadius         = *p++;
		v.branch                = int(*p++);
		v.normalForceNoAdhesion = *p++;
		v.adhesionForce         = *p++;
		v.kn                    = *p++;
		v.normalForce           = *p++;
		v.elasticEnergy         = *p++;
		return p;
	}
} // namespace

const SphereContactLoop* SphereContactLoop::of(const Scene& scene)
{
	for (const auto& e : scene.engines)
		if (const auto* l = dynamic_cast<const SphereContactLoop*>(e.get())) return l->ready ? l : nullptr;
	return nullptr;
}

// ------------------------------------------------------------------ set-up
void SphereContactLoop::setUp()
{
	if (scene->isPeriodic) throw std::invalid_argument("SphereContactLoop: periodic scenes are not supported (use the generic InteractionLoop)");
	if (!(skin >= 0)) throw std::invalid_argument("SphereContactLoop.skin=" + std::to_string(double(skin)) + " m must be >= 0");
	collider = nullptr;
	law      = nullptr;
	bool seenSelf = false, loopAfter = false;
	for (const auto& e : scene->engines) {
		if (e.get() == this) seenSelf = true;
		if (auto* c = dynamic_cast<Collider*>(e.get())) {
			if (seenSelf) throw std::invalid_argument("SphereContactLoop must come after the collider in O.engines");
			collider = c;
		}
		if (auto* loop = dynamic_cast<InteractionLoop*>(e.get())) {
			if (seenSelf) loopAfter = true;
			for (const auto& f : loop->lawDispatcher->functors)
				if (auto* l = dynamic_cast<Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive*>(f.get())) law = l;
		}
	}
	if (!collider) throw std::invalid_argument("SphereContactLoop: O.engines has no collider (it tells the collider to skip particle pairs)");
	if (!loopAfter || !law)
		throw std::invalid_argument(
		        "SphereContactLoop: needs an InteractionLoop with Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive after it in O.engines "
		        "(it handles every contact that is not between two particles)");
	if (!ip2) ip2 = shared_ptr<Ip2_ElastoPlasticAdhesiveMat_ElastoPlasticAdhesiveMat_ElastoPlasticAdhesivePhys>(
	                  new Ip2_ElastoPlasticAdhesiveMat_ElastoPlasticAdhesiveMat_ElastoPlasticAdhesivePhys());
	ip2->scene = scene;

	// the particles: standalone spheres of our material with the particle mask
	int mask = particleMask;
	if (mask == 0) {
		for (const auto& b : *scene->bodies)
			if (b && particleMaterial(*b)) {
				if (mask == 0) mask = b->groupMask;
				else if (b->groupMask != mask) {
					std::ostringstream o;
					o << "SphereContactLoop: the spheres of ElastoPlasticAdhesiveMat have different groupMasks (" << mask << " and " << b->groupMask
					  << " of body " << b->id << "): set particleMask";
					throw std::invalid_argument(o.str());
				}
			}
	}
	if (ready) parkAll(); // the particle set changed: keep every pair's state, bound to its bodies
	particleIds.clear();
	particleBodies.clear();
	particleRefs.clear();
	radius.clear();
	localOf.assign(scene->bodies->size(), -1);
	std::unordered_map<int, std::pair<int, int>> masks; // groupMask -> (bodies, spheres) of the bodies that are not particles
	for (const auto& b : *scene->bodies) {
		if (!b) continue;
		const auto* m = particleMaterial(*b);
		if (m && b->groupMask == mask && mask != 0) {
			localOf[b->id] = int(particleIds.size());
			particleIds.push_back(b->id);
			particleBodies.push_back(b.get());
			particleRefs.push_back(b);
			radius.push_back(static_cast<const Sphere*>(b->shape.get())->radius);
		} else if (mask != 0 && (b->groupMask & mask)) {
			// The collider skips every pair of bodies with equal masks that share a bit with the particle mask
			// (its avoidSelfInteractionMask): a body with the particles' mask would lose its contacts with them.
			if (b->groupMask == mask) {
				std::ostringstream o;
				o << "SphereContactLoop: body " << b->id << " (" << (b->shape ? b->shape->getClassName() : "no shape")
				  << ") has the particles' groupMask " << mask
				  << " but is not a particle (a standalone sphere of ElastoPlasticAdhesiveMat): the collider would skip its contacts with them; "
				     "give it a groupMask that differs from "
				  << mask << " (and shares a bit with it to meet the particles)";
				throw std::invalid_argument(o.str());
			}
			auto& c = masks[b->groupMask];
			++c.first;
			if (b->shape && dynamic_cast<const Sphere*>(b->shape.get())) ++c.second;
		}
	}
	for (const auto& m : masks)
		if (m.second.first > 1 && m.second.second > 0) {
			std::ostringstream o;
			o << "SphereContactLoop: " << m.second.first << " bodies (" << m.second.second << " of them spheres) share groupMask " << m.first
			  << ", which has a bit of the particles' mask " << mask
			  << ": the collider would skip their contacts with each other; give them masks that differ or have no bit of " << mask;
			throw std::invalid_argument(o.str());
		}
	if (collider->avoidSelfInteractionMask != 0 && collider->avoidSelfInteractionMask != mask) {
		std::ostringstream o;
		o << "SphereContactLoop: the collider's avoidSelfInteractionMask is already " << collider->avoidSelfInteractionMask;
		throw std::invalid_argument(o.str());
	}
	collider->avoidSelfInteractionMask = mask;
	maskUsed                           = mask;
	particleCount                      = int(particleIds.size());
	bodiesSeen                         = scene->bodies->size();
	pos.resize(particleIds.size());
	vel.resize(particleIds.size());
	angVel.resize(particleIds.size());
	importGenericContacts();
	ready = true;
}

// Contacts the generic path made between particles (a run started without this engine, a scene
// loaded from such a run): their state is parked for rebuild() and the interactions leave the container.
void SphereContactLoop::importGenericContacts()
{
	std::vector<std::pair<Body::id_t, Body::id_t>> drop;
	for (const auto& I : *scene->interactions) {
		const int a = I->getId1() < (int)localOf.size() ? localOf[I->getId1()] : -1;
		const int b = I->getId2() < (int)localOf.size() ? localOf[I->getId2()] : -1;
		if (a < 0 || b < 0) continue;
		drop.emplace_back(I->getId1(), I->getId2());
		const auto* phys = dynamic_cast<const ElastoPlasticAdhesivePhys*>(I->phys.get());
		const auto* geom = dynamic_cast<const ScGeom*>(I->geom.get());
		if (!I->isReal() || !phys || !geom || !phys->started) continue;
		const Body::id_t id1 = std::min(I->getId1(), I->getId2()), id2 = std::max(I->getId1(), I->getId2());
		const bool       same = I->getId1() == id1; // else the vectors on "body 2" point the other way
		Parked           q;
		q.v.shearForce            = same ? phys->shearForce : Vector3r(-phys->shearForce);
		q.v.ks                    = phys->ks;
		q.v.yielded               = phys->yielded;
		q.v.maxOverlap            = phys->maxOverlap;
		q.v.maxContactRadius      = phys->maxContactRadius;
		q.v.residualOverlap       = phys->residualOverlap;
		q.v.plasticDissipation    = phys->plasticDissipation;
		q.v.adhesionWork          = phys->adhesionWork;
		q.v.frictionDissipation   = phys->frictionDissipation;
		q.v.prevOverlap           = phys->prevOverlap;
		q.v.prevAdhesionForce     = phys->prevAdhesionForce;
		q.v.overlap               = phys->overlap;
		q.v.contactRadius         = phys->contactRadius;
		q.v.branch                = phys->branch;
		q.v.normalForceNoAdhesion = phys->normalForceNoAdhesion;
		q.v.adhesionForce         = phys->adhesionForce;
		q.v.kn                    = phys->kn;
		q.v.elasticEnergy         = phys->elasticEnergy;
		q.v.normalForce           = phys->normalForce.dot(geom->normal);
		q.normal                  = same ? geom->normal : Vector3r(-geom->normal);
		q.contactPoint            = geom->contactPoint;
		q.active                  = true;
		q.bulkForce               = phys->bulkForce;
		q.bulkStiffness           = phys->bulkStiffness;
		q.body1                   = Body::byId(id1, scene);
		q.body2                   = Body::byId(id2, scene);
		parked[key(id1, id2)]     = q;
	}
	for (const auto& d : drop)
		scene->interactions->erase(d.first, d.second, -1);
	// the separated histories of particle pairs kept by the generic law
	for (const auto& p : law->separatedContacts()) {
		if (p->id1 < 0 || p->id2 < 0 || p->id1 >= (int)localOf.size() || p->id2 >= (int)localOf.size()) continue;
		if (localOf[p->id1] < 0 || localOf[p->id2] < 0 || parked.count(key(p->id1, p->id2))) continue;
		Parked q;
		q.v.yielded             = p->yielded;
		q.v.maxOverlap          = p->maxOverlap;
		q.v.maxContactRadius    = p->maxContactRadius;
		q.v.residualOverlap     = p->residualOverlap;
		q.v.plasticDissipation  = p->plasticDissipation;
		q.v.adhesionWork        = p->adhesionWork;
		q.v.frictionDissipation = p->frictionDissipation;
		q.body1                 = Body::byId(p->id1, scene);
		q.body2                 = Body::byId(p->id2, scene);
		parked[key(p->id1, p->id2)] = q;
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
		q.v            = pairRecords[k].v;
		q.normal       = pairRecords[k].normal;
		q.contactPoint = pairRecords[k].contactPoint;
		q.active       = p.active;
		q.bulkForce     = pairRecords[k].bulkForce;
		q.bulkStiffness = pairRecords[k].bulkStiffness;
		q.body1        = particleRefs[p.a];
		q.body2        = particleRefs[p.b];
		parked[key(p.id1, p.id2)] = q;
	}
	pairList.clear();
	pairRecords.clear();
	posAtBuild.clear();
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
	for (const auto& ab : found) {
		Pair p { particleIds[ab.first], particleIds[ab.second], ab.first, ab.second, false, false, true, 0 };
		const long long kk = key(p.id1, p.id2);
		const auto      o  = old.find(kk);
		if (o != old.end()) {
			const Pair& q = pairList[o->second];
			p.active = q.active;
			p.hasHistory = q.hasHistory;
			p.valid = q.valid;
			p.frictionModel = q.frictionModel;
			newPairs.push_back(p);
			newRecords.push_back(pairRecords[o->second]);
			kept[o->second] = 1;
			continue;
		}
		Record     r;
		const auto pk = parked.find(kk);
		if (pk != parked.end()) {
			if (isCurrent(pk->second)) {
				r.v            = pk->second.v;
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
	}
	// pairs that left the list keep their history, bound to their bodies
	for (size_t k = 0; k < pairList.size(); ++k) {
		if (kept[k] || !pairList[k].hasHistory) continue;
		Parked q;
		q.v     = pairRecords[k].v;
		q.body1 = particleRefs[pairList[k].a];
		q.body2 = particleRefs[pairList[k].b];
		parked[key(pairList[k].id1, pairList[k].id2)] = q;
	}
	pairList.swap(newPairs);
	pairRecords.swap(newRecords);
	// constants of the contacts carried in (the others get theirs when they start)
	for (size_t k : needConstants)
		setConstants(k);
	// parked contacts whose pair is no longer near (a body was erased or replaced) and dead histories go
	for (auto it = parked.begin(); it != parked.end();)
		if (it->second.active || !isCurrent(it->second)) it = parked.erase(it);
		else ++it;
	posAtBuild = pos;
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
	if (p.valid) pairRecords[k].k = phys->constants();
}

// ------------------------------------------------------------------ per step
bool SphereContactLoop::gather()
{
	if (scene->bodies->size() != bodiesSeen) return false;
	const auto& bodies = *scene->bodies;
	for (size_t i = 0; i < particleIds.size(); ++i) {
		const shared_ptr<Body>& b = bodies[particleIds[i]];
		if (!b || b.get() != particleBodies[i]) return false;
		const State& s = *b->state;
		pos[i]         = s.pos;
		vel[i]         = s.vel;
		angVel[i]      = s.angVel;
		if (static_cast<const Sphere*>(b->shape.get())->radius != radius[i]) return false;
	}
	return true;
}

bool SphereContactLoop::needsRebuild() const
{
	if (posAtBuild.size() != pos.size()) return true;
	const Real limit2 = 0.25 * skinUsed * skinUsed;
	for (size_t i = 0; i < pos.size(); ++i)
		if ((pos[i] - posAtBuild[i]).squaredNorm() > limit2) return true;
	return false;
}

void SphereContactLoop::energyIds()
{
	EnergyTracker& e      = *scene->energy;
	auto           lookup = [&](const std::string& name, int& ix, bool reset) {
                const auto f = e.names.find(name);
                if (f != e.names.end()) ix = f->second;
                else {
                        ix = -1;
                        e.findId(name, ix, reset);
                }
	};
	lookup(elasticStoredName, elasticIx, true);
	lookup(plasticDissipationName, plasticIx, false);
	lookup(adhesionWorkName, adhesionIx, false);
	lookup(frictionDissipationName, frictionIx, false);
}

void SphereContactLoop::newContact(size_t k)
{
	Pair&   p = pairList[k];
	Record& r = pairRecords[k];
	setConstants(k);
	// a new contact of the pair resumes its history; the rest starts afresh (a new Phys on the generic path)
	Variables fresh;
	if (p.hasHistory) {
		fresh.yielded             = r.v.yielded;
		fresh.maxOverlap          = r.v.maxOverlap;
		fresh.maxContactRadius    = r.v.maxContactRadius;
		fresh.residualOverlap     = r.v.residualOverlap;
		fresh.plasticDissipation  = r.v.plasticDissipation;
		fresh.adhesionWork        = r.v.adhesionWork;
		fresh.frictionDissipation = r.v.frictionDissipation;
	}
	r.v          = fresh;
	r.bulkForce = r.bulkStiffness = 0; // a new Phys on the generic path
	p.hasHistory = true;
}

void SphereContactLoop::action()
{
	if (!ready || restorePending) {
		setUp();
		if (restorePending) restoreSaved();
	}
	if (!gather()) { // a particle was added, erased, replaced or resized
		setUp();
		gather();
	}
	if (needsRebuild()) rebuild();

	const Real dt                  = scene->dt;
	const bool track               = scene->trackEnergy;
	const bool keepSeparated       = law->keepSeparated;
	const Real slidingStopFraction = law->slidingStopFraction;
	if (track) energyIds();
	const int    nThreads = std::max(1, std::min(threadCount(), int(pairList.size() / 256) + 1));
	const size_t nP       = particleIds.size();
	threadForce.resize(nThreads);
	threadTorque.resize(nThreads);
	std::vector<Real> eElastic(nThreads, 0), ePlastic(nThreads, 0), eAdhesion(nThreads, 0), eFriction(nThreads, 0);
	std::vector<int>  contactsOf(nThreads, 0);
	const long        nPairs = long(pairList.size());

#ifdef YADE_OPENMP
#pragma omp parallel num_threads(nThreads)
#endif
	{
#ifdef YADE_OPENMP
		const int t = omp_get_thread_num();
#else
		const int t = 0;
#endif
		std::vector<Vector3r>& F = threadForce[t];
		std::vector<Vector3r>& T = threadTorque[t];
		F.assign(nP, Vector3r::Zero());
		T.assign(nP, Vector3r::Zero());
		// contiguous blocks of the Morton-ordered pairs: each thread a region of the packing
		const long k0 = nPairs * t / nThreads, k1 = nPairs * (t + 1) / nThreads;
		Real       sElastic = 0, sPlastic = 0, sAdhesion = 0, sFriction = 0;
		int        contacts = 0;
		for (long k = k0; k < k1; ++k) {
			Pair&          p  = pairList[k];
			const int      a = p.a, b = p.b;
			const Vector3r d  = pos[b] - pos[a];
			const Real     ra = radius[a], rb = radius[b];
			bool           isNew = false;
			if (!p.active) { // Ig2_Sphere_Sphere_ScGeom: no geometry while the spheres do not touch
				const Real touch = ra + rb;
				if (touch * touch - d.squaredNorm() < 0) continue;
				isNew = true;
			}
			Record&        r    = pairRecords[k];
			const Real     norm = d.norm();
			const Vector3r n    = d / norm;
			const Real     h    = ra + rb - norm;
			r.contactPoint      = pos[a] + (ra - 0.5 * h) * n;
			Vector3r orthonormalAxis = Vector3r::Zero(), twistAxis = Vector3r::Zero();
			if (!isNew) { // ScGeom::precompute
				orthonormalAxis  = r.normal.cross(n);
				const Real angle = dt * 0.5 * r.normal.dot(angVel[a] + angVel[b]);
				twistAxis        = angle * r.normal;
			}
			r.normal = n;
			if (isNew) {
#ifdef YADE_OPENMP
#pragma omp critical(SphereContactLoopNewContact)
#endif
				newContact(k);
				p.active = true;
			}
			++contacts;
			if (!p.valid) continue; // the Ip2 reported the invalid parameter; apply nothing
			if (!std::isfinite(h)) {
				std::ostringstream o;
				o << "ElastoPlasticAdhesive: non-finite overlap h=" << h << " between bodies " << particleIds[a] << " and " << particleIds[b]
				  << " at iteration " << scene->iter;
				ElastoPlasticAdhesiveFaultCheck::report(o.str());
				r.v.normalForce = 0;
				r.v.shearForce  = Vector3r::Zero();
				continue;
			}
			// the tangential displacement of the contact points over the step (the Law2's contactPointShear)
			const Vector3r c1 = r.contactPoint - pos[a];
			const Vector3r c2 = r.contactPoint - pos[b];
			Vector3r       vt = (vel[b] + angVel[b].cross(c2)) - (vel[a] + angVel[a].cross(c1));
			vt -= n.dot(vt) * n;
			const Vector3r du = vt * dt;
			Vector3r       FtRotated(r.v.shearForce);
			rotateShear(FtRotated, orthonormalAxis, twistAxis);
			epa::StepEnergies<Real> e;
			const auto              inverseMass = [&]() {
                                const auto& bodies = *scene->bodies;
                                return epa::inverseTangentialMass(*bodies[particleIds[a]], r.contactPoint, scene)
                                        + epa::inverseTangentialMass(*bodies[particleIds[b]], r.contactPoint, scene);
			};
			const epa::StepStatus status = epa::advanceContact(
			        r.k, r.v, e, h, FtRotated, du, r.bulkForce, p.frictionModel, dt, slidingStopFraction, keepSeparated, track, inverseMass);
			if (status == epa::StepStatus::NonFiniteForce) {
				std::ostringstream o;
				o << "ElastoPlasticAdhesive: non-finite normal force between bodies " << particleIds[a] << " and " << particleIds[b] << " (h=" << h
				  << " m) at iteration " << scene->iter;
				ElastoPlasticAdhesiveFaultCheck::report(o.str());
				r.v.normalForce = 0;
				r.v.shearForce  = Vector3r::Zero();
				continue;
			}
			if (track) {
				if (status == epa::StepStatus::Closed) {
					sElastic += e.elastic;
					sPlastic += e.plastic;
				}
				sAdhesion += e.adhesion;
				sFriction += e.friction;
			}
			if (status == epa::StepStatus::Opened) {
				p.active = false; // the history stays in the record
				--contacts;
				continue;
			}
			// LawFunctor::applyForceAtContactPoint, into this thread's buffer
			const Vector3r f = -(r.v.normalForce * n) - r.v.shearForce;
			F[a] += f;
			T[a] += (r.contactPoint - pos[a]).cross(f);
			F[b] += -f;
			T[b] += -(r.contactPoint - pos[b]).cross(f);
		}
		eElastic[t]   = sElastic;
		ePlastic[t]   = sPlastic;
		eAdhesion[t]  = sAdhesion;
		eFriction[t]  = sFriction;
		contactsOf[t] = contacts;
#ifdef YADE_OPENMP
#pragma omp barrier
#pragma omp for schedule(static)
#endif
		for (long i = 0; i < long(nP); ++i) {
			Vector3r f = threadForce[0][i], m = threadTorque[0][i];
			for (int u = 1; u < nThreads; ++u) {
				f += threadForce[u][i];
				m += threadTorque[u][i];
			}
			scene->forces.addForce(particleIds[i], f);
			scene->forces.addTorque(particleIds[i], m);
		}
	}
	contactCount = 0;
	for (int t = 0; t < nThreads; ++t)
		contactCount += contactsOf[t];
	if (track) {
		Real sE = 0, sP = 0, sA = 0, sF = 0;
		for (int t = 0; t < nThreads; ++t) {
			sE += eElastic[t];
			sP += ePlastic[t];
			sA += eAdhesion[t];
			sF += eFriction[t];
		}
		scene->energy->add(sE, elasticStoredName, elasticIx, /*reset every step*/ true);
		if (sP != 0) scene->energy->add(sP, plasticDissipationName, plasticIx, false);
		if (sA != 0) scene->energy->add(sA, adhesionWorkName, adhesionIx, false);
		if (sF != 0) scene->energy->add(sF, frictionDissipationName, frictionIx, false);
	}
}

// ------------------------------------------------------------------ O.save / O.load
// The pair list is saved in its order with the positions of the last build, so that a loaded scene
// continues with the same pairs, the same summation order and the same rebuild steps: identically.
void SphereContactLoop::preSave(SphereContactLoop&)
{
	savedPairs.clear();
	savedRecords.clear();
	savedSeparated.clear();
	savedBuild.clear();
	if (!ready) return;
	savedBuild.push_back(skinUsed);
	for (size_t i = 0; i < posAtBuild.size() && i < particleIds.size(); ++i) {
		savedBuild.push_back(Real(particleIds[i]));
		for (int d = 0; d < 3; ++d)
			savedBuild.push_back(posAtBuild[i][d]);
	}
	for (size_t k = 0; k < pairList.size(); ++k) {
		const Pair& p = pairList[k];
		savedPairs.insert(savedPairs.end(), { p.id1, p.id2, int(p.active) | int(p.hasHistory) << 1, p.frictionModel });
		const Record& r = pairRecords[k];
		for (int d = 0; d < 3; ++d)
			savedRecords.push_back(r.normal[d]);
		for (int d = 0; d < 3; ++d)
			savedRecords.push_back(r.contactPoint[d]);
		savedRecords.push_back(r.bulkForce);
		savedRecords.push_back(r.bulkStiffness);
		pack(savedRecords, r.v);
	}
	for (const auto& q : parked) {
		if (q.second.active || !isCurrent(q.second)) continue;
		savedSeparated.push_back(int(q.first >> 32));
		savedSeparated.push_back(int(q.first & 0xffffffff));
		pack(savedRecords, q.second.v);
	}
}

void SphereContactLoop::postLoad(SphereContactLoop&)
{
	restorePending = !savedBuild.empty();
	ready          = false;
}

void SphereContactLoop::restoreSaved()
{
	restorePending = false;
	const size_t nSaved = savedPairs.size() / 4;
	if (savedRecords.size() != nSaved * (8 + variableReals) + savedSeparated.size() / 2 * variableReals || savedBuild.empty())
		throw std::runtime_error("SphereContactLoop: the saved contact state is inconsistent (a damaged file?)");
	auto localIndex = [&](long id) { return (id >= 0 && id < (long)localOf.size()) ? localOf[id] : -1; };
	skinUsed        = savedBuild[0];
	posAtBuild.assign(particleIds.size(), Vector3r::Zero());
	size_t seen = 0;
	for (size_t j = 1; j + 3 < savedBuild.size(); j += 4) {
		const int i = localIndex(long(savedBuild[j]));
		if (i < 0) continue;
		posAtBuild[i] = Vector3r(savedBuild[j + 1], savedBuild[j + 2], savedBuild[j + 3]);
		++seen;
	}
	if (seen != particleIds.size()) posAtBuild.clear(); // the particles changed: rebuild at once
	pairList.clear();
	pairRecords.clear();
	const Real* q = savedRecords.data();
	for (size_t k = 0; k < nSaved; ++k) {
		const int* s = &savedPairs[4 * k];
		Record     r;
		for (int d = 0; d < 3; ++d)
			r.normal[d] = *q++;
		for (int d = 0; d < 3; ++d)
			r.contactPoint[d] = *q++;
		r.bulkForce     = *q++;
		r.bulkStiffness = *q++;
		q               = unpack(q, r.v);
		const int a = localIndex(s[0]), b = localIndex(s[1]);
		if (a < 0 || b < 0) {
			posAtBuild.clear();
			continue;
		}
		pairList.push_back({ s[0], s[1], a, b, bool(s[2] & 1), bool(s[2] & 2), true, s[3] });
		pairRecords.push_back(r);
		if (pairList.back().active) setConstants(pairList.size() - 1);
	}
	for (size_t j = 0; j + 1 < savedSeparated.size(); j += 2) {
		Parked p;
		q       = unpack(q, p.v);
		p.body1 = Body::byId(savedSeparated[j], scene);
		p.body2 = Body::byId(savedSeparated[j + 1], scene);
		parked[key(savedSeparated[j], savedSeparated[j + 1])] = p;
	}
	pairCount = int(pairList.size());
	savedPairs.clear();
	savedRecords.clear();
	savedSeparated.clear();
	savedBuild.clear();
}

// ------------------------------------------------------------------ reading
boost::python::dict SphereContactLoop::contacts() const
{
	namespace py = boost::python;
	py::list id1, id2, overlap, normal, contactPoint, normalForce, shearForce, contactRadius, branch, yielded, maxOverlap, kn, ks, elastic, bulk;
	for (size_t k = 0; k < pairList.size(); ++k) {
		const Pair& p = pairList[k];
		if (!p.active) continue;
		const Record& r = pairRecords[k];
		id1.append(p.id1);
		id2.append(p.id2);
		overlap.append(r.v.overlap);
		normal.append(r.normal);
		contactPoint.append(r.contactPoint);
		normalForce.append(Vector3r(r.v.normalForce * r.normal));
		shearForce.append(r.v.shearForce);
		contactRadius.append(r.v.contactRadius);
		branch.append(r.v.branch);
		yielded.append(r.v.yielded);
		maxOverlap.append(r.v.maxOverlap);
		kn.append(r.v.kn);
		ks.append(r.v.ks);
		elastic.append(r.v.elasticEnergy);
		bulk.append(r.bulkForce);
	}
	py::dict d;
	d["id1"]           = id1;
	d["id2"]           = id2;
	d["overlap"]       = overlap;
	d["normal"]        = normal;
	d["contactPoint"]  = contactPoint;
	d["normalForce"]   = normalForce;
	d["shearForce"]    = shearForce;
	d["contactRadius"] = contactRadius;
	d["branch"]        = branch;
	d["yielded"]       = yielded;
	d["maxOverlap"]    = maxOverlap;
	d["kn"]            = kn;
	d["ks"]            = ks;
	d["elasticEnergy"] = elastic;
	d["bulkForce"]     = bulk;
	return d;
}

} // namespace yade
