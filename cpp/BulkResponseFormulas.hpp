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

	/*! Geometry of one particle in the bulk model (docs/high-density.rst).

	    A particle of material radius R (the YADE sphere) is seen as the ball of an *apparent* radius
	    rho >= R from which each contact removes a cap of the height c that the contact removes from the
	    material sphere: c = R - t with t the distance of the contact plane from the centre (a sphere
	    pair's radical plane, t = (d^2 + R_i^2 - R_j^2) / (2 d), d the centre distance; a flat body's
	    surface, c = h the overlap). Growing rho puts the material the pairwise overlaps push out of the
	    caps back into the free surface (MDR's apparent-radius update, Zunker & Kamrin 2024, J. Mech. Phys.
	    Solids 183, 105492) without changing any c, so that one particle's growth never changes another's
	    state, and a contact starts (c = 0) and ends without a jump of the volume.

	    A cap of height c of the ball has volume pi c^2 (3 rho - c) / 3, flat area pi (2 rho c - c^2) =
	    d(volume)/dc and curved area 2 pi rho c; the caps of one particle are assumed not to overlap each
	    other (as in MDR). */
	template <typename Real> struct Cap {
		Real height;   //!< c, clipped to [0, 2 rho]
		Real volume;   //!< pi c^2 (3 rho - c) / 3
		Real flatArea; //!< pi (2 rho c - c^2): the contact flat
	};

	template <typename Real> constexpr Real pi() { return Real(3.141592653589793238462643383279502884L); }

	template <typename Real> Cap<Real> cap(Real rho, Real c)
	{
		if (!(c > 0)) return { 0, 0, 0 };
		c = std::min(c, 2 * rho);
		return { c, pi<Real>() * c * c * (3 * rho - c) / 3, pi<Real>() * c * (2 * rho - c) };
	}

	//! The radical plane of spheres 1, 2 at centre distance d, seen from each: the cap heights
	//! c_i = R_i - t_i (t_1 = d/2 + q, t_2 = d/2 - q, q = (R_1^2 - R_2^2) / (2 d): t_i the plane's distance
	//! from centre i) and s_i = dt_i/dd = -dc_i/dd, how far plane i moves when the centres move apart by
	//! dd (s_1 = 1/2 - q/d, s_2 = 1/2 + q/d: s_1 + s_2 = 1). Two divisions for both sides.
	template <typename Real> struct RadicalPlanes {
		Real c[2], s[2];
	};
	template <typename Real> RadicalPlanes<Real> radicalPlanes(Real R1, Real R2, Real d)
	{
		const Real q = (R1 * R1 - R2 * R2) / (2 * d), w = q / d;
		return { { R1 - (Real(0.5) * d + q), R2 - (Real(0.5) * d - q) }, { Real(0.5) - w, Real(0.5) + w } };
	}

	//! Bulk modulus kappa = E / (3 (1 - 2 nu)) of the particle's solid.
	template <typename Real> Real bulkModulus(Real E, Real nu) { return E / (3 * (1 - 2 * nu)); }

	//! The particle's state for an apparent radius rho and its caps' heights c[0..n).
	template <typename Real> struct ParticleGeometry {
		Real volume;      //!< V_geo = 4/3 pi rho^3 - sum of caps
		Real contactArea; //!< sum of the caps' flat areas
		Real totalArea;   //!< 4 pi rho^2 - sum pi c^2 (the curved caps replaced by their flats) = dV_geo/drho
		Real freeArea;    //!< 4 pi rho^2 - sum 2 pi rho c: the curved surface left
	};

	/*! Free-surface ratio psi = A_free / (A_free + A_contact) of a particle: its free curved surface
	    against the contact areas of the thesis's law (pi a^2, a the law's contact radius: with the
	    plastic pile-up of eq. 2.6, a^2 = 2 c^2 R0 h, 1.43 times the geometric flat), in [0, 1]. */
	template <typename Real> Real freeSurfaceRatio(Real freeArea, Real lawContactArea)
	{
		const Real f = std::max(Real(0), freeArea);
		if (!(f + lawContactArea > 0)) return 1;
		return f / (f + lawContactArea);
	}

	template <typename Real> ParticleGeometry<Real> particleGeometry(Real rho, const Real* c, std::size_t n)
	{
		const Real p = pi<Real>();
		Real       caps = 0, flats = 0, cut = 0, sumC = 0;
		for (std::size_t k = 0; k < n; ++k) {
			const Cap<Real> q = cap(rho, c[k]);
			caps += q.volume;
			flats += q.flatArea;
			cut += p * q.height * q.height;
			sumC += q.height;
		}
		return { 4 * p * rho * rho * rho / 3 - caps, flats, 4 * p * rho * rho - cut, 4 * p * rho * rho - 2 * p * rho * sumC };
	}

	/*! The apparent radius rho >= rho0 at which V_geo(rho) = V (the particle's volume), for fixed
	    caps. V_geo rises with rho while dV_geo/drho = totalArea > 0 (with the caps taken as disjoint it
	    could fall beyond), so the root is sought below that peak (or rhoMax): bisection safeguarded
	    Newton. Returns rho0 if V_geo(rho0) already holds V (no growth: plastic flow does not reverse);
	    the peak (or rhoMax) with *capped = true if no radius holds V. */
	template <typename Real> Real apparentRadius(Real V, Real rho0, Real rhoMax, const Real* c, std::size_t n, bool* capped)
	{
		*capped = false;
		if (particleGeometry(rho0, c, n).volume >= V) return rho0;
		Real hi = rhoMax;
		if (!(particleGeometry(hi, c, n).totalArea > 0)) { // the peak of V_geo lies below rhoMax
			Real lo = rho0;
			for (int it = 0; it < 200 && hi - lo > Real(1e-15) * rhoMax; ++it) {
				const Real mid = Real(0.5) * (lo + hi);
				(particleGeometry(mid, c, n).totalArea > 0 ? lo : hi) = mid;
			}
			hi = lo;
		}
		if (particleGeometry(hi, c, n).volume < V) {
			*capped = true;
			return hi;
		}
		Real lo = rho0, rho = rho0;
		for (int it = 0; it < 100; ++it) {
			const ParticleGeometry<Real> g = particleGeometry(rho, c, n);
			const Real                   f = g.volume - V;
			if (f < 0) lo = rho;
			else hi = rho;
			if (std::abs(f) <= Real(1e-14) * V || hi - lo <= Real(1e-15) * rhoMax) break;
			Real next = g.totalArea > 0 ? rho - f / g.totalArea : Real(0.5) * (lo + hi);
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
