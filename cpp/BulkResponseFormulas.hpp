/*************************************************************************
*  yade_ext — pure functions of the high-density bulk response          *
*  (BulkResponse engine). No YADE types: testable without a scene.       *
*************************************************************************/
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace epa {
namespace bulk {

	/*! Geometry of one particle in the bulk model (docs/model/high-density.rst).

	    A particle of material radius R (the YADE sphere) is seen as the ball of an *apparent* radius
	    rho >= R cut by the planes of its contacts. The planes are those of the material geometry and
	    do not move when rho grows: a sphere pair's radical plane, at the distance
	    t = (d^2 + R_i^2 - R_j^2) / (2 d) from centre i (d the centre distance), and a flat body's own
	    surface, t = R - h (h the overlap). Growing rho puts the material the pairwise overlaps push out
	    of the caps back into the free surface (MDR's apparent-radius update, Zunker & Kamrin 2024,
	    J. Mech. Phys. Solids 183, 105492, sec. 3.3) without moving any neighbour's plane, so that one
	    particle's growth never changes another's state.

	    A cap of the ball beyond a plane at distance t < rho has height c = rho - t, volume
	    pi c^2 (2 rho + t) / 3 and flat area pi (rho^2 - t^2) = -d(volume)/dt; the caps of one particle
	    are assumed not to overlap each other (as in MDR). */
	template <typename Real> struct Cap {
		Real height;  //!< c = rho - t (0 if the plane misses the ball)
		Real volume;  //!< pi c^2 (2 rho + t) / 3
		Real flatArea; //!< pi (rho^2 - t^2): the contact flat
	};

	template <typename Real> constexpr Real pi() { return Real(3.141592653589793238462643383279502884L); }

	template <typename Real> Cap<Real> cap(Real rho, Real t)
	{
		if (!(t < rho)) return { 0, 0, 0 };
		const Real c = rho - t;
		return { c, pi<Real>() * c * c * (2 * rho + t) / 3, pi<Real>() * (rho - t) * (rho + t) };
	}

	//! Distance from centre i to the radical plane of spheres i, j at centre distance d.
	template <typename Real> Real radicalPlaneDistance(Real Ri, Real Rj, Real d) { return (d * d + Ri * Ri - Rj * Rj) / (2 * d); }

	//! s_i = dt_i/dd: how far plane i moves when the centres move apart by dd (s_i + s_j = 1).
	template <typename Real> Real radicalPlaneShare(Real Ri, Real Rj, Real d) { return Real(0.5) - (Ri * Ri - Rj * Rj) / (2 * d * d); }

	//! Bulk modulus kappa = E / (3 (1 - 2 nu)) of the particle's solid.
	template <typename Real> Real bulkModulus(Real E, Real nu) { return E / (3 * (1 - 2 * nu)); }

	//! The particle's state for an apparent radius rho and its planes t[0..n).
	template <typename Real> struct ParticleGeometry {
		Real volume;      //!< V_geo = 4/3 pi rho^3 - sum of caps
		Real contactArea; //!< sum of flat areas
		Real totalArea;   //!< 4 pi rho^2 - sum pi c^2 (the curved caps replaced by their flats)
		Real freeArea;    //!< dV_geo/drho = 4 pi rho^2 - sum 2 pi rho c (the curved surface left)
		Real psi() const  //!< free-surface ratio psi = (A_total - A_contact) / A_total, clipped to [0, 1]
		{
			if (!(totalArea > 0)) return 0;
			return std::min(Real(1), std::max(Real(0), (totalArea - contactArea) / totalArea));
		}
	};

	template <typename Real> ParticleGeometry<Real> particleGeometry(Real rho, const Real* t, std::size_t n)
	{
		const Real p = pi<Real>();
		Real       caps = 0, flats = 0, curvedCut = 0, sumC = 0;
		for (std::size_t k = 0; k < n; ++k) {
			const Cap<Real> c = cap(rho, t[k]);
			caps += c.volume;
			flats += c.flatArea;
			curvedCut += p * c.height * c.height;
			sumC += c.height;
		}
		return { 4 * p * rho * rho * rho / 3 - caps, flats, 4 * p * rho * rho - curvedCut, 4 * p * rho * rho - 2 * p * rho * sumC };
	}

	/*! The apparent radius rho >= rho0 at which V_geo(rho) = V (the particle's volume), for fixed
	    planes. V_geo rises with rho while curved surface is left (dV_geo/drho = freeArea > 0); with the
	    caps taken as disjoint it falls beyond, so the root is sought below that peak (or rhoMax):
	    bisection safeguarded Newton. Returns rho0 if V_geo(rho0) already holds V (no growth: plastic
	    flow does not reverse); the peak (or rhoMax) with *capped = true if no radius holds V. */
	template <typename Real> Real apparentRadius(Real V, Real rho0, Real rhoMax, const Real* t, std::size_t n, bool* capped)
	{
		*capped = false;
		if (particleGeometry(rho0, t, n).volume >= V) return rho0;
		Real hi = rhoMax;
		if (!(particleGeometry(hi, t, n).freeArea > 0)) { // the peak of V_geo lies below rhoMax
			Real lo = rho0;
			for (int it = 0; it < 200 && hi - lo > Real(1e-15) * rhoMax; ++it) {
				const Real mid = Real(0.5) * (lo + hi);
				(particleGeometry(mid, t, n).freeArea > 0 ? lo : hi) = mid;
			}
			hi = lo;
		}
		if (particleGeometry(hi, t, n).volume < V) {
			*capped = true;
			return hi;
		}
		Real lo = rho0, rho = rho0;
		for (int it = 0; it < 100; ++it) {
			const ParticleGeometry<Real> g = particleGeometry(rho, t, n);
			const Real                   f = g.volume - V;
			if (f < 0) lo = rho;
			else hi = rho;
			if (std::abs(f) <= Real(1e-14) * V || hi - lo <= Real(1e-15) * rhoMax) break;
			Real next = g.freeArea > 0 ? rho - f / g.freeArea : Real(0.5) * (lo + hi);
			if (!(next > lo && next < hi)) next = Real(0.5) * (lo + hi);
			rho = next;
		}
		return rho;
	}

	//! Volumetric strain of the solid epsilon = max(0, 1 - V_geo / V_ref) (V_ref: the volume at
	//! confinement) and its elastic energy U = kappa V_ref epsilon^2 / 2 (small strain), whose
	//! derivative -dU/dV_geo = kappa epsilon is the particle's bulk pressure.
	template <typename Real> Real volumetricStrain(Real Vgeo, Real Vref) { return std::max(Real(0), 1 - Vgeo / Vref); }

} // namespace bulk
} // namespace epa
