/*************************************************************************
*  yade_ext — StabilityCheck: the time step against the contacts that   *
*  exist, while the run goes (the start-of-run check cannot know them)   *
*************************************************************************/
#pragma once

#include <core/GlobalEngine.hpp>
#include <limits>

namespace yade {

/*! The start-of-run check (yade_ext.timestep.stability_limit) bounds every contact's stiffness at an
    assumed overlap of 0.2 R; dense compaction goes far beyond it (0.63 R at D = 0.85), where the
    elastic unloading stiffness 2 E* a0 of a contact grows with its largest contact radius a0. Every
    ``interval`` steps this engine evaluates the same bound on the contacts that exist: for each real
    ElastoPlasticAdhesivePhys contact the stiffest response it can give, k = max(kn, 2 E* a0) (a0 the
    largest contact radius reached, eqs. 2.6 and 2.8-2.11 of the thesis; the current Hertz radius if it
    never yielded), and dt_c = 2 / sqrt(Z k (1/m1 + 1/m2)) (Gershgorin for a particle with Z such
    contacts, leapfrog stable for omega dt < 2; non-dynamic bodies have 1/m = 0, clump members the
    mass of their clump). If O.dt exceeds the smallest dt_c, the run stops with an error (through
    ElastoPlasticAdhesiveFaultCheck, which must follow this engine) naming the pair, the overlap and
    the largest safe time-step factor, before the contact can blow up. */
class StabilityCheck : public GlobalEngine {
public:
	void action() override;
	//! Evaluate the bound now (also from Python): sets limit, stiffest, and returns limit [s].
	Real evaluate();
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS_CTOR_PY(StabilityCheck,GlobalEngine,"The time step checked during the run against the contacts that exist: every :yref:`interval<StabilityCheck.interval>` steps, for each real :yref:`ElastoPlasticAdhesivePhys` contact the stiffest response it can give, $k=\\max(k_n, 2E^*a_0)$ ($a_0$ the largest contact radius it reached, thesis 2.6 and 2.8–2.11; the Hertz radius if it never yielded), bounds the stable time step by $\\Delta t_c = 2/\\sqrt{(Z k + k_b) (1/m_1+1/m_2)}$ ($k_b$ = :yref:`bulkStiffness<ElastoPlasticAdhesivePhys.bulkStiffness>`, the high-density bulk response's row sum, 0 without it) (Gershgorin for $Z$ = :yref:`coordination<StabilityCheck.coordination>` such contacts; leapfrog is stable for $\\omega\\Delta t<2$; fixed bodies $1/m=0$, clump members their clump's mass). If :yref:`O.dt<Omega.dt>` exceeds the smallest $\\Delta t_c$ the run stops (through :yref:`ElastoPlasticAdhesiveFaultCheck`, which must come after this engine) with an error naming the two bodies, the overlap and the largest safe time-step factor. The same bound as the start-of-run check (``yade_ext.timestep.stability_limit``), on actual contacts instead of an assumed overlap of 0.2 R.",
		((int,interval,100,,"Check every this many steps (the overlaps of a dense compaction change over thousands). Must be >= 1."))
		((Real,coordination,12,,"$Z$: contacts per particle assumed at the stiffest contact's stiffness (12, as the start-of-run check). Must be >= 1."))
		((Real,timestepFactor,0,,"$f_t$ of the run's time step (eq. 3.3), so that the error can give the largest safe factor $f_t\\,\\Delta t_c/\\Delta t$; 0 = unknown."))
		((Real,limit,std::numeric_limits<Real>::infinity(),Attr::readonly,"$\\min\\Delta t_c$ [s] at the last check (inf without contacts)."))
		((Real,smallestLimit,std::numeric_limits<Real>::infinity(),Attr::readonly,"Smallest :yref:`limit<StabilityCheck.limit>` over all the checks so far [s]."))
		((std::string,stiffest,"",Attr::readonly,"The contact that set :yref:`limit<StabilityCheck.limit>` at the last check."))
		((long,checks,0,Attr::readonly,"Number of checks made."))
		,
		/*ctor*/,
		.def("evaluate",&StabilityCheck::evaluate,"Evaluate the bound on the current contacts (without stopping); returns :yref:`limit<StabilityCheck.limit>`.")
	);
	// clang-format on
	DECLARE_LOGGER;
};
REGISTER_SERIALIZABLE(StabilityCheck);

} // namespace yade
