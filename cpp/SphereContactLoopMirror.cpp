/*************************************************************************
*  yade_ext — SphereContactLoop: its contacts in O.interactions on       *
*  demand (issue 22: "O.interactions readable from Python, synchronised  *
*  on demand"); yade_ext/interactions_view.py asks for what Python reads *
*************************************************************************/
#include "SphereContactLoop.hpp"
#include "ElastoPlasticAdhesive.hpp"
#include <core/Omega.hpp>
#include <boost/python.hpp>
#include <core/Scene.hpp>
#include <pkg/dem/ScGeom.hpp>
#include <stdexcept>
#include <thread>

namespace yade {

namespace {
	// the thread that loaded the plugin (YADE's main thread): O.run() never steps in it, an engine of a
	// step run by O.run() (a PyRunner) never runs in it
	const std::thread::id mainThread = std::this_thread::get_id();
}

/* A mirror is an ordinary interaction (ScGeom + ElastoPlasticAdhesivePhys) holding a contact's state
   after the last step. It lives in the container until the next step's action(), which takes it out
   before the InteractionLoop could see it (setUp requires that loop right after this engine). What a
   reader changes in it is not taken back, with two exceptions that match the generic path: a mirror
   the user erased (O.interactions.erase, which makes it non-real, clear, O.bodies.erase) is a contact
   erased; it ends and its history stays for the next contact of the pair. And the Coulomb coefficient
   set on it (phys.tangensOfFrictionAngle) is the contact's from then on. */

void SphereContactLoop::syncInteractions(long id1, long id2)
{
	const shared_ptr<Scene>& scene = Omega::instance().getScene();
	if (!scene) return;
	SphereContactLoop* loop = mutableOf(*scene);
	if (!loop) return;
	if (id1 < 0) loop->mirrorAll();
	else if (id2 < 0) loop->mirrorBody(Body::id_t(id1));
	else loop->mirrorPair(Body::id_t(id1), Body::id_t(id2));
}

// Inserting into the container while another thread steps the scene would race with the step; an
// engine of the step (a PyRunner) runs in the stepping thread.
void SphereContactLoop::checkSyncAllowed() const
{
	if (Omega::instance().isRunning() && std::this_thread::get_id() == mainThread)
		throw std::runtime_error(
		        "SphereContactLoop: its particle contacts are put into O.interactions between steps or from an engine of the step, not while "
		        "O.run() steps the scene in another thread: O.pause() (or O.wait()) first, or read them in a PyRunner");
}

void SphereContactLoop::indexPairs()
{
	if (pairIndexValid) return;
	pairIndex.clear();
	pairIndex.reserve(2 * pairList.size());
	pairsOfStart.assign(localIds.size() + 1, 0);
	for (size_t k = 0; k < pairList.size(); ++k) {
		pairIndex[key(pairList[k].id1, pairList[k].id2)] = k;
		++pairsOfStart[pairList[k].a + 1];
		++pairsOfStart[pairList[k].b + 1];
	}
	for (size_t i = 0; i < localIds.size(); ++i)
		pairsOfStart[i + 1] += pairsOfStart[i];
	pairsOf.resize(2 * pairList.size());
	std::vector<size_t> next(pairsOfStart.begin(), pairsOfStart.end() - 1);
	for (size_t k = 0; k < pairList.size(); ++k) {
		pairsOf[next[pairList[k].a]++] = k;
		pairsOf[next[pairList[k].b]++] = k;
	}
	pairIndexValid = true;
}

void SphereContactLoop::mirror(size_t k)
{
	const Pair& p = pairList[k];
	if (!p.active) return;
	// once per step: a mirror the user erased since stays erased
	if (!mirrored.insert(key(p.id1, p.id2)).second) return;
	const auto&             bodies = *scene->bodies;
	const shared_ptr<Body>& b1     = bodies[p.id1];
	const shared_ptr<Body>& b2     = bodies[p.id2];
	// a body erased or replaced since the last step: its contacts went with it
	if (!b1 || !b2 || b1.get() != localBodies[p.a] || b2.get() != localBodies[p.b]) return;
	if (scene->interactions->found(p.id1, p.id2)) return;
	const Record&           r = pairRecords[k];
	const Variables         v = variables(k);
	shared_ptr<Interaction> I(new Interaction(p.id1, p.id2));
	ip2->go(b1->material, b2->material, I); // the pair's constants, as on the generic path
	auto* phys = static_cast<ElastoPlasticAdhesivePhys*>(I->phys.get());
	phys->storeVariables(v, r.normal);
	phys->normalForce = normalForceOf(k, v);
	// the contact's own Coulomb coefficient (set on it earlier, or the materials' when it started)
	if (p.valid && r.materials >= 0) phys->tangensOfFrictionAngle = materialConstants[r.materials].k.mu;
	phys->bulkForce     = r.bulkForce;
	phys->bulkStiffness = r.bulkStiffness;
	phys->started       = true; // its history is in it (a generic law that continues a saved mirror must not look it up)
	shared_ptr<ScGeom> geom(new ScGeom());
	geom->contactPoint     = r.contactPoint;
	geom->normal           = r.normal;
	geom->penetrationDepth = v.overlap;
	// a tool's: as its Ig2 functor sets it (Ig2_Facet_Sphere_ScGeom: twice the sphere's radius)
	geom->radius1          = isTool(p.a) ? tools[size_t(p.a) - nParticles].refRadiusFactor * radius[p.b] : radius[p.a];
	geom->radius2          = radius[p.b];
	I->geom                = geom;
	I->iterLastSeen        = scene->iter;
	scene->interactions->insert(I);
}

void SphereContactLoop::mirrorPair(Body::id_t id1, Body::id_t id2)
{
	if (!holds(id1, id2) || id1 == id2) return;
	checkSyncAllowed();
	indexPairs();
	const auto it = pairIndex.find(pairKey(id1, id2));
	if (it != pairIndex.end()) mirror(it->second);
}

void SphereContactLoop::mirrorBody(Body::id_t id)
{
	if (!ready || id < 0 || id >= (Body::id_t)localOf.size() || localOf[id] < 0) return; // a particle or a tool of this engine
	checkSyncAllowed();
	indexPairs();
	const int i = localOf[id];
	for (size_t j = pairsOfStart[i]; j < pairsOfStart[i + 1]; ++j)
		mirror(pairsOf[j]);
}

void SphereContactLoop::mirrorAll()
{
	if (!ready || allMirrored) return;
	checkSyncAllowed();
	for (size_t k = 0; k < pairList.size(); ++k)
		mirror(k);
	allMirrored = true;
}

boost::python::list SphereContactLoop::separatedHistory()
{
	boost::python::list out;
	if (!ready) return out;
	const auto& bodies = *scene->bodies;
	const auto  add    = [&](Body::id_t id1, Body::id_t id2, const Variables& v) {
                const shared_ptr<Body>& b1 = bodies[id1];
                const shared_ptr<Body>& b2 = bodies[id2];
                shared_ptr<Interaction> I(new Interaction(id1, id2));
                ip2->go(b1->material, b2->material, I);
                auto ph = boost::static_pointer_cast<ElastoPlasticAdhesivePhys>(I->phys);
                ph->storeVariables(epa::keptHistory(v), Vector3r::Zero()); // what newContact resumes
                ph->id1       = std::min(id1, id2); // the Law2's kept histories are by (smaller, larger) id, a tool's too
                ph->id2       = std::max(id1, id2);
                ph->separated = true;
                ph->started   = true;
                out.append(ph);
	};
	for (size_t k = 0; k < pairList.size(); ++k) {
		const Pair& p = pairList[k];
		if (!p.hasHistory || p.active) continue;
		if (bodies[p.id1].get() != localBodies[p.a] || bodies[p.id2].get() != localBodies[p.b]) continue;
		add(p.id1, p.id2, pairRecords[k].carried());
	}
	for (const auto& q : parked)
		if (!q.second.active && isCurrent(q.second)) add(q.second.body1.lock()->id, q.second.body2.lock()->id, q.second.v);
	return out;
}

// At the start of a step: the mirrors the user erased end their contacts; the rest leave the container.
void SphereContactLoop::takeBackMirrors()
{
	if (mirrored.empty()) {
		allMirrored = false;
		return;
	}
	indexPairs();
	for (const long long kk : mirrored) {
		const Body::id_t id1 = firstOf(kk), id2 = secondOf(kk);
		// O.interactions.erase resets the interaction (no geometry, no physics: the collider would delete it); clear() removes it
		const shared_ptr<Interaction>& I  = scene->interactions->find(id1, id2);
		const auto                     it = pairIndex.find(kk);
		if (it == pairIndex.end()) continue;
		if (I && I->isReal()) {
			// a Coulomb coefficient set on the read contact is the contact's from now on, as on the generic path
			// (the density-dependent die-wall friction sets it on the live wall contacts)
			const auto* phys = dynamic_cast<const ElastoPlasticAdhesivePhys*>(I->phys.get());
			Record&     r    = pairRecords[it->second];
			if (phys && pairList[it->second].valid && r.materials >= 0 && phys->tangensOfFrictionAngle != materialConstants[r.materials].k.mu) {
				epa::PairConstants<Real> c = materialConstants[r.materials].k;
				c.mu                       = phys->tangensOfFrictionAngle;
				r.materials                = materialIndex(c);
			}
			continue;
		}
		Pair& p = pairList[it->second];
		if (!p.active) continue;
		// the generic path: the interaction is gone, the law keeps the history; the next contact resumes it
		p.active                      = false;
		pairRecords[it->second].bulkForce = pairRecords[it->second].bulkStiffness = 0;
	}
	mirrored.clear();
	allMirrored = false;
	removeParticlePairs();
}

// Out of the container, every interaction between two particles; the others keep their order (the
// generic InteractionLoop sums forces in it), so that a run whose contacts were read is bit for bit the
// run whose were not.
void SphereContactLoop::removeParticlePairs()
{
	InteractionContainer&                c = *scene->interactions;
	const size_t                         n = c.size();
	std::vector<shared_ptr<Interaction>> gone;
	size_t                               kept = 0;
	for (size_t i = 0; i < n; ++i) {
		shared_ptr<Interaction> I = c[i];
		if (particlePair(I->getId1(), I->getId2())) {
			gone.push_back(I);
			continue;
		}
		if (kept != i) {
			c[kept]  = I;
			I->linIx = int(kept);
		}
		++kept;
	}
	if (gone.empty()) return;
	for (size_t g = 0; g < gone.size(); ++g) {
		c[kept + g]         = gone[g];
		gone[g]->linIx      = int(kept + g);
	}
	// from the back: each is the last one, so erase moves nothing
	for (size_t g = gone.size(); g-- > 0;)
		c.erase(gone[g]->getId1(), gone[g]->getId2(), int(kept + g));
}

} // namespace yade
