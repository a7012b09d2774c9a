/*************************************************************************
*  yade_ext — SphereContactLoop: the particle-particle contacts of our  *
*  law in flat arrays, with a neighbour list of their own (issue 22)     *
*************************************************************************/
#pragma once

#include "ContactStep.hpp"
#include "ToolContactGeometry.hpp"
#include <core/Body.hpp>
#include <core/Shape.hpp>
#include <core/GlobalEngine.hpp>
#include <boost/weak_ptr.hpp>
#include <limits>
#include <unordered_map>
#include <unordered_set>

namespace yade {

class Collider;
class Ip2_ElastoPlasticAdhesiveMat_ElastoPlasticAdhesiveMat_ElastoPlasticAdhesivePhys;
class Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive;

/*! In a dense 3D packing YADE's generic path spends its time on per-pair virtual dispatch, one heap
    object per contact's geometry and physics in the order the contacts formed, shared_ptr traffic,
    and a collider that keeps about 3x the pairs a sphere-metric list needs (issue 22's profile).
    This engine does the work of the collider, InteractionLoop, Ig2_Sphere_Sphere_ScGeom, the Ip2 and
    the Law2 for the contacts between *particles*: standalone spheres of ElastoPlasticAdhesiveMat
    sharing one groupMask (``particleMask``), and between particles and *tools*: facets, boxes and
    axis-aligned walls of ElastoPlasticAdhesiveMat that meet no body but particles (``takeTools``;
    SphereContactLoopTools.cpp). Everything else (clump members, hammers against punches, tools that
    meet other spheres...) stays on the generic path: the collider is told to skip particle pairs
    (its avoidSelfInteractionMask), the tools leave it (Body.bounded false while this engine holds
    them) and InteractionLoop does the rest.

    - Neighbour list: pairs of particles closer than r1 + r2 + skin (a cell grid), rebuilt when a
      particle has moved skin/2 since the last build (or a particle was added, erased or resized).
    - Flat arrays in a spatial order: the pair list (local indices, flags) and one record per pair
      (pair constants, normal, contact point, the law's carried variables), sorted at each rebuild along a
      Morton curve of the pairs' midpoints, ties by body ids: reproducible order and rounding.
    - Each contact step is cpp/ContactStep.hpp's advanceContact, the same function the Law2 calls,
      and the geometry is Ig2_Sphere_Sphere_ScGeom's and ScGeom::precompute/rotate's arithmetic: a
      contact evolves as on the generic path; only the order in which each body's forces are summed
      differs (hence the last bits).
    - Forces and torques go to one buffer per OpenMP thread (contiguous blocks of the Morton-ordered
      pairs), summed per body in thread order: no atomics, deterministic for a thread count.
    - History across separation is kept as on the generic path (resumed at re-contact if both bodies
      are the same objects; dies with either body); energies go to the same O.energy terms; faults
      (non-finite overlap or force, an invalid material) to ElastoPlasticAdhesiveFaultCheck; the
      contacts are saved by O.save and continue identically after O.load.
    - Reading: contacts() (one dict of lists), contactCount; StabilityCheck and StateArrays read the
      contacts of this engine as they read the interaction container.
    - O.interactions on demand (SphereContactLoopMirror.cpp): between steps, or from an engine of the
      step, the contacts a reader asks for are put into the interaction container as ordinary
      interactions (ScGeom + ElastoPlasticAdhesivePhys, the state after the last step), which the next
      step takes out again before anything uses them, leaving the container's other interactions in
      their order (reading changes no trajectory). A mirrored contact the user erased is a contact
      erased: it ends, its history stays, as on the generic path. yade_ext/interactions_view.py makes
      O.interactions, Body.intrs() and O.save ask for what they read. */
class SphereContactLoop : public GlobalEngine {
public:
	using Variables = epa::ContactVariables<Real, Vector3r>;
	//! One pair of the neighbour list (a < b are local particle indices; ids ascending).
	struct Pair {
		Body::id_t id1, id2; // body ids: id1 < id2 for two particles; a tool's contact: the tool, then the particle (YADE's order)
		int  a, b;           // local indices: the particles' are [0, nParticles), the tools' after them
		bool active;     // the surfaces touch (an interaction would be real)
		bool hasHistory; // the law has processed this pair (its history is in its record)
		bool valid;      // pair constants valid (an invalid material: no force, the run stops)
		bool faulted;    // its last step met a non-finite overlap or force (reported; no force applied)
		int  frictionModel;
	};
	/*! The record of a pair: its constants, what the law carries from one step to the next, the geometry
	    of the last step. The step's outputs (overlap, contact radius, branch, the normal force and its
	    parts, kn) are not kept: they are functions of the carried history and the last overlap
	    (prevOverlap), and variables() recomputes them for the readers with the step's own functions,
	    to the bit. 184 bytes instead of 248 with them: the step reads and writes every active record. */
	struct Record {
		// the pair's constants: its effective radius and, shared by every pair of the same two
		// materials, the rest (materialConstants; see pairConstants): 16 bytes instead of 96 in the
		// stream of records the step walks
		Real R0        = 0;  // R0 (2.1) [m]
		int  materials = -1; // index in materialConstants
		// epa::ContactVariables' history and energies (yielded here, in the constants' padding)
		bool     yielded = false;
		Vector3r shearForce { Vector3r::Zero() };
		Real     ks = 0, maxOverlap = 0, maxContactRadius = 0, residualOverlap = 0, plasticDissipation = 0, adhesionWork = 0, frictionDissipation = 0,
		     prevOverlap = 0, prevAdhesionForce = 0, elasticEnergy = 0;
		Vector3r normal { Vector3r::Zero() };
		Vector3r contactPoint { Vector3r::Zero() };
		// the bulk response at this contact (BulkResponse, highDensity='bulk'; of the previous step in the
		// friction limit): the Phys's bulkForce and bulkStiffness on the generic path
		Real bulkForce = 0, bulkStiffness = 0;

