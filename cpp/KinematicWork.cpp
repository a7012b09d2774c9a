#include "KinematicWork.hpp"
#include <core/Scene.hpp>

namespace yade {

YADE_PLUGIN((KinematicWork));

void KinematicWork::action()
{
	scene->forces.sync();
	const size_t n = ids.size();
	if (prevForce.size() != n) { // first step, or ids changed: no previous interval
		prevForce.assign(n, Vector3r::Zero());
		prevVel.assign(n, Vector3r::Zero());
		prevKinematic.assign(n, 0);
	}
	for (size_t i = 0; i < n; ++i) {
		const int               mover = i < velocityOf.size() ? velocityOf[i] : ids[i];
		const shared_ptr<Body>& b     = Body::byId(mover, scene);
		const Vector3r          F     = scene->forces.getForce(ids[i]);
		// the interval x(n-1) -> x(n), if the body was moved kinematically over it
		if (prevKinematic[i]) work -= 0.5 * (prevForce[i] + F).dot(prevVel[i]) * prevDt;
		// what the integrator does with it next (x(n) -> x(n+1)), for the next step's interval
		prevForce[i]     = F;
		prevKinematic[i] = (b && !b->isDynamic()) ? 1 : 0;
		prevVel[i]       = b ? b->state->vel : Vector3r::Zero();
	}
	prevDt = scene->dt; // the step about to move the bodies
}

} // namespace yade
