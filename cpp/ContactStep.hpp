/*************************************************************************
*  yade_ext — one step of one contact of the elasto-plastic adhesive    *
*  law: normal (2.4-2.11), tangential (2.12 / Mindlin spring) and the   *
*  energy increments, on plain per-contact variables.                    *
*                                                                        *
*  Shared by Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive *
*  (YADE's generic InteractionLoop, state in ElastoPlasticAdhesivePhys)  *
*  and SphereContactLoop (state in flat arrays): both paths do the same  *
*  arithmetic in the same order, so a contact evolves identically on     *
*  either; only the order in which a body's forces are summed differs.  *
*************************************************************************/
#pragma once

#include "ElastoPlasticAdhesiveFormulas.hpp"

namespace yade {
namespace epa {

	//! The per-contact variables one step reads and advances (the Phys's history and outputs).
	template <class R, class V> struct ContactVariables {
		// history and state carried from step to step
		V    shearForce { V::Zero() }; // Ft on body 2 [N] (rotated with the contact before the step)
		R    ks { 0 };                 // tangential stiffness of the previous step [N/m]
		bool yielded { false };
		R    maxOverlap { 0 };         // h0 [m]
		R    maxContactRadius { 0 };   // a0 [m]
		R    residualOverlap { 0 };    // h_res [m]
		R    plasticDissipation { 0 }; // [J], closed form in h0
		R    adhesionWork { 0 };       // [J]
		R    frictionDissipation { 0 };// [J]
		R    prevOverlap { 0 };        // h of the previous step [m]
		R    prevAdhesionForce { 0 };  // Fad of the previous step [N]
		// outputs of the step
		R    overlap { 0 };
		R    contactRadius { 0 };
		int  branch { 0 };
		R    normalForceNoAdhesion { 0 };
		R    adhesionForce { 0 };
		R    kn { 0 };
		R    normalForce { 0 }; // signed magnitude along the normal, on body 2 (repulsive > 0)
		R    elasticEnergy { 0 };
	};

	/*! Copy what a contact carries from one step to the next (ContactVariables but the step's outputs) from
	    ``from`` to ``to``: any two types with these members under the same names (ContactVariables, the
	    Phys, SphereContactLoop's records). The one list of the carried variables. */
	template <class To, class From> inline void copyCarried(To& to, const From& from)
	{
		to.shearForce          = from.shearForce;
		to.ks                  = from.ks;
		to.yielded             = from.yielded;
		to.maxOverlap          = from.maxOverlap;
		to.maxContactRadius    = from.maxContactRadius;
		to.residualOverlap     = from.residualOverlap;
		to.plasticDissipation  = from.plasticDissipation;
		to.adhesionWork        = from.adhesionWork;
		to.frictionDissipation = from.frictionDissipation;
		to.prevOverlap         = from.prevOverlap;
		to.prevAdhesionForce   = from.prevAdhesionForce;
		to.elasticEnergy       = from.elasticEnergy;
	}

	//! What a pair keeps across separation and a new contact of it resumes (ElastoPlasticAdhesivePhys::resumeFrom's
	//! fields): the normal history and the accumulated energies; the rest starts afresh.
	template <class R, class V> ContactVariables<R, V> keptHistory(const ContactVariables<R, V>& v)
	{
		ContactVariables<R, V> kept;
		kept.yielded             = v.yielded;
		kept.maxOverlap          = v.maxOverlap;
		kept.maxContactRadius    = v.maxContactRadius;
		kept.residualOverlap     = v.residualOverlap;
		kept.plasticDissipation  = v.plasticDissipation;
		kept.adhesionWork        = v.adhesionWork;
		kept.frictionDissipation = v.frictionDissipation;
		return kept;
	}

	//! The step's normal outputs in v (overlap, contact radius, branch, the force and its parts, kn) from the
	//! normal response r at overlap h.
	template <class R, class Vars> inline void storeNormalOutputs(const PairConstants<R>& k, Vars& v, const NormalResponse<R>& r, R h)
	{
		v.overlap               = h;
		v.contactRadius         = r.radius;
		v.branch                = int(r.branch);
		v.normalForceNoAdhesion = r.forceNoAdhesion;
		v.adhesionForce         = r.adhesion;
		switch (r.branch) { // tangent stiffness dFcrit/dh of the active branch
			case Branch::Elastic: v.kn = R(1.5) * r.forceNoAdhesion / h; break;
			case Branch::Plastic: v.kn = k.plasticStiff; break;
			case Branch::Unloading: v.kn = 2 * k.Estar * r.radius; break;
			default: v.kn = 0;
		}
		v.normalForce = r.force;
	}