		//! What the next step starts from: the carried variables, the outputs zero but the overlap (prevOverlap).
		Variables carried() const;
		//! Keep what v carries to the next step (its outputs are dropped).
		void carry(const Variables& v);
	};
	//! A pair kept outside the neighbour list, bound to its two bodies: the history of a pair that left
	//! it (active false), or a contact carried over a change of the particle set or taken from the
	//! generic path (active true, with its geometry).
	struct Parked {
		Variables             v;
		Vector3r              normal { Vector3r::Zero() }, contactPoint { Vector3r::Zero() };
		bool                  active = false;
		Real                  bulkForce = 0, bulkStiffness = 0;
		boost::weak_ptr<Body> body1, body2;
	};

	//! What the scene has that this engine cannot take (periodic cell, groupMasks): with ``automatic``, the
	//! engine then leaves every contact to the InteractionLoop instead of raising.
	struct SceneNotSupported : std::invalid_argument {
		using std::invalid_argument::invalid_argument;
	};
	void action() override;
	void preSave(SphereContactLoop&);
	void postLoad(SphereContactLoop&);

	// read access for StabilityCheck, StateArrays (between steps or in a serial engine)
	const std::vector<Pair>&      pairs() const { return pairList; }
	const std::vector<Record>&    records() const { return pairRecords; }
	//! Pair k's variables after the last step, as the generic path's Phys holds them: the record's, with the
	//! step's outputs recomputed (epa::lastStepOutputs) for an active valid pair; an inactive pair's are 0 but
	//! its overlap (the last one, <= 0) and its history.
	Variables variables(size_t k) const;
	//! Pair k's normal force on body 2 as a vector, from v = variables(k): zero for a faulted contact, whose
	//! normal may not be finite (the generic path's Phys holds a zero vector then).
	Vector3r normalForceOf(size_t k, const Variables& v) const
	{
		return pairList[k].faulted ? Vector3r(Vector3r::Zero()) : Vector3r(v.normalForce * pairRecords[k].normal);
	}
	//! The pair constants of a record: its material pair's with its R0. The three that depend on R0 are
	//! epa::derive's expressions with their R0-free factors computed once (the same operations in the
	//! same order: bit for bit the Ip2's constants).
	epa::PairConstants<Real> pairConstants(const Record& r) const
	{
		const MaterialPair&      m = materialConstants[r.materials];
		epa::PairConstants<Real> k = m.k;
		k.R0                       = r.R0;
		k.hertzCoeff               = m.hertzFactor * std::sqrt(r.R0); // R(4) / R(3) * Estar * sqrt(R0)
		k.plasticStiff             = m.plasticFactor * r.R0;          // R(6) * pi * c2 * sigmaY * R0
		k.yieldOverlap             = r.R0 * m.yieldFactor * m.yieldFactor; // R0 * q * q
		return k;
	}
	Body::id_t                    bodyId(int local) const { return localIds[local]; }
	//! The local index of particle id, or -1 if body id is not a particle of this engine.
	int particleIndex(Body::id_t id) const
	{
		if (id < 0 || size_t(id) >= localOf.size()) return -1;
		const int l = localOf[id];
		return l >= 0 && size_t(l) < nParticles ? l : -1;
	}
	//! A particle's material as this engine's last gather read it (gatheredIn says in which step; the
	//! Body was read then: BulkResponse, after this engine in the same step, takes it and the radius from
	//! here instead of reading every Body again).
	const Material* gatheredMaterial(int local) const { return material[local]; }
	//! Whether this step's gather (particles' state, radius and material) was in step iter.
	bool gatheredIn(long iter) const { return ready && gatheredAt == iter; }
	//! A particle's radius; a tool's is infinite (a flat body, as the Ip2 takes it)
	Real particleRadius(int local) const { return size_t(local) < nParticles ? radius[local] : std::numeric_limits<Real>::infinity(); }
	bool isTool(int local) const { return size_t(local) >= nParticles; }
	//! Pair k of pairs() is a particle's contact with a tool (body 1 the tool).
	bool isToolPair(size_t k) const { return k >= firstToolPair; }
	//! The SphereContactLoop of the scene's engines that has set up its particles, or nullptr.
	static const SphereContactLoop* of(const Scene& scene);
	//! The same, for BulkResponse, which writes the bulk force and stiffness of each contact (serial engine).
	static SphereContactLoop* mutableOf(Scene& scene) { return const_cast<SphereContactLoop*>(of(scene)); }
	std::vector<Record>&          mutableRecords() { return pairRecords; }

