/*************************************************************************
*  yade_ext — SphereContactLoop: its set-up (the particles, the         *
*  collider's mask, the import of the generic path's contacts); the     *
*  step is in SphereContactLoop.cpp                                     *
*************************************************************************/
#include "SphereContactLoop.hpp"
#include "ElastoPlasticAdhesive.hpp"
#include <core/Clump.hpp>
#include <core/InteractionLoop.hpp>
#include <core/Scene.hpp>
#include <pkg/common/Collider.hpp>
#include <lib/pyutil/gil.hpp>
#include <pkg/common/Sphere.hpp>
#include <boost/python.hpp>
#include <mutex>
#include <sstream>

namespace yade {

namespace {

	const ElastoPlasticAdhesiveMat* particleMaterial(const Body& b)
	{
		if (!b.shape || !b.material || b.isClumpMember() || b.isClump()) return nullptr;
		if (!dynamic_cast<const Sphere*>(b.shape.get())) return nullptr;
		return dynamic_cast<const ElastoPlasticAdhesiveMat*>(b.material.get());
	}

} // namespace

void SphereContactLoop::setUp()
{
	if (scene->isPeriodic) throw SceneNotSupported("SphereContactLoop: periodic scenes are not supported (use the generic InteractionLoop)");
	if (!(skin >= 0)) throw std::invalid_argument("SphereContactLoop.skin=" + std::to_string(double(skin)) + " m must be >= 0");
	collider = nullptr;
	law      = nullptr;
	bool        seenSelf = false, loopAfter = false;
	const Engine* next   = nullptr; // the engine right after this one
	for (size_t i = 0; i < scene->engines.size(); ++i) {
		const auto& e = scene->engines[i];
		if (e.get() == this) {
			seenSelf = true;
			if (i + 1 < scene->engines.size()) next = scene->engines[i + 1].get();
		}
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
	// an engine in between could read O.interactions with this engine's contacts mirrored in it
	// (SphereContactLoopMirror.cpp), and the InteractionLoop would then count them a second time
	if (!dynamic_cast<const InteractionLoop*>(next))
		throw std::invalid_argument("SphereContactLoop must come right before the InteractionLoop in O.engines (found "
		                            + (next ? next->getClassName() : std::string("nothing")) + " between them)");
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
					throw SceneNotSupported(o.str());
				}
			}
	}
	if (ready) parkAll(); // the particle set changed: keep every pair's state, bound to its bodies
	localIds.clear();
	localBodies.clear();
	localRefs.clear();
	radius.clear();
	localOf.assign(scene->bodies->size(), -1);
	std::unordered_map<int, std::pair<int, int>> masks; // groupMask -> (bodies, spheres) of the bodies that are not particles
	for (const auto& b : *scene->bodies) {
		if (!b) continue;
		const auto* m = particleMaterial(*b);
		if (m && b->groupMask == mask && mask != 0) {
			localOf[b->id] = int(localIds.size());
			localIds.push_back(b->id);
			localBodies.push_back(b.get());
			localRefs.push_back(b);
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
				throw SceneNotSupported(o.str());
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
			throw SceneNotSupported(o.str());
		}
	if (collider->avoidSelfInteractionMask != 0 && collider->avoidSelfInteractionMask != mask) {
		std::ostringstream o;
		o << "SphereContactLoop: the collider's avoidSelfInteractionMask is already " << collider->avoidSelfInteractionMask;
		throw SceneNotSupported(o.str());
	}
	collider->avoidSelfInteractionMask = mask;
	maskUsed                           = mask;
	nParticles                         = localIds.size();
	particleCount                      = int(nParticles);
	bodiesSeen                         = scene->bodies->size();
	pos.resize(nParticles);
	vel.resize(nParticles);
	angVel.resize(nParticles);
	material.assign(nParticles, nullptr);
	gatheredAt = -1; // until a complete gather
	setUpTools(mask); // the tools follow the particles in localIds
	// a scene saved by this engine: its saved state is restoreSaved's, and the particle pairs in the
	// container are the contacts read before the save (SphereContactLoopMirror.cpp): they only leave it
	if (restorePending) removeParticlePairs();
	else importGenericContacts();
	ready = true;
	// yade_ext/interactions_view.py: Python's reads of O.interactions find this engine's contacts
	static std::once_flag viewInstalled;
	std::call_once(viewInstalled, [] {
		gilLock lock;
		try {
			boost::python::import("yade_ext.interactions_view").attr("install")();
		} catch (const boost::python::error_already_set&) {
			PyErr_Clear();
			LOG_WARN("SphereContactLoop: yade_ext is not importable, so O.interactions will not show the contacts between particles; "
			         "call SphereContactLoop.syncInteractions() before reading them (or put yade_ext on PYTHONPATH)");
		}
	});
}

} // namespace yade
