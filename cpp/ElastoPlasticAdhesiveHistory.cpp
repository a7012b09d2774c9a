/*************************************************************************
*  yade_ext — elasto-plastic adhesive contact law: contact history     *
*  (the family is declared in ElastoPlasticAdhesive.hpp)                *
*************************************************************************/
#include "ElastoPlasticAdhesive.hpp"
#include <core/Omega.hpp>
#include <core/Scene.hpp>

namespace yade {

// ------------------------------------------------------------------ Law2: history lifecycle
bool Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive::isCurrent(const ElastoPlasticAdhesivePhys& p) const
{
	const auto& bodies = *scene->bodies;
	auto        same   = [&](int id, const boost::weak_ptr<Body>& ref) {
                if (id < 0 || id >= static_cast<int>(bodies.size())) return false;
                const shared_ptr<Body>& b = bodies[id];
                return b && ref.lock() == b;
	};
	return same(p.id1, p.body1) && same(p.id2, p.body2);
}

void Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive::rebuildHistoryIndex()
{
	// After O.load the entries are not bound to bodies yet: the saved scene was purged before saving
	// (preSave), so they belong to the bodies that now have their ids.
	const auto& bodies = *scene->bodies;
	auto        bind   = [&](int id, boost::weak_ptr<Body>& ref) {
                if (ref.expired() && id >= 0 && id < static_cast<int>(bodies.size())) ref = bodies[id];
	};
	historyIndex.clear();
	std::vector<shared_ptr<ElastoPlasticAdhesivePhys>> kept;
	kept.reserve(contactHistory.size());
	for (const auto& p : contactHistory) {
		if (!p) continue;
		if (!p->registeredBy) {
			bind(p->id1, p->body1);
			bind(p->id2, p->body2);
		}
		if (!isCurrent(*p) || historyIndex.count(key(p->id1, p->id2))) continue;
		historyIndex[key(p->id1, p->id2)] = kept.size();
		kept.push_back(p);
	}
	contactHistory.swap(kept);
	historyIndexBuilt = true;
}

int Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive::purgeHistory()
{
	scene = Omega::instance().getScene().get(); // called from Python or between steps: the current scene
	const std::lock_guard<std::mutex> lock(historyMutex);
	const size_t                      before = contactHistory.size();
	rebuildHistoryIndex(); // drops the entries of erased or replaced bodies
	return static_cast<int>(before - contactHistory.size());
}

std::vector<shared_ptr<ElastoPlasticAdhesivePhys>> Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive::separatedContacts()
{
	purgeHistory();
	std::vector<shared_ptr<ElastoPlasticAdhesivePhys>> out;
	for (const auto& p : contactHistory)
		if (p->separated) out.push_back(p);
	return out;
}

int Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive::countSeparated() { return static_cast<int>(separatedContacts().size()); }

boost::python::list Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive::separatedHistory()
{
	boost::python::list out;
	for (const auto& p : separatedContacts())
		out.append(p);
	return out;
}

void Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive::adoptHistory(
        const shared_ptr<Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive>& other)
{
	if (!other || other.get() == this) return;
	scene = Omega::instance().getScene().get(); // called from Python or between steps: the current scene
	other->purgeHistory();
	const std::lock_guard<std::mutex> lock(historyMutex);
	if (!historyIndexBuilt) rebuildHistoryIndex();
	for (const auto& p : other->contactHistory) {
		const long long k = key(p->id1, p->id2);
		if (historyIndex.count(k)) continue; // ours is newer
		historyIndex[k] = contactHistory.size();
		contactHistory.push_back(p);
		p->registeredBy = this;
	}
}

void Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive::adoptSeparated(const boost::python::list& histories)
{
	scene = Omega::instance().getScene().get(); // called from Python: the current scene
	const std::lock_guard<std::mutex> lock(historyMutex);
	if (!historyIndexBuilt) rebuildHistoryIndex();
	const auto& bodies = *scene->bodies;
	for (long i = 0; i < boost::python::len(histories); ++i) {
		shared_ptr<ElastoPlasticAdhesivePhys> p = boost::python::extract<shared_ptr<ElastoPlasticAdhesivePhys>>(histories[i]);
		if (!p || p->id1 < 0 || p->id2 <= p->id1 || p->id2 >= static_cast<int>(bodies.size()) || !bodies[p->id1] || !bodies[p->id2])
			throw std::invalid_argument("Law2.adoptSeparated: histories[" + std::to_string(i) + "] is not the history of a pair of existing bodies (id1 < id2)");
		const long long k = key(p->id1, p->id2);
		if (historyIndex.count(k)) continue;
		p->separated    = true;
		p->registeredBy = this;
		p->body1        = bodies[p->id1];
		p->body2        = bodies[p->id2];
		historyIndex[k] = contactHistory.size();
		contactHistory.push_back(p);
	}
}

// Called once per interaction and law instance (not per step): a new contact resumes the history of
// its pair if the two bodies are the same objects; a live contact that another instance started
// (O.engines replaced, or after O.load) is taken into this law's history as it is.
void Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive::registerContact(
        ElastoPlasticAdhesivePhys& phys, const shared_ptr<IPhys>& ip, const Interaction& I)
{
	const std::lock_guard<std::mutex> lock(historyMutex);
	if (!historyIndexBuilt) rebuildHistoryIndex();
	const auto self = boost::static_pointer_cast<ElastoPlasticAdhesivePhys>(ip);
	phys.body1      = Body::byId(phys.id1, scene);
	phys.body2      = Body::byId(phys.id2, scene);
	const long long k  = key(phys.id1, phys.id2);
	const auto      it = historyIndex.find(k);
	if (!phys.started) {
		phys.started = true;
		if (it != historyIndex.end()) {
			const auto& old = contactHistory[it->second];
			if (old.get() != &phys && isCurrent(*old)) phys.resumeFrom(*old);
		}
		// A new geometric contact starts at h = 0 with a = 0, hence Fad = 0: the first step's
		// trapezoidal adhesion work starts from there, whatever the gap was when they separated.
		phys.prevOverlap       = 0;
		phys.prevAdhesionForce = 0;
	} else if (it == historyIndex.end() && !warnedUnknownContact && !contactHistory.empty()) {
		warnedUnknownContact = true;
		LOG_WARN("Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive: contact " << I.getId1() << "-" << I.getId2()
		                                                                                 << " was started by another instance of the law (O.engines replaced?); "
		                                                                                    "the histories of separated contacts kept by that instance are not "
		                                                                                    "known to this one: use newLaw.adoptHistory(oldLaw) "
		                                                                                    "(yade_ext.engines.replace_engines does it)");
	}
	phys.separated    = false;
	phys.registeredBy = this;
	if (it != historyIndex.end()) contactHistory[it->second] = self;
	else {
		historyIndex[k] = contactHistory.size();
		contactHistory.push_back(self);
	}
}

} // namespace yade
