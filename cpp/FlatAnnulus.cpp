#include "FlatAnnulus.hpp"
#include <core/Scene.hpp>
#include <pkg/common/Sphere.hpp>
#include <pkg/dem/ScGeom.hpp>

namespace yade {

YADE_PLUGIN((FlatAnnulus)(Bo1_FlatAnnulus_Aabb)(Ig2_FlatAnnulus_Sphere_ScGeom));

void Bo1_FlatAnnulus_Aabb::go(const shared_ptr<Shape>& cm, shared_ptr<Bound>& bv, const Se3r& se3, const Body*)
{
	if (!bv) bv = shared_ptr<Bound>(new Aabb);
	Aabb*          aabb = static_cast<Aabb*>(bv.get());
	const Real     r    = static_cast<FlatAnnulus*>(cm.get())->outerRadius;
	const Matrix3r rot  = se3.orientation.toRotationMatrix();
	// the ring lies in the plane of the local x and y axes: its extent along each world axis
	Vector3r half;
	for (int i = 0; i < 3; ++i)
		half[i] = r * std::sqrt(rot(i, 0) * rot(i, 0) + rot(i, 1) * rot(i, 1));
	aabb->min = se3.position - half;
	aabb->max = se3.position + half;
}

bool Ig2_FlatAnnulus_Sphere_ScGeom::go(
        const shared_ptr<Shape>&       cm1,
        const shared_ptr<Shape>&       cm2,
        const State&                   state1,
        const State&                   state2,
        const Vector3r&                shift2,
        const bool&                    force,
        const shared_ptr<Interaction>& c)
{
	const FlatAnnulus* ring   = static_cast<FlatAnnulus*>(cm1.get());
	const Real         r      = static_cast<Sphere*>(cm2.get())->radius;
	const Matrix3r     toWorld = state1.se3.orientation.toRotationMatrix();
	const Vector3r     centre  = toWorld.transpose() * (state2.se3.position + shift2 - state1.se3.position); // local
	const Real         rho     = std::hypot(centre[0], centre[1]);
	Vector3r           closest(0, 0, 0); // the ring's point nearest the centre, local
	if (rho >= ring->innerRadius && rho <= ring->outerRadius) {
		closest = Vector3r(centre[0], centre[1], 0);
	} else {
		const Real edge = rho < ring->innerRadius ? ring->innerRadius : ring->outerRadius;
		// at the axis of a ring every point of the inner circle is nearest: take the one on local x
		const Vector3r dir = rho > 0 ? Vector3r(centre[0] / rho, centre[1] / rho, 0) : Vector3r(1, 0, 0);
		closest            = edge * dir;
	}
	Vector3r   branch   = centre - closest;
	const Real distance = branch.norm();
	if (distance > r && !c->isReal() && !force) return false;
	// a centre in the plane over the ring (distance 0): the normal is the face's
	const Vector3r normalLocal      = distance > 0 ? Vector3r(branch / distance) : Vector3r(0, 0, 1);
	const Real     penetrationDepth = r - distance;
	if (!(penetrationDepth > 0 || c->isReal())) return false;
	const bool         isNew = !c->geom;
	shared_ptr<ScGeom> scm   = isNew ? shared_ptr<ScGeom>(new ScGeom()) : YADE_PTR_CAST<ScGeom>(c->geom);
	const Vector3r     normal = toWorld * normalLocal;
	scm->contactPoint         = state2.se3.position + shift2 - (r - 0.5 * penetrationDepth) * normal;
	scm->penetrationDepth     = penetrationDepth;
	scm->radius1              = 2 * r; // as Ig2_Facet_Sphere_ScGeom (hertzian=False): a flat face of twice the sphere's radius
	scm->radius2              = r;
	if (isNew) c->geom = scm;
	scm->precompute(state1, state2, scene, c, normal, isNew, shift2, false /* avoidGranularRatcheting: sphere-sphere only */);
	return true;
}

bool Ig2_FlatAnnulus_Sphere_ScGeom::goReverse(
        const shared_ptr<Shape>&       cm1,
        const shared_ptr<Shape>&       cm2,
        const State&                   state1,
        const State&                   state2,
        const Vector3r&                shift2,
        const bool&                    force,
        const shared_ptr<Interaction>& c)
{
	c->swapOrder();
	return go(cm2, cm1, state2, state1, -shift2, force, c);
}

} // namespace yade
