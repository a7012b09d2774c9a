/*************************************************************************
*  yade_ext — elasto-plastic adhesive contact law of Shoaib (KTH 2011)   *
*  Pure functions of the law: no YADE types, no simulation state.        *
*  Used by the Law2 functor and exposed to Python (yade_ext._contact_law) *
*  so that every branch can be tested against its closed form.           *
*                                                                        *
*  Equation numbers (2.x, 3.x) are those of the thesis; choices the      *
*  thesis leaves open follow shared/docs/contact-law.md (the spec).      *
*************************************************************************/
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

namespace yade {
namespace epa {

	// Physical role 1: pair constants, computed once per contact (in the Ip2).
	template <class R> struct PairConstants {
		R R0 {};     // effective radius R0 (2.1) [m]
		R Estar {};  // effective Young's modulus E* (2.2) [Pa]
		R Gstar {};  // effective shear modulus G* (Mindlin) [Pa]
		R sigmaY {}; // contact yield stress sigma_y (2.3) [Pa]
		R c2 {};     // plastic constraint factor c^2 (2.5, 2.6) [-]
		R w {};      // work of adhesion w [J/m^2]
		R mu {};     // Coulomb coefficient mu_f (2.12) [-]
		// derived (see derive())
		R p0 {};            // uniform contact pressure p0 = 3 sigma_y [Pa]
		R hertzCoeff {};    // 4/3 E* sqrt(R0) (2.4) [N/m^1.5]
		R plasticStiff {};  // k = 6 pi c^2 sigma_y R0 (2.5, 2.7) [N/m]
		R adhesionCoeff {}; // 2 sqrt(2 pi w E*) (2.11) [N/m^1.5]
		R yieldOverlap {};  // h_y = R0 (9 pi c^2 sigma_y / (2 E*))^2 [m]
	};

	template <class R> inline R pi() { return R(3.141592653589793238462643383279502884L); }

	// R0 of (2.1). A flat body (wall, box face, facet) has an infinite radius: R0 = R of the other.
	template <class R> inline R effectiveRadius(R Rp, R Rq)
	{
		if (std::isinf(Rp)) return Rq;
		if (std::isinf(Rq)) return Rp;
		return Rp * Rq / (Rp + Rq);
	}
	// E* of (2.2).
	template <class R> inline R effectiveModulus(R Ep, R nup, R Eq, R nuq) { return R(1) / ((R(1) - nup * nup) / Ep + (R(1) - nuq * nuq) / Eq); }
	// Mindlin's effective shear modulus: 1/G* = (2 - nu_p)/G_p + (2 - nu_q)/G_q, G = E / (2 (1 + nu)).
	template <class R> inline R effectiveShearModulus(R Ep, R nup, R Eq, R nuq)
	{
		const R Gp = Ep / (R(2) * (R(1) + nup)), Gq = Eq / (R(2) * (R(1) + nuq));
		return R(1) / ((R(2) - nup) / Gp + (R(2) - nuq) / Gq);
	}
	// Mixing rules of the spec: sigma_y = min (2.3), w = sqrt(w1 w2), mu = min(mu1, mu2).
	template <class R> inline R mixedYieldStress(R sp, R sq) { return std::min(sp, sq); }
	template <class R> inline R mixedAdhesionWork(R wp, R wq) { return std::sqrt(wp * wq); }
	template <class R> inline R mixedFriction(R mup, R muq) { return std::min(mup, muq); }

	template <class R> inline void derive(PairConstants<R>& k)
	{
		k.p0            = R(3) * k.sigmaY;
		k.hertzCoeff    = R(4) / R(3) * k.Estar * std::sqrt(k.R0);
		k.plasticStiff  = R(6) * pi<R>() * k.c2 * k.sigmaY * k.R0;
		k.adhesionCoeff = R(2) * std::sqrt(R(2) * pi<R>() * k.w * k.Estar);
		const R q       = R(9) * pi<R>() * k.c2 * k.sigmaY / (R(2) * k.Estar);
		k.yieldOverlap  = k.R0 * q * q;
	}

	template <class R> inline PairConstants<R> makePairConstants(R R0, R Estar, R Gstar, R sigmaY, R c2, R w, R mu)
	{
		PairConstants<R> k;
		k.R0     = R0;
		k.Estar  = Estar;
		k.Gstar  = Gstar;
		k.sigmaY = sigmaY;
		k.c2     = c2;
		k.w      = w;
		k.mu     = mu;
		derive(k);
		return k;
	}

