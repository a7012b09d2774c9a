/*************************************************************************
*  yade_ext — the geometry of a particle's contact with a facet, a box  *
*  or an axis-aligned wall, as YADE's Ig2 functors compute it, for      *
*  SphereContactLoop's tool contacts (issue 22)                          *
*************************************************************************/
#pragma once

#include <lib/base/Math.hpp>
#include <pkg/common/Box.hpp>
#include <pkg/common/Facet.hpp>
#include <pkg/common/Wall.hpp>

namespace yade {
namespace tool {

	//! What an Ig2 functor gives a sphere against a tool (body 1): whether it would make (or keep) the
	//! geometry, the overlap, the unit normal from the tool to the sphere and the contact point.
	struct Contact {
		bool     touches = false;
		Real     depth   = 0;
		Vector3r normal { Vector3r::Zero() };
		Vector3r contactPoint { Vector3r::Zero() };
	};

	/*! Ig2_Facet_Sphere_ScGeom::go with shrinkFactor 0, statement for statement (the same operations in the
	    same order, so the same bits): the branch vector in the facet's frame, the face, edge or vertex
	    nearest to the sphere's centre. ``real``: the contact exists already (its geometry is kept at any
	    distance); else only an overlap makes one. */
	inline Contact facetSphere(const Facet& facet, const Se3r& se31, const Vector3r& spherePos, Real sphereRadius, bool real)
	{
		Contact        out;
		const Matrix3r facetAxisT = se31.orientation.toRotationMatrix();
		const Matrix3r facetAxis  = facetAxisT.transpose();
		const Vector3r cl         = facetAxis * (spherePos - se31.position);
		Vector3r       normal     = facet.normal;
		Real           L          = normal.dot(cl);
		if (L < 0) {
			normal = -normal;
			L      = -L;
		}
		if (L > sphereRadius && !real) return out;
		Vector3r        cp = cl - L * normal;
		const Vector3r* ne = facet.ne;
		Real            bm = ne[0].dot(cp);
		int             m  = 0;
		for (int i = 1; i < 3; ++i) {
			const Real b = ne[i].dot(cp);
			if (bm < b) {
				bm = b;
				m  = i;
			}
		}
		const Real icr = facet.icr;
		Real       penetrationDepth;
		if (bm < icr) {
			penetrationDepth = sphereRadius - L;
			normal.normalize();
		} else {
			cp = cp + ne[m] * (icr - bm);
			if (cp.dot(ne[(m - 1 < 0) ? 2 : m - 1]) > icr) cp = facet.vu[m] * facet.vl[m];
			else if (cp.dot(ne[m = (m + 1 > 2) ? 0 : m + 1]) > icr) cp = facet.vu[m] * facet.vl[m];
			normal    = cl - cp;
			Real norm = normal.norm();
			normal /= norm;
			penetrationDepth = sphereRadius - norm;
		}
		if (!(penetrationDepth > 0 || real)) return out;
		out.touches      = true;
		out.depth        = penetrationDepth;
		out.normal       = facetAxisT * normal;
		out.contactPoint = spherePos - (sphereRadius - 0.5 * penetrationDepth) * out.normal;
		return out;
	}

	/*! Ig2_Box_Sphere_ScGeom::go (hertzian off), statement for statement: a centre inside the box is pushed
	    out through the nearest face; outside, towards the nearest point of the box. */
	inline Contact boxSphere(const Box& box, const Se3r& se31, const Vector3r& spherePos, Real sphereRadius, Real detectionFactor, bool real)
	{
		Contact        out;
		bool           inside   = true;
		const Vector3r extents  = box.extents;
		const Matrix3r boxAxisT = se31.orientation.toRotationMatrix();
		const Matrix3r boxAxis  = boxAxisT.transpose();
		const Vector3r relPos21 = spherePos - se31.position;
		Vector3r       c        = boxAxis * relPos21; // the centre in the box's frame, projected onto it if outside
		for (int i = 0; i < 3; ++i) {
			if (c[i] < -extents[i]) {
				c[i]   = -extents[i];
				inside = false;
			}
			if (c[i] > extents[i]) {
				c[i]   = extents[i];
				inside = false;
			}
		}
		if (inside) {
			Real minCBoxDist       = extents[0] - math::abs(c[0]);
			int  minCBoxDist_index = 0;
			for (int i = 1; i < 3; i++) {
				const Real tt = extents[i] - math::abs(c[i]);
				if (tt < minCBoxDist) {
					minCBoxDist       = tt;
					minCBoxDist_index = i;
				}
			}
			Vector3r normal_boxLocal           = Vector3r(0, 0, 0);
			normal_boxLocal[minCBoxDist_index] = (c[minCBoxDist_index] > 0) ? 1.0 : -1.0;
			Vector3r normal                    = boxAxisT * normal_boxLocal;
			normal.normalize();
			const Vector3r pt1     = spherePos + normal * minCBoxDist;
			const Vector3r pt2     = spherePos - normal * sphereRadius;
			Vector3r       normal2 = pt1 - pt2;
			normal2.normalize();
			out.touches      = true;
			out.contactPoint = 0.5 * (pt1 + pt2);
			out.depth        = (pt1 - pt2).norm();
			out.normal       = normal2;
			return out;
		}
		const Vector3r cOnBox_box    = boxAxisT * c;
		Vector3r       cOnBox_sphere = cOnBox_box - relPos21;
		const Real     depth         = sphereRadius - cOnBox_sphere.norm();
		if (-depth > sphereRadius * (detectionFactor - 1.) && !real) return out;
		const Vector3r pt1 = cOnBox_box + se31.position;
		cOnBox_sphere.normalize();
		const Vector3r pt2 = spherePos + cOnBox_sphere * sphereRadius;
		out.touches        = true;
		out.contactPoint   = 0.5 * (pt1 + pt2);
		out.depth          = depth;
		out.normal         = -cOnBox_sphere;
		return out;
	}

	//! Ig2_Wall_Sphere_ScGeom::go (hertzian off): the centre projected onto the plane.
	inline Contact wallSphere(const Wall& wall, const Vector3r& wallPos, const Vector3r& spherePos, Real radius, bool real)
	{
		Contact    out;
		const int  ax   = wall.axis;
		const Real dist = spherePos[ax] - wallPos[ax];
		if (!real && math::abs(dist) > radius) return out;
		out.contactPoint     = spherePos;
		out.contactPoint[ax] = wallPos[ax];
		if (wall.sense == 0) out.normal[ax] = dist > 0 ? 1. : -1.;
		else
			out.normal[ax] = wall.sense == 1 ? 1. : -1;
		out.depth   = -(math::abs(dist) - radius);
		out.touches = true;
		return out;
	}

} // namespace tool
} // namespace yade
