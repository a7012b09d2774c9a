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

} // namespace

const SphereContactLoop* SphereContactLoop::of(const Scene& scene)
{
	for (const auto& e : scene.engines)
		if (const auto* l = dynamic_cast<const SphereContactLoop*>(e.get())) return l->ready ? l : nullptr;
	return nullptr;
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

void SphereContactLoop::energyIds() { epa::lookUpLawEnergySlots(*scene->energy, elasticIx, plasticIx, adhesionIx, frictionIx); }

void SphereContactLoop::newContact(size_t k)
{
	Pair&   p = pairList[k];
	Record& r = pairRecords[k];
	setConstants(k);
	// a new contact of the pair resumes its history; the rest starts afresh (a new Phys on the generic path)
	r.v          = p.hasHistory ? epa::keptHistory(r.v) : Variables();
	r.bulkForce = r.bulkStiffness = 0; // a new Phys on the generic path
	p.hasHistory = true;
}

void SphereContactLoop::action()
{
	takeBackMirrors(); // the contacts read since the last step leave the container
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
	const bool recordBulk = bulkArmedAt + 1 == scene->iter;
	if (recordBulk) bulkEntries.resize(nThreads);
	bulkRecordedAt = -2;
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
		std::vector<BulkEntry>* bulkOut = recordBulk ? &bulkEntries[t] : nullptr;
		if (bulkOut) bulkOut->clear();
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
			const epa::PairConstants<Real> kc     = pairConstants(r);
			const epa::StepStatus          status = epa::advanceContact(
			        kc, r.v, e, h, FtRotated, du, r.bulkForce, p.frictionModel, dt, slidingStopFraction, keepSeparated, track, inverseMass);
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
				if (bulkOut) r.bulkForce = r.bulkStiffness = 0;
				--contacts;
				continue;
			}
			if (bulkOut) { // BulkResponse sets them for the contacts with a bulk side (this step's friction has used them)
				bulkOut->push_back({ k, p.id1, p.id2, h, r.v.contactRadius, n });
				r.bulkForce = r.bulkStiffness = 0;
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
	if (recordBulk) bulkRecordedAt = scene->iter; // bulkEntries: this step's threads' blocks, in pair order
	if (track) {
		Real sE = 0, sP = 0, sA = 0, sF = 0;
		for (int t = 0; t < nThreads; ++t) {
			sE += eElastic[t];
			sP += ePlastic[t];
			sA += eAdhesion[t];
			sF += eFriction[t];
		}
		scene->energy->add(sE, epa::elasticStoredName(), elasticIx, /*reset every step*/ true);
		if (sP != 0) scene->energy->add(sP, epa::plasticDissipationName(), plasticIx, false);
		if (sA != 0) scene->energy->add(sA, epa::adhesionWorkName(), adhesionIx, false);
		if (sF != 0) scene->energy->add(sF, epa::frictionDissipationName(), frictionIx, false);
	}
}

} // namespace yade