	// Physical role 2: normal force branches, each a pure function of the overlap h [m].
	// Elastic, Hertz (2.4): Fe = 4/3 E* sqrt(R0) h^1.5, a^2 = R0 h.
	template <class R> inline R hertzForce(const PairConstants<R>& k, R h) { return h > 0 ? k.hertzCoeff * h * std::sqrt(h) : R(0); }
	template <class R> inline R hertzContactRadius(const PairConstants<R>& k, R h) { return h > 0 ? std::sqrt(k.R0 * h) : R(0); }
	// Plastic, Storakers (2.5, 2.6): Fp = 6 pi c^2 sigma_y R0 h = pi p0 a^2, a^2 = 2 c^2 R0 h.
	template <class R> inline R plasticForce(const PairConstants<R>& k, R h) { return h > 0 ? k.plasticStiff * h : R(0); }
	template <class R> inline R plasticContactRadius(const PairConstants<R>& k, R h) { return h > 0 ? std::sqrt(R(2) * k.c2 * k.R0 * h) : R(0); }
	// Residual (permanent) overlap after full elastic unloading from h0: h_res = h0 - 2 p0 a0 / E* (2.10 with a = 0).
	// The same with a0 = plasticContactRadius(k, h0) already at hand (the law's plastic step has it).
	template <class R> inline R residualOverlapAt(const PairConstants<R>& k, R h0, R a0) { return h0 - R(2) * k.p0 * a0 / k.Estar; }
	template <class R> inline R residualOverlap(const PairConstants<R>& k, R h0) { return residualOverlapAt(k, h0, plasticContactRadius(k, h0)); }

	// Mesarovic-Johnson elastic unloading/reloading below h0 (2.8-2.11, without the adhesive term):
	// s = (h0 - h) E* / (2 p0 a0) = sqrt(1 - (a/a0)^2); a = a0 sqrt(1 - s^2);
	// Fu = 2 p0 a0^2 [asin(a/a0) - (a/a0) sqrt(1 - (a/a0)^2)];   s >= 1: no contact.
	template <class R> struct UnloadingPoint {
		R force;
		R radius;
		R a0 { 0 }, s { 0 }, x { 0 }, asinX { 0 }; // of the formula above, for elasticEnergy (0 off the open curve)
	};
	template <class R> inline UnloadingPoint<R> unloading(const PairConstants<R>& k, R h0, R h)
	{
		const R a0 = plasticContactRadius(k, h0);
		if (a0 <= 0) return { R(0), R(0) };
		const R s = (h0 - h) * k.Estar / (R(2) * k.p0 * a0);
		if (s >= R(1)) return { R(0), R(0) };
		if (s <= R(0)) return { pi<R>() * k.p0 * a0 * a0, a0, a0, R(0), R(1), pi<R>() / R(2) }; // = Fp(h0): continuous with plastic loading (x = 1)
		const R x     = std::sqrt(R(1) - s * s); // a / a0
		const R asinX = std::asin(x);
		return { R(2) * k.p0 * a0 * a0 * (asinX - x * s), a0 * x, a0, s, x, asinX };
	}

	// Physical role 3: adhesion (the last term of 2.11), applied on every branch with its own a.
	template <class R> inline R adhesionForce(const PairConstants<R>& k, R a) { return a > 0 ? k.adhesionCoeff * a * std::sqrt(a) : R(0); }

	// The contact's history: the only state the normal law needs.
	template <class R> struct NormalHistory {
		R    h0 { 0 };         // largest overlap reached once plastic [m]
		bool yielded { false }; // has the contact ever been plastic?
	};

	enum class Branch : int { Open = 0, Elastic = 1, Plastic = 2, Unloading = 3 };

	template <class R> struct NormalResponse {
		R      force;     // Fn = Fcrit - Fad: the force applied, positive = repulsive [N]
		R      forceNoAdhesion; // Fcrit >= 0: the force without its adhesive term [N]
		R      adhesion;  // Fad(a) >= 0, subtracted from Fcrit [N]
		R      radius;    // contact radius a of the active branch [m]
		Branch branch;
		UnloadingPoint<R> unloaded {}; // the unloading branch's point (its asin is reused by elasticEnergy)
	};

	// The normal law, (2.4)-(2.11) with the spec's yield rule. Advances the history when loading plastically.
	template <class R> inline NormalResponse<R> normalResponse(const PairConstants<R>& k, NormalHistory<R>& hist, R h)
	{
		NormalResponse<R> r { R(0), R(0), R(0), R(0), Branch::Open };
		if (!hist.yielded) {
			if (h <= 0) return r;
			if (h <= k.yieldOverlap) { // virgin and elastic while Fe <= Fp (forces without adhesion)
				r.forceNoAdhesion = hertzForce(k, h);
				r.radius          = hertzContactRadius(k, h);
				r.branch          = Branch::Elastic;
			} else {
				hist.yielded = true;
				hist.h0      = h;
			}
		}
		if (hist.yielded) {
			if (h >= hist.h0) { // plastic (re)loading raises h0 and a0
				hist.h0           = h;
				r.forceNoAdhesion = plasticForce(k, h);
				r.radius          = plasticContactRadius(k, h);
				r.branch          = Branch::Plastic;
			} else {
				const UnloadingPoint<R> u = unloading(k, hist.h0, h);
				if (u.radius <= 0) return r;
				r.forceNoAdhesion = u.force;
				r.radius          = u.radius;
				r.branch          = Branch::Unloading;
				r.unloaded        = u;
			}
		}
		r.adhesion = k.w > 0 ? adhesionForce(k, r.radius) : R(0);
		r.force    = r.forceNoAdhesion - r.adhesion;
		return r;
	}

