/*************************************************************************
*  yade_ext — elasto-plastic adhesive contact law: the Law2            *
*  (the family is declared in ElastoPlasticAdhesive.hpp)                *
*************************************************************************/
#include "ElastoPlasticAdhesive.hpp"
#include "ContactStep.hpp"
#include "EnergySlots.hpp"
#include "TangentialMass.hpp"
#include <core/Scene.hpp>
#include <core/Cell.hpp>
#include <algorithm>
#include <sstream>
#ifdef YADE_OPENMP
#include <omp.h>
#endif

namespace yade {

CREATE_LOGGER(Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive);

void Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive::ensureEnergyIds()
{
	const long iter = scene->iter;
	if (energyIdsIter.load(std::memory_order_acquire) == iter) return;
	const std::lock_guard<std::mutex> lock(energyMutex);
	if (energyIdsIter.load(std::memory_order_relaxed) == iter) return;
	epa::lookUpLawEnergySlots(*scene->energy, elasticIx, plasticIx, adhesionIx, frictionIx);
	energyIdsIter.store(iter, std::memory_order_release);
}

// ------------------------------------------------------------------ Law2: the law
// The Phys's history and outputs as the plain variables of epa::advanceContact, and back.
epa::ContactVariables<Real, Vector3r> ElastoPlasticAdhesivePhys::variables() const
{
	epa::ContactVariables<Real, Vector3r> v;
	epa::copyCarried(v, *this);
	v.overlap               = overlap;
	v.contactRadius         = contactRadius;
	v.branch                = branch;
	v.normalForceNoAdhesion = normalForceNoAdhesion;
	v.adhesionForce         = adhesionForce;
	v.kn                    = kn;
	return v;
}

void ElastoPlasticAdhesivePhys::storeVariables(const epa::ContactVariables<Real, Vector3r>& v, const Vector3r& normal)
{
	epa::copyCarried(*this, v);
	overlap               = v.overlap;
	contactRadius         = v.contactRadius;
	branch                = v.branch;
	normalForceNoAdhesion = v.normalForceNoAdhesion;
	adhesionForce         = v.adhesionForce;
	kn                    = v.kn;
	normalForce           = v.normalForce * normal;
}

bool Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive::go(shared_ptr<IGeom>& ig, shared_ptr<IPhys>& ip, Interaction* I)
{
	auto*     geom = static_cast<ScGeom*>(ig.get());
	auto*     phys = static_cast<ElastoPlasticAdhesivePhys*>(ip.get());
	const int id1 = I->getId1(), id2 = I->getId2();
	if (!phys->valid) { // the Ip2 reported the invalid parameter; apply nothing
		phys->normalForce = phys->shearForce = Vector3r::Zero();
		return true;
	}
	if (phys->registeredBy != this) registerContact(*phys, ip, *I);
	const bool track = scene->trackEnergy;
	if (track) ensureEnergyIds();
	const Real h = geom->penetrationDepth;
	if (!std::isfinite(h)) {
		std::ostringstream o;
		o << "ElastoPlasticAdhesive: non-finite overlap h=" << h << " between bodies " << id1 << " and " << id2 << " at iteration " << scene->iter;
		ElastoPlasticAdhesiveFaultCheck::report(o.str());
		phys->normalForce = phys->shearForce = Vector3r::Zero();
		return true;
	}
	// du: the tangential displacement of the contact points over the step; the shear force carried with
	// the contact's rotation by the geometry (normal change and twist); then one step of the law
	// (cpp/ContactStep.hpp, shared with SphereContactLoop).
	const Vector3r du = contactPointShear(*geom, *I);
	Vector3r       FtRotated(phys->shearForce);
	geom->rotate(FtRotated);
	auto                    v = phys->variables();
	epa::StepEnergies<Real> e;
	const auto              inverseMass = [&]() {
                const Body& b1 = *Body::byId(id1, scene);
                const Body& b2 = *Body::byId(id2, scene);
                return epa::inverseTangentialMass(b1, geom->contactPoint, scene) + epa::inverseTangentialMass(b2, geom->contactPoint, scene);
	};
	const epa::StepStatus status = epa::advanceContact(
	        phys->constants(), v, e, h, FtRotated, du, phys->bulkForce, phys->frictionModel, scene->dt, slidingStopFraction, keepSeparated, track, inverseMass);
	if (status == epa::StepStatus::NonFiniteForce) {
		std::ostringstream o;
		o << "ElastoPlasticAdhesive: non-finite normal force between bodies " << id1 << " and " << id2 << " (h=" << h << " m) at iteration "
		  << scene->iter;
		ElastoPlasticAdhesiveFaultCheck::report(o.str());
		phys->normalForce = phys->shearForce = Vector3r::Zero();
		return true;
	}
	phys->storeVariables(v, geom->normal);
	if (track) {
		if (status == epa::StepStatus::Closed) {
			scene->energy->add(e.elastic, epa::elasticStoredName(), elasticIx, /*reset every step*/ true);
			if (e.plastic != 0) scene->energy->add(e.plastic, epa::plasticDissipationName(), plasticIx, false);
		}
		if (e.adhesion != 0) scene->energy->add(e.adhesion, epa::adhesionWorkName(), adhesionIx, false);
		if (e.friction != 0) scene->energy->add(e.friction, epa::frictionDissipationName(), frictionIx, false);
	}
	if (status == epa::StepStatus::Opened) {
		phys->separated = true; // the interaction is deleted; the law keeps this phys in contactHistory
		return false;
	}

	if (bulkArmedAt + 1 == scene->iter) recordForBulk(*phys, *geom, *I);

	// ---- apply at the contact point (torques matter for 3D runs with rotations)
	const State*   s1     = Body::byId(id1, scene)->state.get();
	const State*   s2     = Body::byId(id2, scene)->state.get();
	const Vector3r shift2 = scene->isPeriodic ? Vector3r(scene->cell->hSize * I->cellDist.cast<Real>()) : Vector3r::Zero();
	applyForceAtContactPoint(-phys->normalForce - phys->shearForce, geom->contactPoint, id1, s1->se3.position, id2, s2->se3.position + shift2);
	return true;
}

// ------------------------------------------------------------------ Law2: the contacts for BulkResponse
void Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive::armBulkRecording(long iter, int threads)
{
	threads = std::max(1, threads);
	if (int(bulkEntries.size()) != threads) {
		bulkEntries.assign(threads, {});
		bulkEntriesIter.assign(threads, -1);
	}
	bulkOverflow = false;
	bulkArmedAt  = iter;
}

void Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive::recordForBulk(ElastoPlasticAdhesivePhys& phys, const ScGeom& geom, const Interaction& I)
{
#ifdef YADE_OPENMP
	const size_t t = static_cast<size_t>(omp_get_thread_num());
#else
	const size_t t = 0;
#endif
	if (t >= bulkEntries.size()) {
		bulkOverflow = true;
		return;
	}
	auto& entries = bulkEntries[t];
	if (bulkEntriesIter[t] != scene->iter) {
		entries.clear();
		bulkEntriesIter[t] = scene->iter;
	}
	entries.push_back({ &phys, I.linIx, I.getId1(), I.getId2(), geom.penetrationDepth, phys.contactRadius, geom.normal, geom.contactPoint });
	// BulkResponse sets them for the contacts with a bulk side (this step's friction has used them)
	phys.bulkForce = phys.bulkStiffness = 0;
}

bool Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive::bulkEntriesOf(long iter, std::vector<BulkEntry>& out) const
{
	out.clear();
	if (bulkArmedAt + 1 != iter || bulkOverflow) return false;
	for (size_t t = 0; t < bulkEntries.size(); ++t)
		if (bulkEntriesIter[t] == iter) out.insert(out.end(), bulkEntries[t].begin(), bulkEntries[t].end());
	// the threads took chunks of the container: put them back in its order (one thread: already)
	const auto byPlace = [](const BulkEntry& a, const BulkEntry& b) { return a.linIx < b.linIx; };
	if (!std::is_sorted(out.begin(), out.end(), byPlace)) std::sort(out.begin(), out.end(), byPlace);
	return true;
}

// The tangential displacement of the contact points over the step, (v2 + w2 x c2) - (v1 + w1 x c1)
// projected on the contact plane, times dt, with c the lever arms to the contact point: the
// displacement at which the force applied there does work. YADE's ScGeom::shearIncrement with
// avoidGranularRatcheting multiplies the translational part by (R1+R2)/(R1+R2-h) (about 1 % at the
// overlaps of compaction), which no equation of motion contains: the energy audit could not close.
Vector3r Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive::contactPointShear(const ScGeom& geom, const Interaction& I) const
{
	const State&   s1       = *Body::byId(I.getId1(), scene)->state;
	const State&   s2       = *Body::byId(I.getId2(), scene)->state;
	const Vector3r shift2   = scene->isPeriodic ? scene->cell->intrShiftPos(I.cellDist) : Vector3r::Zero();
	const Vector3r shiftVel = scene->isPeriodic ? scene->cell->intrShiftVel(I.cellDist) : Vector3r::Zero();
	const Vector3r c1       = geom.contactPoint - s1.pos;
	const Vector3r c2       = geom.contactPoint - (s2.pos + shift2);
	Vector3r       v        = (s2.vel + s2.angVel.cross(c2)) - (s1.vel + s1.angVel.cross(c1)) + shiftVel;
	v -= geom.normal.dot(v) * geom.normal;
	return v * scene->dt;
}

} // namespace yade
