/*************************************************************************
*  yade_ext — FlatAnnulus: the flat face of a punch over a disc or a ring  *
*************************************************************************/
#pragma once

#include <core/Shape.hpp>
#include <core/Aabb.hpp>
#include <core/Dispatching.hpp>
#include <pkg/common/Sphere.hpp>

namespace yade {

/*! The face of a punch under one region of a multi-level part: a flat ring between two circles in
    the body's local xy plane (a disc when innerRadius is 0), both sides solid. It is one surface:
    a face of several coplanar Facets is several to YADE's Ig2_Facet_Sphere_ScGeom (a sphere near an
    edge they share gets a face contact with one and an edge contact with the other, about twice the
    force), and a sphere sliding from one triangle to the next loses its contact and its history
    (the law starts a virgin contact at the same overlap, which puts energy into the balance). */
class FlatAnnulus : public Shape {
public:
	virtual ~FlatAnnulus() = default;
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS_CTOR(FlatAnnulus,Shape,"A flat ring in the body's local xy plane, centred on the body, between :yref:`innerRadius<FlatAnnulus.innerRadius>` and :yref:`outerRadius<FlatAnnulus.outerRadius>` (a disc when innerRadius is 0); a punch face of a multi-level part (yade_ext.scenarios.die3d.levels). Spheres touch it from either side (:yref:`Ig2_FlatAnnulus_Sphere_ScGeom`).",
		((Real,innerRadius,0,,"Radius of the inner circle [m]; 0: a disc."))
		((Real,outerRadius,0,,"Radius of the outer circle [m]."))
		,
		/* ctor */ createIndex();
	);
	// clang-format on
	REGISTER_CLASS_INDEX(FlatAnnulus, Shape);
};
REGISTER_SERIALIZABLE(FlatAnnulus);

//! Axis-aligned box of a FlatAnnulus: its outer circle's square, rotated with the body.
class Bo1_FlatAnnulus_Aabb : public BoundFunctor {
public:
	void go(const shared_ptr<Shape>& cm, shared_ptr<Bound>& bv, const Se3r& se3, const Body*) override;
	FUNCTOR1D(FlatAnnulus);
	// clang-format off
	YADE_CLASS_BASE_DOC(Bo1_FlatAnnulus_Aabb,BoundFunctor,"Creates/updates the :yref:`Aabb` of a :yref:`FlatAnnulus`.")
	// clang-format on
};
REGISTER_SERIALIZABLE(Bo1_FlatAnnulus_Aabb);

/*! Contact of a sphere with a FlatAnnulus, as YADE's facet contact (ScGeom, radius1 = 2 r, the
    contact point in the middle of the overlap): over the ring (the centre's distance from the axis
    between the two radii) the normal is the face's and the overlap r - |distance to the plane|;
    beyond it, the closest point of the nearer circle (the rim). */
class Ig2_FlatAnnulus_Sphere_ScGeom : public IGeomFunctor {
public:
	bool go(const shared_ptr<Shape>& cm1, const shared_ptr<Shape>& cm2, const State& state1, const State& state2, const Vector3r& shift2,
	        const bool& force, const shared_ptr<Interaction>& c) override;
	bool goReverse(const shared_ptr<Shape>& cm1, const shared_ptr<Shape>& cm2, const State& state1, const State& state2,
	               const Vector3r& shift2, const bool& force, const shared_ptr<Interaction>& c) override;
	// clang-format off
	YADE_CLASS_BASE_DOC(Ig2_FlatAnnulus_Sphere_ScGeom,IGeomFunctor,"Create/update the :yref:`ScGeom` of a :yref:`FlatAnnulus` and a :yref:`Sphere`: a face contact over the ring, a rim contact beyond it (both sides).")
	// clang-format on
	FUNCTOR2D(FlatAnnulus, Sphere);
	DEFINE_FUNCTOR_ORDER_2D(FlatAnnulus, Sphere);
};
REGISTER_SERIALIZABLE(Ig2_FlatAnnulus_Sphere_ScGeom);

} // namespace yade