	//! What BulkResponse needs of a particle contact of this step, recorded in the loop's pass while the
	//! pair's record is in cache (as the Law2's BulkEntry for the container's contacts): without it
	//! BulkResponse streamed every record twice more per step (its geometry, then a reset of its bulk force).
	struct BulkEntry {
		long       pair; // index in pairs() and records()
		Body::id_t id1, id2;
		Real       overlap, contactRadius;
		Vector3r   normal;
	};
	//! BulkResponse, after its step iter: record the contacts of step iter + 1 (and zero their bulk force
	//! and stiffness once the step's friction has used them, as the Law2 does).
	void armBulkRecording(long iter) { bulkArmedAt = iter; }
	//! The contacts recorded in step iter, per thread's block of pairs (in the pair list's order when read
	//! block after block), if that step was recorded; else nullptr.
	const std::vector<std::vector<BulkEntry>>* bulkEntriesOf(long iter) const { return bulkRecordedAt == iter ? &bulkEntries : nullptr; }

	boost::python::dict contacts() const;
	int                 countSeparated() const;
	boost::python::list separatedHistory();
	//! Whether both bodies are particles of this engine (their contact is held here; one in the container
	//! is a mirror: readers of the container skip it, or they count the contact twice).
	bool holds(Body::id_t id1, Body::id_t id2) const { return ready && particlePair(id1, id2); }
	//! Put contacts into the interaction container until the next step (SphereContactLoopMirror.cpp): the pair's,
	//! body id1's (id2 < 0), or all (id1 < 0). The current scene's engine; nothing without one.
	static void syncInteractions(long id1, long id2);
	void        releaseTools();
	void        mirrorPair(Body::id_t id1, Body::id_t id2);
	void        mirrorBody(Body::id_t id);
	void        mirrorAll();
	//! f(id1, id2, variables, closed) for every pair with a contact or a history (what the generic path keeps as
	//! its interactions and the law's separated contacts): the pair list's in its order, then the parked pairs
	//! of current bodies. For the recorders (between steps or in a serial engine).
	template <class F> void forEachContactState(F&& f) const
	{
		for (size_t k = 0; k < pairList.size(); ++k) {
			const Pair& p = pairList[k];
			if (!p.active && !p.hasHistory) continue;
			const Variables v = variables(k);
			f(p.id1, p.id2, v, p.active && v.branch != 0);
		}
		for (const auto& q : parked) {
			if (!isCurrent(q.second)) continue;
			f(q.second.body1.lock()->id, q.second.body2.lock()->id, q.second.v, q.second.active && q.second.v.branch != 0);
		}
	}

	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS_CTOR_PY(SphereContactLoop,GlobalEngine,"The contacts between particles (standalone spheres of :yref:`ElastoPlasticAdhesiveMat` sharing one groupMask) in flat arrays with a neighbour list of its own: the work of the collider, :yref:`InteractionLoop`, Ig2_Sphere_Sphere_ScGeom, the Ip2 and :yref:`Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive` for those pairs, with the same per-contact arithmetic (cpp/ContactStep.hpp). Put it after the collider and right before InteractionLoop, which handles every other contact (the collider is set to skip particle pairs). ``O.interactions`` lists its contacts too, put into the container when Python reads it (:yref:`syncInteractions<SphereContactLoop.syncInteractions>`). Energies, faults, history across separation and O.save/O.load as on the generic path; the law's ``keepSeparated`` and ``slidingStopFraction`` are read from the scene's Law2. See cpp/SphereContactLoop.hpp.",
		((Real,skin,0,,"Skin $s$ of the neighbour list [m]: pairs closer than $r_1+r_2+s$ are listed, and the list is rebuilt when a particle has moved $s/2$ since the last build. 0 = 0.3 x the smallest particle radius. Must be >= 0."))
		((int,particleMask,0,,"groupMask of the particles handled here; 0 = the mask of the standalone spheres of ElastoPlasticAdhesiveMat (they must then share one)."))
		((bool,automatic,false,Attr::noSave,"Chosen by ``engines.standard_engines(contact_loop='auto')``: if at its first step the scene is one this engine cannot take (a periodic cell, particles of different groupMasks, other bodies whose groupMask would make the collider skip their contacts), it leaves every contact to the InteractionLoop (the generic path; it sets itself :yref:`dead<Engine.dead>` and says why in ``genericBecause``) instead of raising. Not kept by O.save: the choice is made once, at the first step."))
		((std::string,genericBecause,"",(Attr::readonly|Attr::noSave),"Why an ``automatic`` engine left the scene's contacts to the InteractionLoop ('' while it handles them)."))
		((long,rebuilds,0,(Attr::readonly|Attr::noSave),"Neighbour-list builds so far."))
		((int,pairCount,0,(Attr::readonly|Attr::noSave),"Pairs in the neighbour list."))
		((int,contactCount,0,(Attr::readonly|Attr::noSave),"Pairs in contact (real interactions on the generic path) after the last step."))
		((int,particleCount,0,(Attr::readonly|Attr::noSave),"Particles handled."))
		((bool,takeTools,true,,"Handle the particles' contacts with tools here too: facets, boxes and axis-aligned walls of ElastoPlasticAdhesiveMat whose groupMask meets no body but particles and tools, with the InteractionLoop's Ig2_Facet_Sphere_ScGeom, Ig2_Box_Sphere_ScGeom, Ig2_Wall_Sphere_ScGeom at their defaults (the same geometry, statement for statement: cpp/ToolContactGeometry.hpp). The tools leave the collider while this engine holds them (:yref:`Body.bounded` False; :yref:`releaseTools<SphereContactLoop.releaseTools>` gives them back; O.save writes them in the collider, so that a saved scene loaded with other engines meets them, and this engine takes them out again at its next step). With :yref:`BulkResponse` too (it reads the held tool contacts from this engine). False: every tool contact on the generic path."))
		((int,prefetchDistance,8,Attr::noSave,"Particle pairs ahead of the one being computed whose record (if in contact) is requested from memory (0: none)."))
		((int,gatherPerThread,8192,Attr::noSave,"Particles per thread below which the step's gather of their state runs in one thread (1 + particles / gatherPerThread threads, at most the available ones). At 3000 particles the serial gather took 43-93 us of a 2-thread step against 103-119 us in two threads (docs/performance.rst, session 23); 8192 is an estimate of where two threads pay (not measured). Must be >= 1."))
		((int,toolCount,0,(Attr::readonly|Attr::noSave),"Tools handled (see takeTools)."))
		((std::string,toolsGenericBecause,"",(Attr::readonly|Attr::noSave),"Why tools of the scene stay on the generic path ('' if none does), e.g. a tool that meets a sphere that is not a particle."))
		// the saved state (O.save): packed in preSave, unpacked at the first step after O.load
		((vector<int>,savedPairs,,(Attr::hidden|Attr::readonly),"Saved pair list: id1, id2, flags, frictionModel per pair."))
		((vector<Real>,savedRecords,,(Attr::hidden|Attr::readonly),"Saved records (constants, variables, geometry) per pair, then the separated histories."))
		((vector<int>,savedSeparated,,(Attr::hidden|Attr::readonly),"Saved separated histories: id1, id2 per history."))
		((vector<Real>,savedBuild,,(Attr::hidden|Attr::readonly),"Saved neighbour-list build: skin, then the particles' positions at the build (id, x, y, z)."))
		((vector<Real>,savedToolBuild,,(Attr::hidden|Attr::readonly),"Saved tools (held, out of the collider) and their placement at the build: id, position (3), orientation (w, x, y, z) per tool."))
		,
		/*ctor*/ timingDeltas = shared_ptr<TimingDeltas>(new TimingDeltas); // O.timingEnabled: the step's parts (gather, neighbour list, contacts, body forces)
		,
		.def("contacts",&SphereContactLoop::contacts,"The pairs in contact after the last step as a dict of lists: id1, id2 (id1 < id2 for two particles; the tool, then the particle, for a contact with a tool, as YADE orders it), overlap [m], normal (unit, from 1 to 2), contactPoint, normalForce and shearForce (vectors on body 2 [N]), contactRadius, branch, yielded, maxOverlap, kn, ks, elasticEnergy, bulkForce (of BulkResponse, [N]).")
		.def("releaseTools",&SphereContactLoop::releaseTools,"Give the tools back to the collider (:yref:`Body.bounded` True) and their contacts to the interaction container (as :yref:`syncInteractions<SphereContactLoop.syncInteractions>`), for engines that replace this one (``engines.replace_engines`` calls it); this engine then takes no tools until O.engines change.")
		.def("countSeparated",&SphereContactLoop::countSeparated,"Histories kept for separated pairs that left the neighbour list.")
		.def("separatedHistory",&SphereContactLoop::separatedHistory,"The histories of separated particle pairs as :yref:`ElastoPlasticAdhesivePhys` (id1 < id2, ``separated`` True), as the Law2's ``separatedHistory()`` lists those of the generic path (``engines.separated_history()`` gives both). Copies: changing them changes nothing.")
		.def("syncInteractions",&SphereContactLoop::syncInteractions,(boost::python::arg("id1")=-1,boost::python::arg("id2")=-1),"Put the particle contacts of the current scene's SphereContactLoop into O.interactions until the next step, as ordinary interactions (:yref:`ScGeom`, :yref:`ElastoPlasticAdhesivePhys`; the state after the last step, ``iterMadeReal`` and ``shearInc`` not kept): all of them, those of body ``id1``, or the pair (``id1``, ``id2``). Reading ``O.interactions`` or ``Body.intrs()`` from Python does this for what it reads (yade_ext/interactions_view.py); call it before YADE's C++ utilities that read the container (``utils.getStress``, ``avgNumInteractions``...). Between steps or from an engine of the step, not while O.run() runs in another thread. Erasing a mirrored contact ends it (its history kept, as on the generic path); other changes to it are not taken back.")
		.staticmethod("syncInteractions")
	);
	// clang-format on
	DECLARE_LOGGER;

private:
	// the local bodies: the particles (ids ascending), then the tools (ids ascending); local index =
	// position in localIds. pos, vel, angVel, radius, posAtBuild: the particles'.
	std::vector<Body::id_t>   localIds;
	std::vector<const Body*>  localBodies; // to notice an id given to another body
	std::vector<int>          localOf;        // body id -> local index or -1
	std::vector<Real>         radius;
	std::vector<Vector3r>     posAtBuild;
	std::vector<Vector3r>     pos, vel, angVel;
	std::vector<const Material*> material; // gathered at each step
	long                      gatheredAt = -1; // the step of the last complete gather
	size_t                    nParticles = 0;
	//! A tool: its kind, shape, its placement gathered at each step and at the last build (SphereContactLoopTools.cpp).
	struct Tool {
		enum Kind { FacetTool, BoxTool, WallTool } kind = FacetTool;
		const Shape* shape = nullptr;
		Se3r         se3, se3AtBuild;
		Vector3r     vel { Vector3r::Zero() }, angVel { Vector3r::Zero() };
		Real         refRadiusFactor = 1; // the ScGeom's radius1 of a contact: this times the sphere's radius (facets: 2)
		std::vector<Vector3r> points;     // in its own frame, the points that bound it (vertices, corners; a wall: none)
	};
	std::vector<Tool>         tools;
	Real                      boxDetectionFactor = 1; // Ig2_Box_Sphere_ScGeom.interactionDetectionFactor
	bool                      toolsReleased      = false;
	bool                      toolsBoundForSave  = false; // O.save put the held tools in the collider (preSave): holdToolsAgain
	std::vector<Body::id_t>   heldTools; // out of the collider while held (a loaded scene's: from savedToolBuild)
	//! the pair list: the particle pairs in [0, firstToolPair), the particle-tool pairs after them
	std::vector<Pair>         pairList;
	std::vector<Record>       pairRecords;
	size_t                    firstToolPair = 0;
	//! The constants of a pair of materials (any R0) and the R0-free factors of those that depend on R0.
	struct MaterialPair {
		epa::PairConstants<Real> k;
		Real                     hertzFactor = 0, plasticFactor = 0, yieldFactor = 0;
	};
	//! the distinct pair constants but R0 of the contacts made so far (a few: one per pair of materials)
	std::vector<MaterialPair> materialConstants;
	std::vector<boost::weak_ptr<Body>> localRefs;
	std::unordered_map<long long, Parked> parked;
	// per-thread force and torque buffers
	std::vector<std::vector<Vector3r>> threadForce, threadTorque;
	// per-thread contacts for BulkResponse (armBulkRecording): the threads' blocks of pairs in order
	std::vector<std::vector<BulkEntry>> bulkEntries;
	long                                bulkArmedAt = -2, bulkRecordedAt = -2;
	shared_ptr<Ip2_ElastoPlasticAdhesiveMat_ElastoPlasticAdhesiveMat_ElastoPlasticAdhesivePhys> ip2;
	Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive*                              law = nullptr;
	Collider*                                                                                   collider = nullptr;
	Real      skinUsed = 0;
	int       maskUsed = 0;
	size_t    bodiesSeen = 0;
	bool      ready = false, restorePending = false;
	// the contacts put into the interaction container since the last step (SphereContactLoopMirror.cpp)
	std::unordered_set<long long>         mirrored;
	bool                                  allMirrored = false;
	// pair index by key and the pairs of each particle (CSR), built on demand for the current pair list
	std::unordered_map<long long, size_t> pairIndex;
	std::vector<size_t>                   pairsOfStart, pairsOf;
	bool                                  pairIndexValid = false;
	int       elasticIx = -1, plasticIx = -1, adhesionIx = -1, frictionIx = -1;

