/*************************************************************************
*  yade_ext — KinematicWork: work done by bodies moved kinematically    *
*************************************************************************/
#pragma once

#include <core/GlobalEngine.hpp>

namespace yade {

/*! Energy put into a scene by bodies whose motion is imposed (non-dynamic, with a velocity), such
    as punches driven at constant speed: every step W += -F(n) . v dt with F the contact force on
    the body (the force the particles exert on it) and v its imposed velocity. Summing in C++ keeps
    this per-step work out of Python. Put it after the interaction loop and before the integrator. */
class KinematicWork : public GlobalEngine {
public:
	void action() override;
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS(KinematicWork,GlobalEngine,"Work [J] done on the scene by the bodies in :yref:`ids<KinematicWork.ids>` while they are non-dynamic (imposed velocity): every step $W \\mathrel{+}= -F\\cdot v\\,\\Delta t$, $F$ the force on the body (from :yref:`O.forces<Omega.forces>`, members' forces are in their own slots: list the member that carries the contact), $v$ its velocity. Dynamic bodies are skipped (their work is kinetic energy). Place after :yref:`InteractionLoop`, before :yref:`NewtonIntegrator`.",
		((vector<int>,ids,,,"Bodies whose work is summed."))
		((vector<int>,velocityOf,,,"For each of :yref:`ids<KinematicWork.ids>`, the body whose velocity and dynamic flag count (e.g. a clump of which ids[i] is a member); empty: the body itself."))
		((Real,work,0,,"Work done so far [J]."))
	);
	// clang-format on
};
REGISTER_SERIALIZABLE(KinematicWork);

} // namespace yade
