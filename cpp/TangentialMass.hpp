/*************************************************************************
*  yade_ext — the bodies' inertia against a tangential impulse at a      *
*  contact point (the 'sliding' friction model's regularisation)         *
*************************************************************************/
#pragma once

#include <core/Body.hpp>
#include <core/Scene.hpp>
#include <core/State.hpp>

namespace yade {
namespace epa {

	//! Upper bound of 1/m_eff of a body for a tangential impulse at a contact point a distance r from
	//! its centre: 1/m if it can translate, + r^2/I_min if it can rotate; 0 if it does not move. Used by
	//! the Law2 and SphereContactLoop alike.
	inline Real inverseTangentialMass(const Body& b, const Vector3r& contactPoint, Scene* scene)
	{
		const Body* mover = &b;
		if (b.isClumpMember()) mover = Body::byId(b.clumpId, scene).get();
		if (!mover || !mover->isDynamic()) return 0;
		const State& s   = *mover->state;
		Real         inv = 0;
		if ((s.blockedDOFs & State::DOF_XYZ) != State::DOF_XYZ && s.mass > 0) inv += 1 / s.mass;
		if ((s.blockedDOFs & State::DOF_RXRYRZ) != State::DOF_RXRYRZ) {
			const Real Imin = s.inertia.minCoeff();
			if (Imin > 0) inv += (contactPoint - s.pos).squaredNorm() / Imin;
		}
		return inv;
	}

} // namespace epa
} // namespace yade
