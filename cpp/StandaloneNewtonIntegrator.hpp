/*************************************************************************
*  yade_ext — StandaloneNewtonIntegrator: YADE's NewtonIntegrator for    *
*  scenes of standalone bodies, with their memory fetched ahead (#22)   *
*************************************************************************/
#pragma once

#include <pkg/dem/NewtonIntegrator.hpp>

namespace yade {

/*! With SphereContactLoop, NewtonIntegrator costs as much as the contacts in a row's step (session 19:
    1065 µs against 1363 µs for 3000 particles). perf puts 38 % and 24 % of its samples on the first
    loads from each Body and from its State: three heap objects per body (Body, State, Bound), read one
    after the other, that the contact records have pushed out of the caches. The integration of a body
    is long enough that the processor cannot start the next body's loads before it is done, so each
    body waits for its misses in turn (about 350 ns per body).

    This engine computes what NewtonIntegrator computes, statement for statement and in the same order
    (the same OpenMP loop over the bodies, the same energy terms added per body), for a scene without
    clumps, a periodic cell or bodies it would integrate with the aspherical rotation; it differs only
    in when memory is read:
    - a first pass over the bodies reads only their flags (a short loop whose loads overlap), which
      also decides whether this step is one it computes;
    - the integration pass asks for body i + prefetchDistance's State and Bound while it integrates
      body i.
    Any other scene is integrated by NewtonIntegrator::action itself (``fallbackBecause`` says why).
    ``engines.standard_engines`` puts it in NewtonIntegrator's place; it is a NewtonIntegrator (its
    attributes, its label ``newton``, isinstance checks) and its trajectories are NewtonIntegrator's
    bit for bit. */
class StandaloneNewtonIntegrator : public NewtonIntegrator {
public:
	void action() override;
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS_CTOR_PY(StandaloneNewtonIntegrator,NewtonIntegrator,"A :yref:`NewtonIntegrator` with the same arithmetic, statement for statement (its trajectories and energies are NewtonIntegrator's bit for bit), for scenes of standalone bodies: it reads each body's memory ahead of its integration (cpp/StandaloneNewtonIntegrator.hpp; the dense die's integration was latency-bound on the Body, State and Bound of each body). A scene with clumps, a periodic cell, or a body it would rotate with the aspherical integrator (:yref:`exactAsphericalRot<NewtonIntegrator.exactAsphericalRot>` and no rotation blocked) is integrated by NewtonIntegrator's own code (``fallbackBecause`` says why).",
		((int,prefetchDistance,8,,"Bodies ahead of the one being integrated whose State and Bound are requested from memory (0: none)."))
		((bool,baseCode,false,,"Integrate with NewtonIntegrator's own code (to compare: benchmarks/bench_integrator.py)."))
		((std::string,fallbackBecause,"",(Attr::readonly|Attr::noSave),"Why the last step was integrated by NewtonIntegrator's own code ('' if by this engine's)."))
		,
		/*ctor*/
		,
		/*py*/
	);
	// clang-format on
	DECLARE_LOGGER;

private:
	//! '' if every body is one this engine integrates (read from the bodies' flags), else why not
	std::string unsupported();
	void        integrate(Body& b, const Real& dt, bool trackEnergy);
	void        addEnergyTerm(const Real& val, const char* name, int& ix, bool reset);
	void        addEnergy(const Body& b, const State* state, const Vector3r& fluctVel, const Vector3r& f, const Vector3r& m);
};
REGISTER_SERIALIZABLE(StandaloneNewtonIntegrator);

} // namespace yade
