/*************************************************************************
*  yade_ext — SphereContactLoop: the step (see the .hpp; its set-up in  *
*  SphereContactLoopSetUp.cpp, the pair list in ...Pairs.cpp, O.save/   *
*  O.load and reading in SphereContactLoopSaved.cpp)                    *
*************************************************************************/
#include "SphereContactLoop.hpp"
#include "ElastoPlasticAdhesive.hpp"
#include "EnergySlots.hpp"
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

	//! Threads for a loop of n items: 1 + n / perThread, at most the available ones (below perThread items
	//! one thread: a parallel region costs more than its work there).
	int threadsFor(size_t n, size_t perThread) { return std::max(1, std::min(threadCount(), int(n / perThread) + 1)); }

	/*! epa::advanceContact's variables on a record: the carried ones are the record's own (references: the
	    step reads and writes them in place, nothing is copied in or out), the step's outputs live here, are
	    read by lawStep and dropped (variables() recomputes them for readers). */
	struct RecordStep {
		Vector3r& shearForce;
		Real&     ks;
		bool&     yielded;
		Real &    maxOverlap, &maxContactRadius, &residualOverlap, &plasticDissipation, &adhesionWork, &frictionDissipation, &prevOverlap,
		        &prevAdhesionForce, &elasticEnergy;
		Real overlap = 0, contactRadius = 0;
		int  branch                = 0;
		Real normalForceNoAdhesion = 0, adhesionForce = 0, kn = 0, normalForce = 0;
	};
	inline RecordStep stepOn(SphereContactLoop::Record& r)
	{
		return RecordStep { r.shearForce,         r.ks,          r.yielded,           r.maxOverlap,        r.maxContactRadius, r.residualOverlap,
			            r.plasticDissipation, r.adhesionWork, r.frictionDissipation, r.prevOverlap,       r.prevAdhesionForce, r.elasticEnergy };
	}

	//! Ask for the cache lines of a pair's record (read and written by its step).
	template <class Record> inline void fetchRecord(const Record& r)
	{
		const char* p = reinterpret_cast<const char*>(&r);
		for (size_t o = 0; o < sizeof(Record); o += 64)
			__builtin_prefetch(p + o, 1);
	}

} // namespace

const SphereContactLoop* SphereContactLoop::of(const Scene& scene)
{
	for (const auto& e : scene.engines)
		if (const auto* l = dynamic_cast<const SphereContactLoop*>(e.get())) return l->ready ? l : nullptr;
	return nullptr;
}

// ------------------------------------------------------------------ per step
// The particles' state, read through each Body (mostly cache misses on the Body and its State): in
// threads only for a large scene. At 3000 particles the serial gather took 43-93 us of the 2-thread step
// against 103-119 us in two threads (session 23, one process alternating both): under bin/yade's passive
// waits a parallel region costs 40-60 us to wake and join the other thread, and the other core's reads
// of what this one wrote are cache-to-cache transfers. gatherPerThread (8192) is an estimate, not a
// measurement: at 15-30 ns per particle serial, half the gather of 16 384 particles saves more than the region costs.
bool SphereContactLoop::gather()
{
	if (scene->bodies->size() != bodiesSeen) return false;
	const auto& bodies = *scene->bodies;
	const long  n      = long(nParticles);
	bool        same   = true;
	if (gatherPerThread < 1) throw std::invalid_argument("SphereContactLoop.gatherPerThread=" + std::to_string(gatherPerThread) + " must be >= 1");
	const int nt = threadsFor(nParticles, size_t(gatherPerThread));
#ifdef YADE_OPENMP
#pragma omp parallel for schedule(static) num_threads(nt) if (nt > 1) reduction(&& : same)
#endif
	for (long i = 0; i < n; ++i) {
		const shared_ptr<Body>& b = bodies[localIds[i]];
		if (!b || b.get() != localBodies[i] || static_cast<const Sphere*>(b->shape.get())->radius != radius[i]) {
			same = false; // set up again: the state of the others is gathered then
			continue;
		}
		const State& s = *b->state;
		pos[i]         = s.pos;
		vel[i]         = s.vel;
		angVel[i]      = s.angVel;
		material[i]    = b->material.get();
	}
	if (!(same && gatherTools())) return false;
	gatheredAt = scene->iter;
	return true;
}

bool SphereContactLoop::needsRebuild() const
{
	if (posAtBuild.size() != pos.size()) return true;
	const Real limit2 = 0.25 * skinUsed * skinUsed;
	for (size_t i = 0; i < pos.size(); ++i)
		if ((pos[i] - posAtBuild[i]).squaredNorm() > limit2) return true;
	return toolsMoved();
}

