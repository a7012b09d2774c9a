/*************************************************************************
*  yade_ext — elasto-plastic adhesive contact law for metal powders     *
*  M. Shoaib, "Discrete element simulation of elasto-plastic shock      *
*  waves in high-velocity compaction", KTH 2011, chapters 2-3;          *
*  open choices resolved by shared/docs/contact-law.md.                  *
*                                                                        *
*  One family: Mat -> Phys -> Ip2 (x2) -> Law2, plus a GlobalEngine     *
*  that turns faults detected inside the (OpenMP) interaction loop into *
*  a Python exception.                                                   *
*************************************************************************/
#pragma once

#include "ContactStep.hpp"
#include "ElastoPlasticAdhesiveFormulas.hpp"
#include <core/Body.hpp>
#include <core/Dispatching.hpp>
#include <boost/weak_ptr.hpp>
#include <core/GlobalEngine.hpp>
#include <pkg/common/ElastMat.hpp>
#include <pkg/dem/FrictPhys.hpp>
#include <pkg/dem/ScGeom.hpp>
#include <atomic>
#include <mutex>
#include <unordered_map>

namespace yade {

/*! Material: an elastic-perfectly plastic, adhesive metal (thesis ch. 2).
    density, young, poisson and frictionAngle are FrictMat's. */
class ElastoPlasticAdhesiveMat : public FrictMat {
public:
	virtual ~ElastoPlasticAdhesiveMat() = default;
	//! Throws std::invalid_argument (Python ValueError) naming the first invalid parameter.
	void validate() const;
	void postLoad(ElastoPlasticAdhesiveMat&) { validate(); }
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS_CTOR(ElastoPlasticAdhesiveMat,FrictMat,"Elastic-perfectly plastic adhesive material of Shoaib (2011), chapter 2: Hertz elastic loading (2.4), Storåkers plastic loading (2.5), Mesarovic–Johnson elastic unloading with adhesion (2.8–2.11) and Coulomb friction (2.12). :yref:`density<Material.density>` [kg/m³], :yref:`young<ElastMat.young>` $E$ [Pa], :yref:`poisson<ElastMat.poisson>` $\\nu$ [-] and :yref:`frictionAngle<FrictMat.frictionAngle>` [rad] ($\\mu_f=\\tan$ frictionAngle) are those of :yref:`FrictMat`. Invalid values raise ValueError naming the parameter.",
		((Real,yieldStress,146e6,Attr::triggerPostLoad,"Yield stress $\\sigma$ [Pa] (thesis 2.3; aluminium 146 MPa). The contact yields at $\\sigma_y=\\min(\\sigma_p,\\sigma_q)$. Must be > 0."))
		((Real,workOfAdhesion,0,Attr::triggerPostLoad,"Work of adhesion $w$ [J/m²] (thesis 2.11; 0.5 J/m² in the thesis, 0 = no adhesion). Mixed as $\\sqrt{w_1 w_2}$. Must be ≥ 0."))
		((Real,c2,1.43,Attr::triggerPostLoad,"Plastic constraint factor $c^2$ [-] of (2.5), (2.6); 1.43 for an ideally plastic material. Pairs use the value of the material with the smaller yield stress. Must be > 0."))
		((std::string,frictionModel,"spring",Attr::triggerPostLoad,"Tangential model: ``'spring'`` (incremental Mindlin spring $k_s=8G^*a$ capped by $\\mu F_{crit}$, contact-law.md) or ``'sliding'`` (the thesis's eq. 2.12 as written: $F_t=-\\mu F_{crit}\\hat t$ opposing the relative tangential velocity, no sticking; regularised at small slip speed, see :yref:`Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive.slidingStopFraction`). Two materials in contact must use the same model; a :yref:`FrictMat` partner takes ours."))
		((std::string,highDensity,"none",Attr::triggerPostLoad,"High-density model of the particles made of this material: ``'none'`` (the thesis's pairwise law alone; default, every thesis reproduction) or ``'bulk'`` (the pairwise law plus a per-particle bulk response once the particle's free surface is used up, after Zunker & Kamrin's MDR model, J. Mech. Phys. Solids 183, 2024; computed by :yref:`BulkResponse`, which must be in O.engines). Two spheres in contact must use the same value; walls, facets and boxes are rigid flats for it."))
		((Real,psiB,0.5,Attr::triggerPostLoad,"$\\psi_b$ [-]: free-surface ratio below which a particle's bulk response starts (``highDensity='bulk'``; MDR's bulk trigger). Must be in (0, 1)."))
		,
		createIndex();
	);
	// clang-format on
	REGISTER_CLASS_INDEX(ElastoPlasticAdhesiveMat, FrictMat);
};
REGISTER_SERIALIZABLE(ElastoPlasticAdhesiveMat);

/*! Per-contact physics: pair constants (set once by the Ip2) and the contact's history. */
class ElastoPlasticAdhesivePhys : public FrictPhys {
public:
	virtual ~ElastoPlasticAdhesivePhys() = default;
	//! Pair constants with their derived values, computed once (after the Ip2 or after O.load).
	const epa::PairConstants<Real>& constants() const;
	epa::NormalHistory<Real> history() const { return { maxOverlap, yielded }; }
	//! Copy the history (and accumulated energies) of another contact of the same pair.
	void resumeFrom(const ElastoPlasticAdhesivePhys& old);
	//! The history and outputs as epa::advanceContact's plain variables (their normalForce left 0: a step
	//! computes it), and back (normalForce as the vector along ``normal``, on body 2). The Law2 and
	//! SphereContactLoop's exchange with the interaction container use these two.
	epa::ContactVariables<Real, Vector3r> variables() const;
	void                                  storeVariables(const epa::ContactVariables<Real, Vector3r>& v, const Vector3r& normal);
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS_CTOR_PY(ElastoPlasticAdhesivePhys,FrictPhys,"Physics of an :yref:`ElastoPlasticAdhesiveMat` contact: pair constants computed once by the Ip2 and the history ($h_0$, $a_0$, yielded, energies) that the law keeps across separation. :yref:`normalForce<NormShearPhys.normalForce>` and :yref:`shearForce<NormShearPhys.shearForce>` are those applied on body 2; :yref:`kn<NormPhys.kn>` is the current tangent normal stiffness, :yref:`ks<NormShearPhys.ks>` $=8G^*a$.",
		// pair constants
		((Real,R0,0,Attr::readonly,"Effective radius $R_0$ [m] (2.1); $R$ of the sphere against a flat body."))
		((Real,Estar,0,Attr::readonly,"Effective Young's modulus $E^*$ [Pa] (2.2)."))
		((Real,Gstar,0,Attr::readonly,"Effective shear modulus $G^*$ [Pa], $1/G^*=(2-\\nu_p)/G_p+(2-\\nu_q)/G_q$ (Mindlin)."))
		((Real,sigmaY,0,Attr::readonly,"Contact yield stress $\\sigma_y=\\min(\\sigma_p,\\sigma_q)$ [Pa] (2.3)."))
		((Real,c2,1.43,Attr::readonly,"Plastic constraint factor $c^2$ [-] (2.5)."))
		((Real,workOfAdhesion,0,Attr::readonly,"Work of adhesion of the pair $w=\\sqrt{w_1w_2}$ [J/m²] (2.11)."))
		((Real,yieldOverlap,0,Attr::readonly,"Overlap at first yield $h_y=R_0(9\\pi c^2\\sigma_y/2E^*)^2$ [m], where $F_e=F_p$."))
		// history
		((bool,yielded,false,Attr::readonly,"Whether the contact has ever loaded plastically."))
		((Real,maxOverlap,0,Attr::readonly,"$h_0$ [m]: largest overlap reached in plastic loading (valid when yielded)."))
		((Real,maxContactRadius,0,Attr::readonly,"$a_0=\\sqrt{2c^2R_0h_0}$ [m] (2.6)."))
		((Real,residualOverlap,0,Attr::readonly,"$h_{res}=h_0-2p_0a_0/E^*$ [m]: permanent deformation of the contact (overlap at which it opens)."))
		((Real,overlap,0,Attr::readonly,"Current overlap $h$ [m]."))
		((Real,contactRadius,0,Attr::readonly,"Current contact radius $a$ [m] of the active branch."))
		((int,branch,0,Attr::readonly,"Active branch: 0 open, 1 elastic (Hertz 2.4), 2 plastic (2.5), 3 elastic unloading/reloading (2.11)."))
		((Real,normalForceNoAdhesion,0,Attr::readonly,"$F_{crit}=F_n+F_{ad}\\ge 0$ [N]: normal force without its adhesive term (the friction limit is $\\mu F_{crit}$)."))
		((Real,adhesionForce,0,Attr::readonly,"$F_{ad}=2\\sqrt{2\\pi wE^*}a^{3/2}$ [N] (2.11), subtracted from the normal force."))
		((Real,elasticEnergy,0,Attr::readonly,"Elastic energy stored in the contact [J] (normal closed form + tangential $|F_t|^2/2k_s$)."))
		((Real,plasticDissipation,0,Attr::readonly,"Energy dissipated plastically by this contact so far [J] (closed form in $h_0$)."))
		((Real,adhesionWork,0,Attr::readonly,"Net work absorbed by the adhesive traction $-\\int F_{ad}\\,dh$ [J] (negative while adhesion pulls the surfaces together)."))
		((Real,frictionDissipation,0,Attr::readonly,"Energy dissipated by Coulomb sliding at this contact so far [J]."))
		((Real,prevAdhesionForce,0,(Attr::readonly | Attr::hidden),"Adhesive force at the previous step [N] (for the trapezoidal adhesion work)."))
		((Real,prevOverlap,0,(Attr::readonly | Attr::hidden),"Overlap at the previous step [m]."))
		((bool,started,false,(Attr::readonly | Attr::hidden),"Whether the law has already processed this contact (history looked up)."))
		((bool,valid,true,Attr::readonly,"False if the Ip2 found an invalid parameter; the law then applies no force and the run stops with the error."))
		((int,id1,-1,Attr::readonly,"Id of body 1 (smaller id) of the pair, key of the history kept across separation."))
		((int,id2,-1,Attr::readonly,"Id of body 2 (larger id) of the pair."))
		((int,frictionModel,0,Attr::readonly,"Tangential model of the pair: 0 = spring, 1 = sliding (see :yref:`ElastoPlasticAdhesiveMat.frictionModel`)."))
		((Real,bulkForce,0,Attr::readonly,"Repulsive normal force of the bulk response at this contact [N] (:yref:`BulkResponse`; 0 without it), applied on top of :yref:`normalForce<NormShearPhys.normalForce>`."))
		((Real,bulkStiffness,0,Attr::readonly,"Row-sum bound of the bulk response's stiffness at this contact [N/m] (:yref:`BulkResponse`; used by :yref:`StabilityCheck`)."))
		((bool,separated,false,Attr::readonly,"True while the bodies are apart and the law keeps this history for a re-contact (the interaction was deleted)."))
		,
		createIndex();
		,
		.add_property("mu",&ElastoPlasticAdhesivePhys::getMu,"Coulomb coefficient $\\mu_f$ (2.12) = :yref:`tangensOfFrictionAngle<FrictPhys.tangensOfFrictionAngle>`.")
	);
	// clang-format on
	Real getMu() const { return tangensOfFrictionAngle; }
	REGISTER_CLASS_INDEX(ElastoPlasticAdhesivePhys, FrictPhys);

