#include "StabilityCheck.hpp"
#include "ElastoPlasticAdhesive.hpp"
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
	for (const auto& I : *scene->interactions) {
		if (!I->isReal()) continue;
		const auto* phys = dynamic_cast<const ElastoPlasticAdhesivePhys*>(I->phys.get());
		if (!phys || !phys->valid) continue;
		const Body& b1 = *Body::byId(I->getId1(), scene);
		const Body& b2 = *Body::byId(I->getId2(), scene);
		const Real  w  = inverseMass(*scene, b1) + inverseMass(*scene, b2);
		if (!(w > 0)) continue;
		const Real a0 = phys->yielded ? phys->maxContactRadius : phys->contactRadius;
		const Real k  = std::max(phys->kn, 2 * phys->Estar * a0);
		if (!(k > 0)) continue;
		// the bulk response's row sum already spans all the contacts of its particle: no Z for it
		const Real dt = 2 / std::sqrt((coordination * k + phys->bulkStiffness) * w);
		if (dt < best) {
			best = dt;
			// the overlap relative to the smaller sphere of the pair (a flat body has no positive refR)
			Real r = std::numeric_limits<Real>::infinity();
			if (const auto* g = dynamic_cast<const ScGeom*>(I->geom.get())) {
				if (g->refR1 > 0) r = std::min(r, g->refR1);
				if (g->refR2 > 0) r = std::min(r, g->refR2);
			}
			std::ostringstream o;
			o << describe(b1) << " against " << describe(b2) << ": overlap " << phys->overlap << " m";
			if (std::isfinite(r)) o << " = " << phys->overlap / r << " R";
			o << ", largest contact radius " << a0 << " m, k = " << k << " N/m";
			if (phys->bulkStiffness > 0) o << ", bulk response " << phys->bulkStiffness << " N/m";
			which = o.str();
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
