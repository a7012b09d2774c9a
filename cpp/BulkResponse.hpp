/*************************************************************************
*  yade_ext — BulkResponse: the high-density option of the contact law  *
*  (ElastoPlasticAdhesiveMat.highDensity = 'bulk')                       *
*************************************************************************/
#pragma once

#include "ElastoPlasticAdhesive.hpp"
#include <core/Body.hpp>
#include <core/GlobalEngine.hpp>
#include <boost/weak_ptr.hpp>
#include <vector>

namespace yade {


/*! Above D ~ 0.8 the thesis's pairwise law counts the solid twice: the material of every overlap
    stays in both spheres, contacts of one particle overlap each other, and P(D) keeps the slope of the
    plastic law instead of rising towards the solid's bulk modulus. This engine adds, per particle, the
    bulk response of Zunker & Kamrin's MDR model (J. Mech. Phys. Solids 183, 2024, 105492; LAMMPS
    GRANULAR ``mdr``), built on the thesis's law instead of MDR's normal law:

    - each particle (sphere of material radius R, volume V = 4/3 pi R^3) is the ball of an apparent
      radius rho from which each contact removes a cap of the height c it removes from the material
      sphere (BulkResponseFormulas.hpp: c = R - t, t the distance of the radical plane, or c = h
      against a flat body); while its free-surface ratio psi = A_free / (A_free + A_contact) (the
      ball's curved surface left against the contact areas pi a^2 of the thesis's law, a its contact
      radius, eq. 2.6 with the plastic pile-up) is at least psi_b (ElastoPlasticAdhesiveMat.psiB), rho grows
      so that V_geo(rho) = V: the material the overlaps push out of the caps goes to the free surface;
    - once psi < psi_b the particle is confined (``activated``, for good): rho stays, and the solid is
      compressed elastically, epsilon = max(0, 1 - V_geo / V), pressure p = kappa epsilon with
      kappa = E / (3 (1 - 2 nu)), energy U = kappa V epsilon^2 / 2;
    - every contact of such a particle gets the normal force -dU/dd = p A s (A = pi (2 rho c - c^2)
      its flat's area, s = -dc/dd: 1/2 for equal spheres, 1 against a flat body), summed over both
      sides of a sphere pair.

    The force derives from U at fixed rho, and rho changes only while U = 0, so the bulk term stores
    energy and dissipates none: with O.trackEnergy, U goes to ``bulkStored`` (reset every step) and the
    balance closes to the integrator's O(dt^2). It runs after InteractionLoop (it needs this step's
    overlaps of all the contacts of a particle) and before ElastoPlasticAdhesiveFaultCheck (it reports
    through it); it does nothing when no material has highDensity = 'bulk', so that every run without
    the option is bit for bit the thesis's law. The pairwise law is unchanged (MDR instead splits the
    displacement between its plastic and bulk parts: here the two add). A contact exists for it when
    the material spheres touch (c = 0 then, so that U has no jump when contacts come and go); rho - R
    is reported (``largestGrowth``). */
class BulkResponse : public GlobalEngine {
	//! A contact with its bulk sides: side k (the cap it cuts from body id[k]) exists when hasSide[k], with
	//! the cap's height c[k] [m] (c = R - t, or h against a flat body) and s[k] = -dc/dd.
	struct Contact {
		Contact() {} // emplace_back() would zero the record first (a rep stos per contact), then addContact writes every field
		ElastoPlasticAdhesivePhys* phys; // a contact of the interaction container, or nullptr for
		long                       pair; // a particle pair of SphereContactLoop (its index there), -1 otherwise
		Body::id_t                 id[2];
		bool                       hasSide[2]; // body k has the bulk option
		bool                       flat[2];    // body k is not a sphere
		Real                       c[2], s[2];
		Vector3r                   normal, contactPoint; // of the container's contact (copied: applyForces need not read its geometry)
	};
	std::vector<Contact>                 contacts;
	// The sides of each body in one array (compressed rows, in the order the sides were found: the sums
	// over a body's caps keep their order): body id's cap heights are sideHeight[sideStart[id] ..
	// sideStart[id+1]) and their |s| sideSlope[...] at the same places. updateParticles reads only these
	// rows and per-body arrays (no jump to a side elsewhere), applyForces only the contacts' own sides.
	std::vector<int>                     sideStart;
	std::vector<Real>                    sideHeight, sideSlope;
	std::vector<Real>                    bodyLawArea; // per body: the sum of pi a^2 over its sides (in the order found)
	std::vector<int>                     scratch;     // indexSides' next free place per body
	std::vector<Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive::BulkEntry> entries;     // this step's contacts as the law recorded them
	std::vector<Vector3r>                bodyForce;   // applyForces: the bulk force on each body id
	std::vector<boost::weak_ptr<Body>>   owner;       // the body each state belongs to (not saved: re-bound after O.load)
	std::vector<const Body*>             ownerBody;   // owner's address, to check it without locking the weak pointer
	std::vector<char>                    bound;       // owner[id] has been set since the last O.load
	std::vector<Real>                    stiffnessRow; // (kappa / V) sum over the body's contacts of A s (confined bodies)
	std::vector<const ElastoPlasticAdhesiveMat*> bodyMaterial; // per body: its bulk material, nullptr if none (this step)
	std::vector<Real>                    bodyRadius;   // per body: its sphere radius, 0 if not a sphere (this step)
	int                                  energyIx = -1;
	bool                                 anyBulkMaterial() const;
	void                                 gather(Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive* law);
	void addContact(ElastoPlasticAdhesivePhys* phys, long pair, Body::id_t id1, Body::id_t id2, Real h, Real contactRadius, const Vector3r& normal,
	                const Vector3r& contactPoint);
	void                                 indexSides(size_t nb);
	static Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive* lawOf(const Scene& scene);
	void                                 updateParticles();
	void                                 applyForces();

public:
	void action() override;
	//! Per-body values as lists indexed by body id (0 where a body has no state).
	boost::python::list psiList() const { return toList(freeSurfaceRatio); }
	static boost::python::list toList(const std::vector<Real>& v);
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS_CTOR_PY(BulkResponse,GlobalEngine,"High-density bulk response of the particles whose material has :yref:`highDensity<ElastoPlasticAdhesiveMat.highDensity>` = ``'bulk'`` (after Zunker & Kamrin's MDR model, J. Mech. Phys. Solids 183, 2024; LAMMPS GRANULAR ``mdr``), on top of the thesis's pairwise law. A particle of material radius $R$ and volume $V$ is the ball of an apparent radius $\\rho\\ge R$ from which each contact removes a cap of the height $c$ it removes from the material sphere ($c=R-t$, $t$ the distance of a sphere pair's radical plane; $c=h$ against a flat body). While its free-surface ratio $\\psi=A_{free}/(A_{free}+\\sum\\pi a^2)$ (the ball's curved surface left, against the contact areas of the thesis's law, $a$ its contact radius) is at least $\\psi_b$ (:yref:`psiB<ElastoPlasticAdhesiveMat.psiB>`), $\\rho$ grows so that the ball less its caps keeps $V$; once $\\psi<\\psi_b$ the particle is confined for good and its solid is compressed elastically: $\\varepsilon=\\max(0,1-V_{geo}/V_{ref})$, $p=\\kappa\\varepsilon$, $\\kappa=E/(3(1-2\\nu))$, $U=\\kappa V_{ref}\\varepsilon^2/2$; each of its contacts gets the repulsive normal force $pAs$ ($A=\\pi(2\\rho c-c^2)$ the flat's area, $s=-\\partial c/\\partial d$: 1/2 for equal spheres, 1 against a flat), summed over both sides. The force is $-\\partial U/\\partial d$ at fixed $\\rho$ and $\\rho$ changes only while $U=0$: stored, not dissipated (``bulkStored`` with :yref:`O.trackEnergy<Omega.trackEnergy>`). Place it right after :yref:`InteractionLoop` (before :yref:`ElastoPlasticAdhesiveFaultCheck`); it does nothing without such a material. State is per body id and saved with the scene.",
		((vector<Real>,apparentRadius,,Attr::readonly,"$\\rho$ [m] per body id (0: no state yet)."))
		((vector<int>,activated,,Attr::readonly,"1 once the body's free surface fell below $\\psi_b$ (bulk response on, $\\rho$ frozen), per body id."))
		((vector<Real>,referenceVolume,,Attr::readonly,"$V_{ref}$ [m³] per body id: the volume of the ball less its caps when the body was confined ($V$ after an exact growth; less if no apparent radius could hold $V$, see :yref:`nCapped<BulkResponse.nCapped>`), from which its strain counts."))
		((vector<int>,capped_,,(Attr::readonly|Attr::hidden),"1 if the body was confined because no apparent radius could hold its volume."))
		((vector<Real>,freeSurfaceRatio,,Attr::readonly,"$\\psi$ [-] per body id at the last step."))
		((vector<Real>,geometricVolume,,Attr::readonly,"$V_{geo}$ [m³]: the volume of the ball less its caps per body id at the last step."))
		((vector<Real>,volumetricStrain,,Attr::readonly,"$\\varepsilon$ [-] per body id at the last step."))
		((vector<Real>,pressure,,Attr::readonly,"$p=\\kappa\\varepsilon$ [Pa] per body id at the last step."))
		((Real,stored,0,Attr::readonly,"$\\sum U$ [J] at the last step."))
		((Real,largestGrowth,0,Attr::readonly,"Largest $(\\rho-R)/R$ at the last step [-]."))
		((Real,growthLimit,1.5,,"$\\rho\\le$ growthLimit $R$ (MDR's limit); a particle that would need more is confined. Must be > 1."))
		((int,nActivated,0,Attr::readonly,"Number of confined particles at the last step."))
		((int,nCapped,0,Attr::readonly,"Number of particles confined because no apparent radius below :yref:`growthLimit<BulkResponse.growthLimit>` $R$ (or the peak of the disjoint-cap volume) could hold their volume: the model's geometry is then outside its validity for them (their strain counts from the volume they had)."))
		((int,nParticles,0,Attr::readonly,"Number of particles with the bulk option at the last step."))
		((bool,scanContainer,false,,"Find the contacts by walking the interaction container (and SphereContactLoop's pairs) every step instead of taking those the law (and the loop) recorded while it processed them (the same contacts in the same order, hence the same result; the walk is slower: for tests)."))
		((bool,lawRecorded,false,(Attr::readonly|Attr::noSave),"The last step took its contacts from the records the law and :yref:`SphereContactLoop` kept in their passes (false: it walked the interaction container and the loop's pairs: the first step, after O.load or a change of O.engines, or with scanContainer)."))
		,
		/*ctor*/,
		.def("psi",&BulkResponse::psiList,"Free-surface ratio per body id (list).")
	);
	// clang-format on
	DECLARE_LOGGER;
};
REGISTER_SERIALIZABLE(BulkResponse);

} // namespace yade