	// Not serialized: which law instance has registered this contact in its history, and the
	// bodies the history belongs to (a history dies with either body: ids can be reused).
	const void*        registeredBy = nullptr;
	boost::weak_ptr<Body> body1, body2;

private:
	mutable epa::PairConstants<Real> cachedConstants;
	mutable bool                     constantsCached = false;
};
REGISTER_SERIALIZABLE(ElastoPlasticAdhesivePhys);

/*! Pair constants for two ElastoPlasticAdhesiveMat bodies (2.1-2.3 + the spec's mixing rules). */
class Ip2_ElastoPlasticAdhesiveMat_ElastoPlasticAdhesiveMat_ElastoPlasticAdhesivePhys : public IPhysFunctor {
public:
	void go(const shared_ptr<Material>& m1, const shared_ptr<Material>& m2, const shared_ptr<Interaction>& I) override;
	// clang-format off
	YADE_CLASS_BASE_DOC(Ip2_ElastoPlasticAdhesiveMat_ElastoPlasticAdhesiveMat_ElastoPlasticAdhesivePhys,IPhysFunctor,"Create :yref:`ElastoPlasticAdhesivePhys` for two :yref:`ElastoPlasticAdhesiveMat` bodies: $R_0$ (2.1, $R$ of the sphere if the other body is not a sphere), $E^*$ (2.2), $\\sigma_y=\\min$ (2.3), $w=\\sqrt{w_1w_2}$, $\\mu=\\min$, $c^2$ of the softer material.");
	// clang-format on
	FUNCTOR2D(ElastoPlasticAdhesiveMat, ElastoPlasticAdhesiveMat);
};
REGISTER_SERIALIZABLE(Ip2_ElastoPlasticAdhesiveMat_ElastoPlasticAdhesiveMat_ElastoPlasticAdhesivePhys);

/*! Our material against YADE's FrictMat (walls, boxes, facets made with ordinary materials):
    the FrictMat body is elastic (infinite yield stress) and non-adhesive (w = 0). */
class Ip2_FrictMat_ElastoPlasticAdhesiveMat_ElastoPlasticAdhesivePhys : public IPhysFunctor {
public:
	void go(const shared_ptr<Material>& m1, const shared_ptr<Material>& m2, const shared_ptr<Interaction>& I) override;
	// clang-format off
	YADE_CLASS_BASE_DOC(Ip2_FrictMat_ElastoPlasticAdhesiveMat_ElastoPlasticAdhesivePhys,IPhysFunctor,"Create :yref:`ElastoPlasticAdhesivePhys` between a :yref:`FrictMat` body and an :yref:`ElastoPlasticAdhesiveMat` body (either order). The FrictMat side never yields ($\\sigma=\\infty$) and has no adhesion ($w=0$, hence none for the pair).");
	// clang-format on
	FUNCTOR2D(FrictMat, ElastoPlasticAdhesiveMat);
};
REGISTER_SERIALIZABLE(Ip2_FrictMat_ElastoPlasticAdhesiveMat_ElastoPlasticAdhesivePhys);

/*! The contact law on ScGeom (sphere-sphere, wall/box/facet-sphere).

    History lifecycle (contact-law.md, 'History across separation'): the law registers every contact
    it has processed in ``contactHistory`` (live and separated ones), keyed by the pair of body ids and
    bound to the two Body objects. A new interaction of a pair resumes the registered history if both
    bodies are still the same objects; a history dies with either body (erase, O.bodies.clear(), ids
    reused) and is purged. It survives separation (interaction deleted by the law), O.interactions.erase
    or clear (the registered history is resumed at re-contact) and O.save/O.load (saved with the law).
    A new law instance (O.engines replaced) starts empty: ``adoptHistory(oldLaw)`` takes it over
    (yade_ext.engines.replace_engines does it). */
class Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive : public LawFunctor {
	std::mutex                            historyMutex;
	std::unordered_map<long long, size_t> historyIndex; // (id1,id2) -> position in contactHistory
	bool                                  historyIndexBuilt = false;
	bool                                  warnedUnknownContact = false;
	static long long key(int a, int b) { return (static_cast<long long>(a) << 32) | static_cast<unsigned int>(b); }
	void             rebuildHistoryIndex(); // under historyMutex
	bool             isCurrent(const ElastoPlasticAdhesivePhys& p) const; // both bodies still the same objects
	void             registerContact(ElastoPlasticAdhesivePhys& phys, const shared_ptr<IPhys>& ip, const Interaction& I);
	// Energy tracker slots are looked up once per step, by the first thread, outside YADE's
	// findId (not safe inside the OpenMP loop: it reads its name map outside its critical section).
	std::mutex        energyMutex;
	std::atomic<long> energyIdsIter { -1 };
	void              ensureEnergyIds();
	Vector3r          contactPointShear(const ScGeom& geom, const Interaction& I) const;

public:
	//! What BulkResponse needs of a contact in this step, recorded here while the contact's objects are
	//! in cache: walking the interaction container again costs BulkResponse three dependent heap reads per
	//! interaction (3/4 of its time in benchmarks/bench_bulk.py).
	struct BulkEntry {
		ElastoPlasticAdhesivePhys* phys;
		int                        linIx; // the interaction's place in the container: the order of a walk through it
		Body::id_t                 id1, id2;
		Real                       overlap, contactRadius;
		Vector3r                   normal, contactPoint;
	};
	//! BulkResponse, after its step iter: record the contacts of step iter + 1 (threads: the most OpenMP threads).
	void armBulkRecording(long iter, int threads);
	//! The contacts recorded in step iter in the container's order, if the whole step was recorded; else false.
	bool bulkEntriesOf(long iter, std::vector<BulkEntry>& out) const;

private:
	std::vector<std::vector<BulkEntry>> bulkEntries;     // per OpenMP thread
	std::vector<long>                   bulkEntriesIter; // per thread: the step its entries belong to
	long                                bulkArmedAt = -2;
	std::atomic<bool>                   bulkOverflow { false }; // a thread beyond the buffers: the step is not complete
	void                                recordForBulk(ElastoPlasticAdhesivePhys& phys, const ScGeom& geom, const Interaction& I);

public:
	bool go(shared_ptr<IGeom>& ig, shared_ptr<IPhys>& ip, Interaction* I) override;
	void postLoad(Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive&) { historyIndexBuilt = false; }
	void preSave(Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive&) { purgeHistory(); }
	//! Drop the histories of pairs of which a body no longer exists (or was replaced). Returns how many.
	int                 purgeHistory();
	int                 countSeparated();
	boost::python::list separatedHistory();
	//! Take over the contact history of another instance (e.g. the law of the engines being replaced).
	void                adoptHistory(const shared_ptr<Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive>& other);
	//! Take over kept histories of separated pairs given as Phys (SphereContactLoop.separatedHistory() of the engines
	//! being replaced); a pair this law already keeps stays as it is.
	void                adoptSeparated(const boost::python::list& histories);
	//! The separated contacts, current ones only (for recorders), after a purge.
	std::vector<shared_ptr<ElastoPlasticAdhesivePhys>> separatedContacts();
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS_CTOR_PY(Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive,LawFunctor,"Elasto-plastic adhesive contact law of Shoaib (2011), chapter 2, as resolved by contact-law.md. Normal: Hertz (2.4) while $h\\le h_y$, then plastic (2.5) with history $h_0$; elastic unloading/reloading below $h_0$ (2.8–2.11); adhesion $-2\\sqrt{2\\pi wE^*}a^{3/2}$ on every branch. Tangential (:yref:`ElastoPlasticAdhesiveMat.frictionModel`): ``'spring'``, an incremental spring $k_s=8G^*a$ rotated with the contact, scaled by $a_{new}/a_{old}$ when the contact shrinks, capped by $\\mu F_{crit}$; or ``'sliding'`` (2.12), $-\\mu F_{crit}$ along the slip velocity. When the bodies separate ($h<0$) the interaction is deleted and its history kept in the law (``separatedHistory()``), resumed at re-contact (thesis 3.4) and saved with the scene; a history dies with either body. With :yref:`O.trackEnergy<Omega.trackEnergy>`, energies go to ``elasticStored`` (reset each step), ``plasticDissipation``, ``adhesionWork`` and ``frictionDissipation``; the tangential bookkeeping is exact for the leapfrog scheme (work $-\\tfrac12(F_t^{n-1}+F_t^n)\\cdot\\Delta u$ minus the change of $|F_t|^2/2k_s$).",
		((vector<shared_ptr<ElastoPlasticAdhesivePhys>>,contactHistory,,Attr::hidden,"Histories of the contacts this law has processed (live and separated), resumed when the same pair of bodies touches again."))
		((bool,keepSeparated,false,,"Keep interactions alive when the bodies separate (history stays in the interaction, no deletion); default: delete them and keep their history in the law (``separatedHistory()``)."))
		((Real,slidingStopFraction,0.1,,"Regularisation of the ``'sliding'`` model at small slip speed: $|F_t|=\\min(\\mu F_{crit},\\ \\beta\\, m_{eff}|v_t|/\\Delta t)$ with $\\beta$ this fraction and $m_{eff}$ the contact's effective tangential mass. Below the crossover speed Coulomb sliding would stop the slip within $1/\\beta$ steps, and an explicit scheme would overshoot (chatter); the cap removes at most the fraction $\\beta$ of the relative tangential velocity per step (stable for up to $\\approx 2/\\beta$ contacts acting on one body). Must be in (0, 1]."))
		((int,historyPurgeInterval,1000,,"Purge the histories of erased bodies every this many steps (also before O.save and whenever the history is read)."))
		((int,elasticIx,-1,(Attr::hidden|Attr::noSave),"Energy tracker index"))
		((int,plasticIx,-1,(Attr::hidden|Attr::noSave),"Energy tracker index"))
		((int,adhesionIx,-1,(Attr::hidden|Attr::noSave),"Energy tracker index"))
		((int,frictionIx,-1,(Attr::hidden|Attr::noSave),"Energy tracker index"))
		,
		/*ctor*/,
		.def("countSeparated",&Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive::countSeparated,"Number of separated contacts whose history is kept (after a purge).")
		.def("separatedHistory",&Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive::separatedHistory,"List of the :yref:`ElastoPlasticAdhesivePhys` of separated contacts (their history, keyed by id1, id2), after a purge.")
		.def("adoptSeparated",&Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive::adoptSeparated,"Keep these histories of separated pairs (:yref:`ElastoPlasticAdhesivePhys` with id1 < id2, e.g. ``SphereContactLoop.separatedHistory()`` of engines being replaced: ``engines.replace_engines`` does it) for the pairs' next contacts; pairs already kept here stay as they are.")
		.def("purgeHistory",&Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive::purgeHistory,"Drop the histories whose bodies no longer exist; returns how many were dropped.")
		.def("adoptHistory",&Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive::adoptHistory,"Take over the contact histories of another instance of this law (when O.engines are replaced).")
		.def("countHistory",&Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive::countHistory,"Number of histories kept (live and separated contacts), after a purge.")
	);
	// clang-format on
	int countHistory()
	{
		purgeHistory();
		return static_cast<int>(contactHistory.size());
	}
	FUNCTOR2D(ScGeom, ElastoPlasticAdhesivePhys);
	DECLARE_LOGGER;
};
REGISTER_SERIALIZABLE(Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive);

/*! Functors run inside InteractionLoop's OpenMP loop, where an exception would abort the process.
    They record faults (invalid parameters, non-finite overlap/force) here instead; this engine,
    placed after InteractionLoop, raises the first one as an exception, which stops the run and
    reaches Python (O.run(wait=True), O.wait(), O.step()). */
class ElastoPlasticAdhesiveFaultCheck : public GlobalEngine {
public:
	static void        report(const std::string& message); // thread-safe; first fault wins
	static bool        pending();
	static std::string take();
	//! The message of the last fault raised by action() and not yet taken (empty if none): YADE's
	//! O.wait() loses an exception thrown before it starts waiting; yade_ext.runner.run_steps checks this.
	static std::string takeRaised();
	void               action() override;
	// clang-format off
	DECLARE_LOGGER;
	YADE_CLASS_BASE_DOC_ATTRS_CTOR_PY(ElastoPlasticAdhesiveFaultCheck,GlobalEngine,"Raise, as an exception that stops the run, the first fault recorded by the :yref:`ElastoPlasticAdhesiveMat` functors during the step (invalid parameter of a material, non-finite overlap or force naming the two body ids). Put it right after :yref:`InteractionLoop`. Also purges the law's histories of erased bodies every :yref:`Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive.historyPurgeInterval` steps.",
		/*attrs*/,
		/*ctor*/,
		.def("takeRaised",&ElastoPlasticAdhesiveFaultCheck::takeRaised,"Message of the last fault raised (and forget it); '' if none. ``O.run(n, True)`` can miss an exception raised in the run's first step (YADE's ``O.wait()`` returns without checking when the run has already stopped): ``yade_ext.runner.run_steps`` raises it.").staticmethod("takeRaised")
	);
	// clang-format on
};
REGISTER_SERIALIZABLE(ElastoPlasticAdhesiveFaultCheck);

} // namespace yade