	//! Both bodies local, one of them a particle: a contact held here.
	bool particlePair(Body::id_t id1, Body::id_t id2) const
	{
		return id1 >= 0 && id2 >= 0 && id1 < (Body::id_t)localOf.size() && id2 < (Body::id_t)localOf.size() && localOf[id1] >= 0 && localOf[id2] >= 0
		        && (size_t(localOf[id1]) < nParticles || size_t(localOf[id2]) < nParticles);
	}
	//! The pair's key: (tool, particle) for a tool's contact, else (smaller id, larger id).
	long long pairKey(Body::id_t idA, Body::id_t idB) const
	{
		const bool toolA = size_t(localOf[idA]) >= nParticles, toolB = size_t(localOf[idB]) >= nParticles;
		if (toolA) return key(idA, idB);
		if (toolB) return key(idB, idA);
		return key(std::min(idA, idB), std::max(idA, idB));
	}
	static long long key(Body::id_t a, Body::id_t b) { return (static_cast<long long>(a) << 32) | static_cast<unsigned int>(b); }
	static Body::id_t firstOf(long long k) { return Body::id_t(k >> 32); }  // key's a
	static Body::id_t secondOf(long long k) { return Body::id_t(k & 0xffffffff); } // key's b
	void             setUp();                         // particles, collider mask, import of the generic path's contacts
	bool             gather();                        // false if the particle set changed
	bool             needsRebuild() const;
	void             rebuild();                       // the neighbour list, keeping every pair's state
	void             importGenericContacts();
	void             removeParticlePairs();           // from the container, keeping the others' order
	void             takeBackMirrors();
	void             mirror(size_t k);
	void             indexPairs();
	void             checkSyncAllowed() const;
	void             restoreSaved();
	void             setConstants(size_t k);          // pair constants from the generic path's Ip2
	int              materialIndex(const epa::PairConstants<Real>& c); // in materialConstants, added if new
	void             newContact(size_t k);            // a contact starts: constants, resumed history
	void             parkAll();                       // every pair with a history into parked (the particle set changes)
	bool             isCurrent(const Parked& q) const;
	void             energyIds();
	// tools (SphereContactLoopTools.cpp)
	void             setUpTools(int mask);            // which tools to hold; they leave the collider
	void             holdToolsAgain();                // after O.save: out of the collider again
	bool             gatherTools();                   // false if a tool changed
	bool             toolsMoved() const;              // a tool's point moved skin/2 since the build
	void             buildToolPairs(std::vector<Pair>& out) const; // candidates within r + skin, sorted
	tool::Contact    toolContact(const Tool& tool, int particle, bool real) const; // the tool's Ig2 functor's geometry
	//! One thread's sums over its block of pairs in a step.
	struct ThreadSums {
		std::vector<Vector3r>*  F = nullptr; // forces and torques per local body
		std::vector<Vector3r>*  T = nullptr;
		std::vector<BulkEntry>* bulkOut = nullptr;
		Real                    elastic = 0, plastic = 0, adhesion = 0, friction = 0;
		int                     contacts = 0;
	};
	//! The kinematics of a pair's two bodies in a step (body 1 a particle or a tool, body 2 a particle).
	struct PairMotion {
		const Vector3r *x1, *v1, *w1, *x2, *v2, *w2;
	};
	//! What every pair's step of a step reads (set before the threads' loop).
	struct StepSettings {
		Real dt = 0, slidingStopFraction = 0;
		bool track = false, keepSeparated = false;
	} step;
	//! One step of pair k's contact with this step's geometry (ScGeom::precompute, then the Law2's work):
	//! the law (cpp/ContactStep.hpp), its energies, and the forces into this thread's buffers.
	void lawStep(size_t k, bool isNew, Real h, const Vector3r& n, const Vector3r& contactPoint, const PairMotion& m, ThreadSums& s);
	void stepParticlePair(size_t k, ThreadSums& s);
	void stepToolPair(size_t k, ThreadSums& s);
};
REGISTER_SERIALIZABLE(SphereContactLoop);

} // namespace yade
