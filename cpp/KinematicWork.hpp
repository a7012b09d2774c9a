/*************************************************************************
*  yade_ext — KinematicWork: work done by bodies moved kinematically    *
*************************************************************************/
#pragma once

#include <core/GlobalEngine.hpp>

namespace yade {

/*! Energy put into a scene by bodies whose motion is imposed (non-dynamic, with a velocity), such
    as punches driven at constant speed. The contact energies of a step are those of the positions
    x(n) at which its forces F(n) are computed; the work that pairs with them is the integral of the
    force over the path up to x(n). Every step adds the trapezoid of the last interval,
    W += -1/2 (F(n-1) + F(n)) . v(n-1/2) dt(n-1), v(n-1/2) the velocity that moved the body from
    x(n-1) to x(n) over the previous step's dt (second order: the rectangle F(n) v dt, summed until issue 20, left a first-order error
    of about v dt F_max, 1.1e-4 of the input of a 60-particle die pressed at 5 m/s). An interval in
    which the body was dynamic adds nothing (its work is kinetic energy). Summing in C++ keeps this
    per-step work out of Python. Put it after the interaction loop and before the integrator. */
class KinematicWork : public GlobalEngine {
public:
	void action() override;
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS(KinematicWork,GlobalEngine,"Work [J] done on the scene by the bodies in :yref:`ids<KinematicWork.ids>` while they are non-dynamic (imposed velocity), up to the positions at which the current step's forces are computed: every step $W \\mathrel{+}= -\\tfrac12(F^{n-1}+F^n)\\cdot v^{n-1/2}\\,\\Delta t$ over the last interval (trapezoidal, so that it pairs with the contact energies of the step to second order), $F$ the force on the body (from :yref:`O.forces<Omega.forces>`, members' forces are in their own slots: list every member that carries contacts), $v^{n-1/2}$ the velocity that moved it there. Intervals in which the body was dynamic add nothing (their work is kinetic energy). Place after :yref:`InteractionLoop`, before :yref:`NewtonIntegrator`.",
		((vector<int>,ids,,,"Bodies whose work is summed."))
		((vector<int>,velocityOf,,,"For each of :yref:`ids<KinematicWork.ids>`, the body whose velocity and dynamic flag count (e.g. a clump of which ids[i] is a member); empty: the body itself."))
		((Real,work,0,,"Work done so far [J]."))
		((vector<Vector3r>,prevForce,,(Attr::readonly|Attr::hidden),"Force on each body at the previous step."))
		((vector<Vector3r>,prevVel,,(Attr::readonly|Attr::hidden),"Velocity each body was moved with from the previous step's position."))
		((vector<int>,prevKinematic,,(Attr::readonly|Attr::hidden),"Whether each body was moved kinematically from the previous step's position (1) or not (0)."))
		((Real,prevDt,0,(Attr::readonly|Attr::hidden),"The time step of the previous step (the length of the interval it moved the bodies over)."))
	);
	// clang-format on
};
REGISTER_SERIALIZABLE(KinematicWork);

} // namespace yade
