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

#include "ElastoPlasticAdhesiveFormulas.hpp"
#include <core/Dispatching.hpp>
#include <core/GlobalEngine.hpp>
#include <pkg/common/ElastMat.hpp>
#include <pkg/dem/FrictPhys.hpp>
#include <pkg/dem/ScGeom.hpp>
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
		,
		createIndex();
		,
		.add_property("mu",&ElastoPlasticAdhesivePhys::getMu,"Coulomb coefficient $\\mu_f$ (2.12) = :yref:`tangensOfFrictionAngle<FrictPhys.tangensOfFrictionAngle>`.")
	);
	// clang-format on
	Real getMu() const { return tangensOfFrictionAngle; }
	REGISTER_CLASS_INDEX(ElastoPlasticAdhesivePhys, FrictPhys);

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

/*! The contact law on ScGeom (sphere-sphere, wall/box/facet-sphere). */
class Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive : public LawFunctor {
	std::mutex                                              historyMutex;
	std::unordered_map<long long, size_t>                   historyIndex; // (id1,id2) -> position in separatedContacts
	bool                                                    historyIndexBuilt = false;
	static long long key(int a, int b) { return (static_cast<long long>(a) << 32) | static_cast<unsigned int>(b); }
	void             rebuildHistoryIndex();
	void             storeHistory(const shared_ptr<ElastoPlasticAdhesivePhys>& phys);
	void             resumeHistory(ElastoPlasticAdhesivePhys& phys);

public:
	bool go(shared_ptr<IGeom>& ig, shared_ptr<IPhys>& ip, Interaction* I) override;
	void postLoad(Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive&) { historyIndexBuilt = false; }
	int                countSeparated() const { return static_cast<int>(separatedContacts.size()); }
	boost::python::list separatedHistory() const;
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS_CTOR_PY(Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive,LawFunctor,"Elasto-plastic adhesive contact law of Shoaib (2011), chapter 2, as resolved by contact-law.md. Normal: Hertz (2.4) while $h\\le h_y$, then plastic (2.5) with history $h_0$; elastic unloading/reloading below $h_0$ (2.8–2.11); adhesion $-2\\sqrt{2\\pi wE^*}a^{3/2}$ on every branch. Tangential: incremental spring $k_s=8G^*a$ rotated with the contact, capped by $\\mu F_{crit}$. When the bodies separate ($h<0$) the interaction is deleted and its history kept in the law (see ``separatedHistory()``), resumed at re-contact (thesis 3.4) and saved with the scene. With :yref:`O.trackEnergy<Omega.trackEnergy>`, energies go to ``elasticStored`` (reset each step), ``plasticDissipation``, ``adhesionWork`` and ``frictionDissipation``.",
		((vector<shared_ptr<ElastoPlasticAdhesivePhys>>,separatedContacts,,Attr::hidden,"History of contacts whose bodies separated (interaction deleted), resumed when the same pair touches again."))
		((bool,keepSeparated,false,,"Keep interactions alive when the bodies separate (history stays in the interaction, no deletion); default: delete them and keep their history in the law (``separatedHistory()``)."))
		((int,elasticIx,-1,(Attr::hidden|Attr::noSave),"Energy tracker index"))
		((int,plasticIx,-1,(Attr::hidden|Attr::noSave),"Energy tracker index"))
		((int,adhesionIx,-1,(Attr::hidden|Attr::noSave),"Energy tracker index"))
		((int,frictionIx,-1,(Attr::hidden|Attr::noSave),"Energy tracker index"))
		,
		/*ctor*/,
		.def("countSeparated",&Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive::countSeparated,"Number of separated contacts whose history is kept.")
		.def("separatedHistory",&Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive::separatedHistory,"List of the :yref:`ElastoPlasticAdhesivePhys` of separated contacts (their history, keyed by id1, id2).")
	);
	// clang-format on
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
	void               action() override;
	// clang-format off
	DECLARE_LOGGER;
	YADE_CLASS_BASE_DOC(ElastoPlasticAdhesiveFaultCheck,GlobalEngine,"Raise, as an exception that stops the run, the first fault recorded by the :yref:`ElastoPlasticAdhesiveMat` functors during the step (invalid parameter of a material, non-finite overlap or force naming the two body ids). Put it right after :yref:`InteractionLoop`.");
	// clang-format on
};
REGISTER_SERIALIZABLE(ElastoPlasticAdhesiveFaultCheck);

} // namespace yade
