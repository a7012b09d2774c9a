#include "StabilityCheck.hpp"
#include "ElastoPlasticAdhesive.hpp"
#include "SphereContactLoop.hpp"
#include <core/Clump.hpp>
#include <core/Scene.hpp>
#include <pkg/dem/ScGeom.hpp>
#include <cmath>
#include <sstream>

namespace yade {

YADE_PLUGIN((StabilityCheck));
CREATE_LOGGER(StabilityCheck);

namespace {
	//! 1/m of the body that moves a contact's side: 0 if it is not dynamic; a clump member's clump
	Real inverseMass(const Scene& scene, const Body& b)
	{
		const Body* mover = &b;
		if (b.isClumpMember()) mover = Body::byId(b.clumpId, const_cast<Scene*>(&scene)).get();
		if (!mover || !mover->isDynamic() || !(mover->state->mass > 0)) return 0;
		return 1 / mover->state->mass;
	}

	std::string describe(const Body& b)
	{
		std::ostringstream o;
		o << "body " << b.id << " (" << (b.material ? (b.material->label.empty() ? b.material->getClassName() : b.material->label) : "?") << ")";
		return o.str();
	}
}

Real StabilityCheck::evaluate()
{
	if (!(coordination >= 1)) throw std::invalid_argument("StabilityCheck.coordination=" + std::to_string(double(coordination)) + " must be >= 1");
	Real        best = std::numeric_limits<Real>::infinity();
	std::string which;
	// one contact: its stiffness k (the tangent stiffness, at least 2 E* a0 of its largest contact radius),
	// the bulk response's row sum and the overlap relative to the smaller sphere r (infinite: none)
	auto consider = [&](const Body& b1, const Body& b2, Real kn, Real Estar, Real a0, Real bulkStiffness, Real overlap, Real r) {
		const Real w = inverseMass(*scene, b1) + inverseMass(*scene, b2);
		if (!(w > 0)) return;
		const Real k = std::max(kn, 2 * Estar * a0);
		if (!(k > 0)) return;
		// the bulk response's row sum already spans all the contacts of its particle: no Z for it
		const Real dt = 2 / std::sqrt((coordination * k + bulkStiffness) * w);
		if (dt < best) {
			best = dt;
			std::ostringstream o;
			o << describe(b1) << " against " << describe(b2) << ": overlap " << overlap << " m";
			if (std::isfinite(r)) o << " = " << overlap / r << " R";
			o << ", largest contact radius " << a0 << " m, k = " << k << " N/m";
			if (bulkStiffness > 0) o << ", bulk response " << bulkStiffness << " N/m";
			which = o.str();
		}
	};
	const auto* ownLoop = SphereContactLoop::of(*scene); // its contacts mirrored in the container: read from it below
	for (const auto& I : *scene->interactions) {
		if (!I->isReal() || (ownLoop && ownLoop->holds(I->getId1(), I->getId2()))) continue;
		const auto* phys = dynamic_cast<const ElastoPlasticAdhesivePhys*>(I->phys.get());
		if (!phys || !phys->valid) continue;
		// the overlap relative to the smaller sphere of the pair (a flat body has no positive refR)
		Real r = std::numeric_limits<Real>::infinity();
		if (const auto* g = dynamic_cast<const ScGeom*>(I->geom.get())) {
			if (g->refR1 > 0) r = std::min(r, g->refR1);
			if (g->refR2 > 0) r = std::min(r, g->refR2);
		}
		const Real a0 = phys->yielded ? phys->maxContactRadius : phys->contactRadius;
		consider(*Body::byId(I->getId1(), scene), *Body::byId(I->getId2(), scene), phys->kn, phys->Estar, a0, phys->bulkStiffness, phys->overlap, r);
	}
	// the particle-particle contacts of SphereContactLoop (not in the interaction container)
	if (const auto* loop = ownLoop) {
		const auto& pairs   = loop->pairs();
		const auto& records = loop->records();
		for (size_t k = 0; k < pairs.size(); ++k) {
			if (!pairs[k].active || !pairs[k].valid) continue;
			const auto  v  = loop->variables(k);
			const Real  a0 = v.yielded ? v.maxContactRadius : v.contactRadius;
			const Real  r  = std::min(loop->particleRadius(pairs[k].a), loop->particleRadius(pairs[k].b));
			consider(*Body::byId(pairs[k].id1, scene), *Body::byId(pairs[k].id2, scene), v.kn, loop->pairConstants(records[k]).Estar, a0, records[k].bulkStiffness, v.overlap, r);
		}
	}
	limit    = best;
	stiffest = which;
	smallestLimit = std::min(smallestLimit, best);
	++checks;
	return limit;
}

void StabilityCheck::action()
{
	if (interval < 1) throw std::invalid_argument("StabilityCheck.interval=" + std::to_string(interval) + " must be >= 1");
	if (scene->iter % interval != 0) return;
	evaluate();
	if (scene->dt > limit) {
		std::ostringstream o;
		o << "StabilityCheck: the time step dt = " << scene->dt << " s exceeds the stability limit " << limit << " s of the contacts at step "
		  << scene->iter << " (t = " << scene->time << " s): " << stiffest << " (Z = " << coordination << ")";
		if (timestepFactor > 0) o << "; the largest safe timestepFactor here is " << timestepFactor * limit / scene->dt;
		o << ". Stopped before the contact can blow up: run again with a smaller timestepFactor (or dt).";
		ElastoPlasticAdhesiveFaultCheck::report(o.str());
	}
}

} // namespace yade
