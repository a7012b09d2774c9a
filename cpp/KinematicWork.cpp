#include "KinematicWork.hpp"
#include <core/Scene.hpp>

namespace yade {

YADE_PLUGIN((KinematicWork));

void KinematicWork::action()
{
	scene->forces.sync();
	for (size_t i = 0; i < ids.size(); ++i) {
		const int               mover = i < velocityOf.size() ? velocityOf[i] : ids[i];
		const shared_ptr<Body>& b     = Body::byId(mover, scene);
		if (!b || b->isDynamic()) continue;
		work -= scene->forces.getForce(ids[i]).dot(b->state->vel) * scene->dt;
	}
}

} // namespace yade