	/*! The normal outputs of the last step of a contact whose carried variables are v (what a store of the
	    history alone, SphereContactLoop's records, gives back to readers): the normal response at that step's
	    overlap (v.prevOverlap, which every closing step sets to its h) with the history the step left. It is
	    the step's own response to the bit: a step that loaded plastically (or first yielded) left h0 = h, and
	    the plastic branch at h = h0 computes the same; any other step left the history it used. */
	template <class R, class V> inline void lastStepOutputs(const PairConstants<R>& k, ContactVariables<R, V>& v)
	{
		NormalHistory<R> hist { v.maxOverlap, v.yielded };
		const R          h = v.prevOverlap;
		const auto       r = normalResponse(k, hist, h);
		storeNormalOutputs(k, v, r, h);
	}

	enum class StepStatus : int { Closed = 0, Opened = 1, NonFiniteForce = 2 };

	//! What a step hands to the energy tracker.
	template <class R> struct StepEnergies {
		R plastic { 0 };
		R adhesion { 0 };
		R friction { 0 };
		R elastic { 0 }; // stored now (normal closed form + |Ft|^2 / 2 ks); only when trackElastic
	};

	/*! Advance one contact by one step. ``v``: a ContactVariables, or any type with its members under the
	    same names (SphereContactLoop's view of its record: the carried ones as references into the record,
	    the outputs its own). ``FtRotated`` is the previous step's shear force already
	    carried with the contact's rotation (ScGeom::rotate: normal change and twist); ``du`` the
	    tangential displacement of the contact points over the step; ``inverseMass()`` (only called
	    by the 'sliding' model) the pair's 1/m_eff for a tangential impulse. Writes v and e; returns
	    Opened when the surfaces are apart (h < 0 and not keepSeparated: no force, the caller drops
	    the contact and keeps its history), NonFiniteForce when the normal force is not finite. */
	template <class R, class V, class Vars, class InverseMass>
	inline StepStatus advanceContact(
	        const PairConstants<R>& k,
	        Vars&                   v,
	        StepEnergies<R>&        e,
	        R                       h,
	        V                       FtRotated,
	        const V&                du,
	        R                       bulkForce,
	        int                     frictionModel,
	        R                       dt,
	        R                       slidingStopFraction,
	        bool                    keepSeparated,
	        bool                    trackElastic,
	        InverseMass&&           inverseMass)
	{
		// Adhesion work, trapezoidal in h: -int Fad dh (the normal energies are closed forms).
		auto adhesionIncrement = [&](R FadNow) { return -R(0.5) * (v.prevAdhesionForce + FadNow) * (h - v.prevOverlap); };
		// Tangential bookkeeping, exact for the leapfrog scheme: over a step the bodies do the work
		// -1/2 (Ft(n-1) + Ft(n)) . du on the contact; what is not stored as |Ft|^2 / 2ks is dissipated:
		// slip, and the release of the spring when ks = 8 G* a changes.
		const R ksBefore          = v.ks;
		const R FtNorm            = v.shearForce.norm();
		const R eTangentialBefore = (frictionModel == 0 && ksBefore > 0) ? R(0.5) * FtNorm * FtNorm / ksBefore : R(0);
		V       Ft                = FtRotated;
		// YADE's rotation is linearised: keep |Ft| (a rotation stores no energy). Each of its two steps adds
		// a vector orthogonal to Ft, so |Ft| can only grow and the divisor is >= FtNorm > 0; only an
		// underflow of the squared norm (|Ft| < 1e-154 N) could give 0, and then Ft is left as rotated.
		const R FtRotatedNorm = Ft.norm();
		if (FtNorm > 0 && FtRotatedNorm > 0) Ft *= FtNorm / FtRotatedNorm;
		const V FtBefore = Ft;

		if (h < 0 && !keepSeparated) {
			// Bodies apart: no force (a = 0); the spring's energy is released.
			e.adhesion = adhesionIncrement(0);
			e.friction = -R(0.5) * FtBefore.dot(du) + eTangentialBefore;
			v.adhesionWork += e.adhesion;
			v.frictionDissipation += e.friction;
			v.prevOverlap       = h;
			v.prevAdhesionForce = 0;
			v.overlap           = h;
			v.contactRadius = v.adhesionForce = v.normalForceNoAdhesion = v.elasticEnergy = 0;
			v.branch                                                         = int(Branch::Open);
			v.normalForce                                                    = 0;
			v.shearForce                                                     = V::Zero();
			v.ks = v.kn = 0;
			return StepStatus::Opened;
		}

		// ---- normal force (2.4)-(2.11)
		NormalHistory<R> hist { v.maxOverlap, v.yielded };
		const R          h0Before = hist.h0;
		const auto       r        = normalResponse(k, hist, h);
		if (!std::isfinite(r.force)) return StepStatus::NonFiniteForce;
		v.yielded    = hist.yielded;
		v.maxOverlap = hist.h0;
		if (hist.yielded && hist.h0 != h0Before) { // h0 grew: update a0, h_res and the plastic dissipation
			// a0 of the new h0 once: the plastic branch's own contact radius (there h = h0; it is always that
			// branch when h0 grows), the same function of the same h0 as the three calls it replaces
			const R a0           = r.branch == Branch::Plastic ? r.radius : plasticContactRadius(k, hist.h0);
			v.maxContactRadius   = a0;
			v.residualOverlap    = residualOverlapAt(k, hist.h0, a0);
			const R dissip       = plasticDissipationAt(k, hist, a0);
			e.plastic            = dissip - v.plasticDissipation;
			v.plasticDissipation = dissip;
		}
		storeNormalOutputs(k, v, r, h);

		e.adhesion = adhesionIncrement(r.adhesion);
		v.adhesionWork += e.adhesion;
		v.prevOverlap       = h;
		v.prevAdhesionForce = r.adhesion;

		// ---- tangential force (2.12), limit mu Fcrit
		// The bulk response's normal force (BulkResponse, highDensity='bulk'; of the previous step) presses
		// the contact too: friction holds mu times the whole normal force (as LAMMPS's tangential models ask
		// the normal model for their limit). 0 without the option.
		const R FtMax       = frictionLimit(k, r) + k.mu * std::max(bulkForce, R(0));
		R       eTangential = 0;
		if (frictionModel == 0) {
			// Incremental Mindlin spring ks = 8 G* a. When the contact shrinks the stored force is scaled by
			// a_new / a_old (LAMMPS' mindlin_rescale): the traction of the annulus that left the contact is
			// released. The spring's energy change from a changing ks is booked below with the slip.
			v.ks = tangentialStiffness(k, r.radius);
			if (v.ks < ksBefore) Ft *= (ksBefore > 0 ? v.ks / ksBefore : R(0));
			Ft -= v.ks * du;
			const R Ft2 = Ft.squaredNorm();
			if (Ft2 > FtMax * FtMax) Ft *= FtMax / std::sqrt(Ft2);
			if (v.ks > 0) eTangential = R(0.5) * Ft.squaredNorm() / v.ks;
			else Ft = V::Zero();
		} else {
			// Sliding friction as the thesis writes it: -mu Fcrit along the slip velocity v_t = du/dt, no
			// spring. At small slip speed the magnitude is capped by beta m_eff |v_t| / dt, the force that
			// removes the fraction beta of the relative tangential velocity in one step (no chatter, no sign
			// flip at rest); it only acts where Coulomb sliding would stop the slip within 1/beta steps.
			v.ks         = 0;
			const R slip = du.norm();
			if (slip > 0) {
				const R invM    = inverseMass();
				const R stopCap = invM > 0 ? slidingStopFraction * slip / (invM * dt * dt) : std::numeric_limits<R>::infinity();
				Ft              = -(std::min(FtMax, stopCap) / slip) * du;
			} else
				Ft = V::Zero();
		}
		// exact: work done on the contact minus the change of the stored tangential energy
		e.friction = -R(0.5) * (FtBefore + Ft).dot(du) - (eTangential - eTangentialBefore);
		v.frictionDissipation += e.friction;
		v.shearForce = Ft;
		if (trackElastic) {
			v.elasticEnergy = elasticEnergy(k, hist, h, r) + eTangential;
			e.elastic       = v.elasticEnergy;
		}
		return StepStatus::Closed;
	}

} // namespace epa
} // namespace yade