	// Friction limit (LAMMPS' get_fncrit): |Ft| <= mu Fcrit with Fcrit = Fn + Fad >= 0 (never |Fn|).
	template <class R> inline R frictionLimit(const PairConstants<R>& k, const NormalResponse<R>& r) { return k.mu * std::max(r.forceNoAdhesion, R(0)); }
	// Mindlin tangential stiffness ks = 8 G* a.
	template <class R> inline R tangentialStiffness(const PairConstants<R>& k, R a) { return R(8) * k.Gstar * a; }

	// Energies of the non-adhesive normal force (closed forms; state functions of the history).
	// Elastic energy stored in the contact: the work the contact gives back when unloaded from h to
	// the end of contact along its current reversible curve.
	// On the unloading curve from a0, at s = (h0 - h)/delta and x = a/a0 = sqrt(1 - s^2) (delta = h0 - h_res):
	// int_{h_res}^{h} Fu dh' = 2 p0 a0^2 delta [x - s asin(x) - x^3/3]
	template <class R> inline R unloadingEnergy(const PairConstants<R>& k, R a0, R s, R x, R asinX)
	{
		const R delta = R(2) * k.p0 * a0 / k.Estar;
		return R(2) * k.p0 * a0 * a0 * delta * (x - s * asinX - x * x * x / R(3));
	}
	// The elastic energy at h of a yielded contact, on its unloading curve from h0 whose a0 = plasticContactRadius(k, h0) is given
	template <class R> inline R unloadingCurveEnergy(const PairConstants<R>& k, const NormalHistory<R>& hist, R h, R a0)
	{
		if (a0 <= 0) return R(0);
		const R delta = R(2) * k.p0 * a0 / k.Estar; // h0 - h_res
		R       s     = (hist.h0 - std::min(h, hist.h0)) / delta;
		if (s >= R(1)) return R(0);
		s         = std::max(s, R(0));
		const R x = std::sqrt(R(1) - s * s);
		// at s = 0 (h = h0: the plastic dissipation's closed form at every plastic step) asin(x) = asin(1) is
		// multiplied by s = 0 in unloadingEnergy: the value does not matter, and the asin is not computed
		return unloadingEnergy(k, a0, s, x, s > 0 ? std::asin(x) : pi<R>() / R(2));
	}
	template <class R> inline R elasticEnergy(const PairConstants<R>& k, const NormalHistory<R>& hist, R h)
	{
		if (!hist.yielded) return h > 0 ? R(0.4) * k.hertzCoeff * h * h * std::sqrt(h) : R(0); // int_0^h Fe = 8/15 E* sqrt(R0) h^2.5
		return unloadingCurveEnergy(k, hist, h, plasticContactRadius(k, hist.h0));
	}
	// The same energy at the point r that normalResponse found at h: on the unloading branch from its
	// own s, x = a/a0 and asin(x) (one asin per contact and step instead of two; s there is
	// (h0 - h) E*/(2 p0 a0), here (h0 - h)/delta: equal but for the last bit), elsewhere as above.
	template <class R> inline R elasticEnergy(const PairConstants<R>& k, const NormalHistory<R>& hist, R h, const NormalResponse<R>& r)
	{
		if (r.branch != Branch::Unloading) return elasticEnergy(k, hist, h);
		const UnloadingPoint<R>& u = r.unloaded;
		return unloadingEnergy(k, u.a0, u.s, u.x, u.asinX);
	}
	// Work done on the contact along virgin loading to h0 (Hertz to h_y, then plastic).
	template <class R> inline R loadingWork(const PairConstants<R>& k, R h0)
	{
		const R hy = k.yieldOverlap;
		if (h0 <= hy) return h0 > 0 ? R(0.4) * k.hertzCoeff * h0 * h0 * std::sqrt(h0) : R(0);
		return R(0.4) * k.hertzCoeff * hy * hy * std::sqrt(hy) + R(0.5) * k.plasticStiff * (h0 * h0 - hy * hy);
	}
	// Energy dissipated plastically by a contact with history hist: loading work minus what unloading returns.
	template <class R> inline R plasticDissipation(const PairConstants<R>& k, const NormalHistory<R>& hist)
	{
		if (!hist.yielded) return R(0);
		return loadingWork(k, hist.h0) - elasticEnergy(k, hist, hist.h0);
	}
	// The same with a0 = plasticContactRadius(k, hist.h0) already at hand (the law's plastic step has it).
	template <class R> inline R plasticDissipationAt(const PairConstants<R>& k, const NormalHistory<R>& hist, R a0)
	{
		if (!hist.yielded) return R(0);
		return loadingWork(k, hist.h0) - unloadingCurveEnergy(k, hist, hist.h0, a0);
	}

	// Critical time step (3.3): dt = f_t sqrt(m / k), k from (2.7).
	template <class R> inline R criticalTimeStep(R mass, R stiffness, R ft = R(0.01)) { return ft * std::sqrt(mass / stiffness); }

} // namespace epa
} // namespace yade