// ------------------------------------------------------------------ the records
// the size the docs and bench_contact_loop's bandwidth floor quote (double precision; Pair in 24 bytes
// with its flags in the padding)
static_assert(sizeof(Real) != 8 || sizeof(SphereContactLoop::Record) == 184, "SphereContactLoop::Record is documented as 184 bytes");
static_assert(sizeof(Real) != 8 || sizeof(SphereContactLoop::Pair) == 24, "SphereContactLoop::Pair is documented as 24 bytes");
SphereContactLoop::Variables SphereContactLoop::Record::carried() const
{
	Variables v;
	epa::copyCarried(v, *this);
	v.overlap = prevOverlap;
	return v;
}

void SphereContactLoop::Record::carry(const Variables& v) { epa::copyCarried(*this, v); }

SphereContactLoop::Variables SphereContactLoop::variables(size_t k) const
{
	const Pair&   p = pairList[k];
	const Record& r = pairRecords[k];
	Variables     v = r.carried();
	if (!p.active || !p.valid || r.materials < 0) return v;
	epa::lastStepOutputs(pairConstants(r), v);
	if (p.faulted) v.normalForce = 0; // as lawStep applied it
	return v;
}

void SphereContactLoop::energyIds() { epa::lookUpLawEnergySlots(*scene->energy, elasticIx, plasticIx, adhesionIx, frictionIx); }

void SphereContactLoop::newContact(size_t k)
{
	Pair&   p = pairList[k];
	Record& r = pairRecords[k];
	setConstants(k);
	// a new contact of the pair resumes its history; the rest starts afresh (a new Phys on the generic path)
	r.carry(p.hasHistory ? epa::keptHistory(r.carried()) : Variables());
	r.bulkForce = r.bulkStiffness = 0; // a new Phys on the generic path
	p.hasHistory = true;
	p.faulted    = false;
}

// ScGeom::precompute's rotation of the contact's frame, then the Law2's work on pair k (its go()).
void SphereContactLoop::lawStep(size_t k, bool isNew, Real h, const Vector3r& n, const Vector3r& contactPoint, const PairMotion& m, ThreadSums& s)
{
	Pair&    p = pairList[k];
	Record&  r = pairRecords[k];
	Vector3r orthonormalAxis = Vector3r::Zero(), twistAxis = Vector3r::Zero();
	if (!isNew) { // ScGeom::precompute
		orthonormalAxis  = r.normal.cross(n);
		const Real angle = step.dt * 0.5 * r.normal.dot(*m.w1 + *m.w2);
		twistAxis        = angle * r.normal;
	}
	r.normal       = n;
	r.contactPoint = contactPoint;
	if (isNew) {
#ifdef YADE_OPENMP
#pragma omp critical(SphereContactLoopNewContact)
#endif
		newContact(k);
		p.active = true;
	}
	++s.contacts;
	if (!p.valid) return; // the Ip2 reported the invalid parameter; apply nothing
	if (!std::isfinite(h)) {
		std::ostringstream o;
		o << "ElastoPlasticAdhesive: non-finite overlap h=" << h << " between bodies " << p.id1 << " and " << p.id2 << " at iteration " << scene->iter;
		ElastoPlasticAdhesiveFaultCheck::report(o.str());
		r.shearForce = Vector3r::Zero();
		p.faulted    = true;
		return;
	}
	// the step works on the record's carried variables in place; its outputs stay here (variables() recomputes them)
	RecordStep v = stepOn(r);
	// the tangential displacement of the contact points over the step (the Law2's contactPointShear)
	const Vector3r c1 = r.contactPoint - *m.x1;
	const Vector3r c2 = r.contactPoint - *m.x2;
	Vector3r       vt = (*m.v2 + m.w2->cross(c2)) - (*m.v1 + m.w1->cross(c1));
	vt -= n.dot(vt) * n;
	const Vector3r du = vt * step.dt;
	Vector3r       FtRotated(v.shearForce);
	rotateShear(FtRotated, orthonormalAxis, twistAxis);
	epa::StepEnergies<Real> e;
	const auto              inverseMass = [&]() {
                const auto& bodies = *scene->bodies;
                return epa::inverseTangentialMass(*bodies[p.id1], r.contactPoint, scene) + epa::inverseTangentialMass(*bodies[p.id2], r.contactPoint, scene);
	};
	const epa::PairConstants<Real> kc     = pairConstants(r);
	const epa::StepStatus          status = epa::advanceContact(
                kc, v, e, h, FtRotated, du, r.bulkForce, p.frictionModel, step.dt, step.slidingStopFraction, step.keepSeparated, step.track, inverseMass);
	if (status == epa::StepStatus::NonFiniteForce) {
		std::ostringstream o;
		o << "ElastoPlasticAdhesive: non-finite normal force between bodies " << p.id1 << " and " << p.id2 << " (h=" << h << " m) at iteration "
		  << scene->iter;
		ElastoPlasticAdhesiveFaultCheck::report(o.str());
		r.shearForce = Vector3r::Zero(); // the history as before the step (advanceContact changed nothing)
		p.faulted    = true;
		return;
	}
	if (p.faulted) p.faulted = false; // (written only then: the pair list is only read in a step)
	if (step.track) {
		if (status == epa::StepStatus::Closed) {
			s.elastic += e.elastic;
			s.plastic += e.plastic;
		}
		s.adhesion += e.adhesion;
		s.friction += e.friction;
	}
	if (status == epa::StepStatus::Opened) {
		p.active = false; // the history stays in the record
		if (s.bulkOut) r.bulkForce = r.bulkStiffness = 0;
		--s.contacts;
		return;
	}
	if (s.bulkOut) { // BulkResponse sets them for the contacts with a bulk side (this step's friction has used them)
		s.bulkOut->push_back({ long(k), p.id1, p.id2, h, v.contactRadius, n });
		r.bulkForce = r.bulkStiffness = 0;
	}
	// LawFunctor::applyForceAtContactPoint, into this thread's buffer
	const Vector3r f = -(v.normalForce * n) - v.shearForce;
	auto&          F = *s.F;
	auto&          T = *s.T;
	F[p.a] += f;
	T[p.a] += (r.contactPoint - *m.x1).cross(f);
	F[p.b] += -f;
	T[p.b] += -(r.contactPoint - *m.x2).cross(f);
}

// Ig2_Sphere_Sphere_ScGeom's geometry of a particle pair
void SphereContactLoop::stepParticlePair(size_t k, ThreadSums& s)
{
	const Pair&    p = pairList[k];
	const int      a = p.a, b = p.b;
	const Vector3r d = pos[b] - pos[a];
	const Real     ra = radius[a], rb = radius[b];
	bool           isNew = false;
	if (!p.active) { // Ig2_Sphere_Sphere_ScGeom: no geometry while the spheres do not touch
		const Real touch = ra + rb;
		if (touch * touch - d.squaredNorm() < 0) return;
		isNew = true;
	}
	const Real     norm = d.norm();
	const Vector3r n    = d / norm;
	const Real     h    = ra + rb - norm;
	lawStep(k, isNew, h, n, pos[a] + (ra - 0.5 * h) * n, PairMotion { &pos[a], &vel[a], &angVel[a], &pos[b], &vel[b], &angVel[b] }, s);
}

void SphereContactLoop::action()
{
	timingDeltas->start(); // O.timingEnabled: where the step goes (the engine's timingDeltas)
	takeBackMirrors();     // the contacts read since the last step leave the container
	if (!ready || restorePending) {
		try {
			setUp();
		} catch (const SceneNotSupported& e) {
			if (!automatic || ready) throw;
			// contact_loop='auto': the generic path takes every contact, this engine does nothing from now on
			genericBecause = e.what();
			dead           = true;
			LOG_INFO("SphereContactLoop (automatic): the generic InteractionLoop takes every contact: " << genericBecause);
			return;
		}
		if (restorePending) restoreSaved();
	}
	if (toolsBoundForSave) holdToolsAgain();
	if (!gather()) { // a particle or a tool was added, erased, replaced or resized
		setUp();
		gather();
	}
	timingDeltas->checkpoint("gather");
	if (needsRebuild()) rebuild();
	timingDeltas->checkpoint("neighbour list");

	step.dt                  = scene->dt;
	step.track               = scene->trackEnergy;
	step.keepSeparated       = law->keepSeparated;
	step.slidingStopFraction = law->slidingStopFraction;
	if (step.track) energyIds();
	// a contact of a new pair of materials adds to materialConstants inside the threads' loop (in a critical
	// section): without reallocation, so that the other thread's reads of it stay valid
	materialConstants.reserve(materialConstants.size() + 64);
	const int    nThreads = threadsFor(pairList.size(), 256);
	const size_t nLocal   = localIds.size();
	threadForce.resize(nThreads);
	threadTorque.resize(nThreads);
	const bool recordBulk = bulkArmedAt + 1 == scene->iter;
	if (recordBulk) bulkEntries.resize(nThreads);
	bulkRecordedAt = -2;
	std::vector<ThreadSums> sums(nThreads);
	const long              nSphere = long(firstToolPair), nTool = long(pairList.size() - firstToolPair);
	// the body forces go straight into the container's summed forces (addForceUnsynced), not into a thread's
	// buffer: after ForceResetter the container is synced, and stays so unless another engine adds a force,
	// so NewtonIntegrator's sync() has nothing to sum (it was a parallel region of its own: 69-85 us of a
	// 2-thread dense step, 16-40 us with one). Its size must cover our bodies first. The same sums to the
	// bit: a body's force was 0 + this sum in one buffer, and the later contributions add after it as before.
	if (nLocal > 0) {
		scene->forces.addMaxId(std::max(nParticles > 0 ? localIds[nParticles - 1] : Body::id_t(0), localIds.back()));
		scene->forces.syncSizesOfContainers();
	}

#ifdef YADE_OPENMP
#pragma omp parallel num_threads(nThreads)
#endif
	{
#ifdef YADE_OPENMP
		const int t = omp_get_thread_num();
#else
		const int t = 0;
#endif
		ThreadSums s; // on this thread's stack: sums[t] side by side would share cache lines at every contact
		s.F           = &threadForce[t];
		s.T           = &threadTorque[t];
		s.F->assign(nLocal, Vector3r::Zero());
		s.T->assign(nLocal, Vector3r::Zero());
		s.bulkOut = recordBulk ? &bulkEntries[t] : nullptr;
		if (s.bulkOut) s.bulkOut->clear();
		// contiguous blocks of the Morton-ordered pairs: each thread a region of the packing; then of the tool pairs
		const long ahead = std::max(0, prefetchDistance);
		for (long k = nSphere * t / nThreads, k1 = nSphere * (t + 1) / nThreads; k < k1; ++k) {
			// the record of a contact a few pairs ahead (its first touch was 15 % of lawStep's samples)
			if (ahead > 0 && k + ahead < k1 && pairList[k + ahead].active) fetchRecord(pairRecords[k + ahead]);
			stepParticlePair(size_t(k), s);
		}
		for (long k = nTool * t / nThreads, k1 = nTool * (t + 1) / nThreads; k < k1; ++k)
			stepToolPair(size_t(nSphere + k), s);
		sums[t] = s;
#ifdef YADE_OPENMP
#pragma omp barrier
#endif
		if (t == 0) timingDeltas->checkpoint("contacts");
#ifdef YADE_OPENMP
		// nowait: the region's end is the barrier (a second one cost the step 40-80 us with 2 threads under
		// passive waits, the thread that finished first asleep in it and woken again)
#pragma omp for schedule(static) nowait
#endif
		for (long i = 0; i < long(nLocal); ++i) {
			Vector3r f = threadForce[0][i], m = threadTorque[0][i];
			for (int u = 1; u < nThreads; ++u) {
				f += threadForce[u][i];
				m += threadTorque[u][i];
			}
			scene->forces.addForceUnsynced(localIds[i], f); // each thread its own bodies (ids ascending: no shared lines but at the ends)
			scene->forces.addTorqueUnsynced(localIds[i], m);
		}
	}
	timingDeltas->checkpoint("body forces");
	contactCount = 0;
	for (int t = 0; t < nThreads; ++t)
		contactCount += sums[t].contacts;
	if (recordBulk) bulkRecordedAt = scene->iter; // bulkEntries: this step's threads' blocks, in pair order
	if (step.track) {
		Real sE = 0, sP = 0, sA = 0, sF = 0;
		for (int t = 0; t < nThreads; ++t) {
			sE += sums[t].elastic;
			sP += sums[t].plastic;
			sA += sums[t].adhesion;
			sF += sums[t].friction;
		}
		scene->energy->add(sE, epa::elasticStoredName(), elasticIx, /*reset every step*/ true);
		if (sP != 0) scene->energy->add(sP, epa::plasticDissipationName(), plasticIx, false);
		if (sA != 0) scene->energy->add(sA, epa::adhesionWorkName(), adhesionIx, false);
		if (sF != 0) scene->energy->add(sF, epa::frictionDissipationName(), frictionIx, false);
	}
}

} // namespace yade
