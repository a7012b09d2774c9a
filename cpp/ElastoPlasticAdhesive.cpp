/*************************************************************************
*  yade_ext — elasto-plastic adhesive contact law (see the .hpp)        *
*************************************************************************/
#include "ElastoPlasticAdhesive.hpp"
#include <core/Omega.hpp>
#include <core/Scene.hpp>
#include <pkg/common/Sphere.hpp>
#include <atomic>
#include <sstream>

namespace yade {

YADE_PLUGIN((ElastoPlasticAdhesiveMat)(ElastoPlasticAdhesivePhys)(Ip2_ElastoPlasticAdhesiveMat_ElastoPlasticAdhesiveMat_ElastoPlasticAdhesivePhys)(
        Ip2_FrictMat_ElastoPlasticAdhesiveMat_ElastoPlasticAdhesivePhys)(Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive)(
        ElastoPlasticAdhesiveFaultCheck));

CREATE_LOGGER(Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive);
CREATE_LOGGER(ElastoPlasticAdhesiveFaultCheck);

namespace {
	std::mutex        faultMutex;
	std::string       faultMessage;
	std::atomic<bool> faultPending { false };

	std::string materialName(const Material& m)
	{
		std::ostringstream o;
		o << m.getClassName() << " (id=" << m.id;
		if (!m.label.empty()) o << ", label='" << m.label << "'";
		o << ")";
		return o.str();
	}

	// Returns an empty string when the FrictMat part of a material is valid, else the message.
	std::string checkFrictMat(const FrictMat& m)
	{
		std::ostringstream o;
		o.precision(17);
		if (!(m.density > 0) || !std::isfinite(m.density)) o << "density=" << m.density << " kg/m^3 must be > 0 and finite";
		else if (!(m.young > 0) || !std::isfinite(m.young))
			o << "young=" << m.young << " Pa (Young's modulus E) must be > 0 and finite";
		else if (!(m.poisson > -1 && m.poisson < 0.5))
			o << "poisson=" << m.poisson << " (Poisson's ratio nu) must be in (-1, 0.5)";
		else if (!(m.frictionAngle >= 0 && m.frictionAngle < Real(0.5) * epa::pi<Real>()))
			o << "frictionAngle=" << m.frictionAngle << " rad gives mu=tan(frictionAngle) < 0 or infinite; must be in [0, pi/2)";
		return o.str();
	}

	std::string checkOwnMat(const ElastoPlasticAdhesiveMat& m)
	{
		std::string base = checkFrictMat(m);
		if (!base.empty()) return base;
		std::ostringstream o;
		o.precision(17);
		if (!(m.yieldStress > 0)) o << "yieldStress=" << m.yieldStress << " Pa (sigma_y) must be > 0";
		else if (!(m.workOfAdhesion >= 0) || !std::isfinite(m.workOfAdhesion))
			o << "workOfAdhesion=" << m.workOfAdhesion << " J/m^2 (w) must be >= 0 and finite";
		else if (!(m.c2 > 0) || !std::isfinite(m.c2))
			o << "c2=" << m.c2 << " (plastic constraint factor c^2) must be > 0 and finite";
		return o.str();
	}

	Real bodyRadius(const shared_ptr<Body>& b)
	{
		// Spheres have their radius; every other shape (Wall, Box, Facet...) is flat: R = infinity.
		if (b) {
			if (const auto* s = dynamic_cast<const Sphere*>(b->shape.get())) return s->radius;
		}
		return std::numeric_limits<Real>::infinity();
	}

	// Common to both Ip2: fill the pair constants of a new phys.
	void setPairConstants(
	        ElastoPlasticAdhesivePhys& phys,
	        const Interaction&         I,
	        Scene*                     scene,
	        const FrictMat&            m1,
	        const FrictMat&            m2,
	        Real                       sigma1,
	        Real                       sigma2,
	        Real                       w1,
	        Real                       w2,
	        Real                       c2of1,
	        Real                       c2of2)
	{
		const Real R1 = bodyRadius(Body::byId(I.getId1(), scene));
		const Real R2 = bodyRadius(Body::byId(I.getId2(), scene));
		phys.id1      = std::min(I.getId1(), I.getId2());
		phys.id2      = std::max(I.getId1(), I.getId2());
		if (std::isinf(R1) && std::isinf(R2)) {
			std::ostringstream o;
			o << "ElastoPlasticAdhesive: contact between bodies " << I.getId1() << " and " << I.getId2()
			  << " has no sphere: the law needs at least one Sphere to define R0 (2.1)";
			phys.valid = false;
			ElastoPlasticAdhesiveFaultCheck::report(o.str());
			return;
		}
		phys.R0                     = epa::effectiveRadius(R1, R2);
		phys.Estar                  = epa::effectiveModulus(m1.young, m1.poisson, m2.young, m2.poisson);
		phys.Gstar                  = epa::effectiveShearModulus(m1.young, m1.poisson, m2.young, m2.poisson);
		phys.sigmaY                 = epa::mixedYieldStress(sigma1, sigma2);
		phys.c2                     = sigma1 <= sigma2 ? c2of1 : c2of2; // c^2 describes the body that yields
		phys.workOfAdhesion         = epa::mixedAdhesionWork(w1, w2);
		phys.tangensOfFrictionAngle = epa::mixedFriction(math::tan(m1.frictionAngle), math::tan(m2.frictionAngle));
		phys.yieldOverlap           = phys.constants().yieldOverlap;
		phys.kn                     = 0;
		phys.ks                     = 0;
	}

	bool reportInvalid(ElastoPlasticAdhesivePhys& phys, const Interaction& I, const Material& m, const std::string& why)
	{
		if (why.empty()) return false;
		std::ostringstream o;
		o << "ElastoPlasticAdhesive: invalid parameter of material " << materialName(m) << " in the contact of bodies " << I.getId1() << " and "
		  << I.getId2() << ": " << why;
		phys.valid = false;
		ElastoPlasticAdhesiveFaultCheck::report(o.str());
		return true;
	}
} // namespace

// ------------------------------------------------------------------ material
void ElastoPlasticAdhesiveMat::validate() const
{
	const std::string why = checkOwnMat(*this);
	if (!why.empty()) throw std::invalid_argument("ElastoPlasticAdhesiveMat: invalid " + why + ".");
}

// ------------------------------------------------------------------ phys
const epa::PairConstants<Real>& ElastoPlasticAdhesivePhys::constants() const
{
	if (!constantsCached) {
		cachedConstants = epa::makePairConstants<Real>(R0, Estar, Gstar, sigmaY, c2, workOfAdhesion, tangensOfFrictionAngle);
		constantsCached = true;
	}
	return cachedConstants;
}

void ElastoPlasticAdhesivePhys::resumeFrom(const ElastoPlasticAdhesivePhys& old)
{
	yielded             = old.yielded;
	maxOverlap          = old.maxOverlap;
	maxContactRadius    = old.maxContactRadius;
	residualOverlap     = old.residualOverlap;
	plasticDissipation  = old.plasticDissipation;
	adhesionWork        = old.adhesionWork;
	frictionDissipation = old.frictionDissipation;
	prevOverlap         = old.prevOverlap;
	prevAdhesionForce   = old.prevAdhesionForce;
}

boost::python::list Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive::separatedHistory() const
{
	boost::python::list out;
	for (const auto& p : separatedContacts)
		out.append(p);
	return out;
}

// ------------------------------------------------------------------ Ip2 (ours, ours)
void Ip2_ElastoPlasticAdhesiveMat_ElastoPlasticAdhesiveMat_ElastoPlasticAdhesivePhys::go(
        const shared_ptr<Material>& m1, const shared_ptr<Material>& m2, const shared_ptr<Interaction>& I)
{
	if (I->phys) return; // pair constants are computed once per contact
	auto phys = shared_ptr<ElastoPlasticAdhesivePhys>(new ElastoPlasticAdhesivePhys());
	I->phys   = phys;
	const auto* a = static_cast<const ElastoPlasticAdhesiveMat*>(m1.get());
	const auto* b = static_cast<const ElastoPlasticAdhesiveMat*>(m2.get());
	// parameters may have been changed after construction (young, poisson... have no postLoad hook)
	if (reportInvalid(*phys, *I, *a, checkOwnMat(*a)) || reportInvalid(*phys, *I, *b, checkOwnMat(*b))) return;
	setPairConstants(*phys, *I, scene, *a, *b, a->yieldStress, b->yieldStress, a->workOfAdhesion, b->workOfAdhesion, a->c2, b->c2);
}

// ------------------------------------------------------------------ Ip2 (FrictMat, ours), either order
void Ip2_FrictMat_ElastoPlasticAdhesiveMat_ElastoPlasticAdhesivePhys::go(
        const shared_ptr<Material>& m1, const shared_ptr<Material>& m2, const shared_ptr<Interaction>& I)
{
	if (I->phys) return;
	auto phys = shared_ptr<ElastoPlasticAdhesivePhys>(new ElastoPlasticAdhesivePhys());
	I->phys   = phys;
	// InteractionLoop calls Ip2 functors with the bodies' order, not the functor's: find our side.
	const auto* own1 = dynamic_cast<const ElastoPlasticAdhesiveMat*>(m1.get());
	const auto* own2 = dynamic_cast<const ElastoPlasticAdhesiveMat*>(m2.get());
	const auto* f1   = static_cast<const FrictMat*>(m1.get());
	const auto* f2   = static_cast<const FrictMat*>(m2.get());
	const Real  inf  = std::numeric_limits<Real>::infinity();
	if (reportInvalid(*phys, *I, *m1, own1 ? checkOwnMat(*own1) : checkFrictMat(*f1))
	    || reportInvalid(*phys, *I, *m2, own2 ? checkOwnMat(*own2) : checkFrictMat(*f2)))
		return;
	// A plain FrictMat never yields and is not adhesive.
	setPairConstants(
	        *phys,
	        *I,
	        scene,
	        *f1,
	        *f2,
	        own1 ? own1->yieldStress : inf,
	        own2 ? own2->yieldStress : inf,
	        own1 ? own1->workOfAdhesion : 0,
	        own2 ? own2->workOfAdhesion : 0,
	        own1 ? own1->c2 : 1.43,
	        own2 ? own2->c2 : 1.43);
}

// ------------------------------------------------------------------ Law2: history across separation
void Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive::rebuildHistoryIndex()
{
	historyIndex.clear();
	for (size_t i = 0; i < separatedContacts.size(); ++i)
		historyIndex[key(separatedContacts[i]->id1, separatedContacts[i]->id2)] = i;
	historyIndexBuilt = true;
}

void Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive::storeHistory(const shared_ptr<ElastoPlasticAdhesivePhys>& phys)
{
	const std::lock_guard<std::mutex> lock(historyMutex);
	if (!historyIndexBuilt) rebuildHistoryIndex();
	const long long k  = key(phys->id1, phys->id2);
	const auto      it = historyIndex.find(k);
	if (it != historyIndex.end()) separatedContacts[it->second] = phys;
	else {
		historyIndex[k] = separatedContacts.size();
		separatedContacts.push_back(phys);
	}
}

void Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive::resumeHistory(ElastoPlasticAdhesivePhys& phys)
{
	const std::lock_guard<std::mutex> lock(historyMutex);
	if (separatedContacts.empty()) return;
	if (!historyIndexBuilt) rebuildHistoryIndex();
	const auto it = historyIndex.find(key(phys.id1, phys.id2));
	if (it == historyIndex.end()) return;
	const size_t i = it->second;
	phys.resumeFrom(*separatedContacts[i]);
	// O(1) removal: move the last entry into the hole
	historyIndex.erase(it);
	if (i + 1 != separatedContacts.size()) {
		separatedContacts[i]                                                          = separatedContacts.back();
		historyIndex[key(separatedContacts[i]->id1, separatedContacts[i]->id2)] = i;
	}
	separatedContacts.pop_back();
}

// ------------------------------------------------------------------ Law2: the law
bool Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive::go(shared_ptr<IGeom>& ig, shared_ptr<IPhys>& ip, Interaction* I)
{
	auto*     geom = static_cast<ScGeom*>(ig.get());
	auto*     phys = static_cast<ElastoPlasticAdhesivePhys*>(ip.get());
	const int id1 = I->getId1(), id2 = I->getId2();
	if (!phys->valid) { // the Ip2 reported the invalid parameter; apply nothing
		phys->normalForce = phys->shearForce = Vector3r::Zero();
		return true;
	}
	const Real h = geom->penetrationDepth;
	if (!phys->started) {
		phys->started     = true;
		phys->prevOverlap = 0; // geometric contact starts at h = 0, where Fad = 0
		resumeHistory(*phys);
	}
	if (!std::isfinite(h)) {
		std::ostringstream o;
		o << "ElastoPlasticAdhesive: non-finite overlap h=" << h << " between bodies " << id1 << " and " << id2 << " at iteration " << scene->iter;
		ElastoPlasticAdhesiveFaultCheck::report(o.str());
		phys->normalForce = phys->shearForce = Vector3r::Zero();
		return true;
	}
	const auto& k = phys->constants();

	// Adhesion work, trapezoidal in h: -int Fad dh (the other energies are closed forms).
	auto adhesionIncrement = [&](Real FadNow) { return -Real(0.5) * (phys->prevAdhesionForce + FadNow) * (h - phys->prevOverlap); };

	if (h < 0 && !keepSeparated) {
		// Bodies apart: no force (a = 0). Keep the history for a later re-contact and delete the interaction.
		const Real dAdh = adhesionIncrement(0);
		phys->adhesionWork += dAdh;
		if (scene->trackEnergy && dAdh != 0) scene->energy->add(dAdh, "adhesionWork", adhesionIx, false);
		phys->prevOverlap = h;
		phys->prevAdhesionForce = 0;
		phys->overlap = h;
		phys->contactRadius = phys->adhesionForce = phys->normalForceNoAdhesion = phys->elasticEnergy = 0;
		phys->branch                                                               = int(epa::Branch::Open);
		phys->normalForce = phys->shearForce = Vector3r::Zero();
		storeHistory(boost::static_pointer_cast<ElastoPlasticAdhesivePhys>(ip));
		return false;
	}

	// ---- normal force (2.4)-(2.11)
	epa::NormalHistory<Real> hist = phys->history();
	const Real               h0Before = hist.h0;
	const auto               r        = epa::normalResponse(k, hist, h);
	if (!std::isfinite(r.force)) {
		std::ostringstream o;
		o << "ElastoPlasticAdhesive: non-finite normal force " << r.force << " N between bodies " << id1 << " and " << id2 << " (h=" << h
		  << " m) at iteration " << scene->iter;
		ElastoPlasticAdhesiveFaultCheck::report(o.str());
		phys->normalForce = phys->shearForce = Vector3r::Zero();
		return true;
	}
	phys->yielded    = hist.yielded;
	phys->maxOverlap = hist.h0;
	Real dPlastic    = 0;
	if (hist.yielded && hist.h0 != h0Before) { // h0 grew: update a0, h_res and the plastic dissipation
		phys->maxContactRadius = epa::plasticContactRadius(k, hist.h0);
		phys->residualOverlap  = epa::residualOverlap(k, hist.h0);
		const Real dissip      = epa::plasticDissipation(k, hist);
		dPlastic               = dissip - phys->plasticDissipation;
		phys->plasticDissipation = dissip;
	}
	phys->overlap               = h;
	phys->contactRadius         = r.radius;
	phys->branch                = int(r.branch);
	phys->normalForceNoAdhesion = r.forceNoAdhesion;
	phys->adhesionForce         = r.adhesion;
	switch (r.branch) { // tangent stiffness dFcrit/dh of the active branch
		case epa::Branch::Elastic: phys->kn = Real(1.5) * r.forceNoAdhesion / h; break;
		case epa::Branch::Plastic: phys->kn = k.plasticStiff; break;
		case epa::Branch::Unloading: phys->kn = 2 * k.Estar * r.radius; break;
		default: phys->kn = 0;
	}
	phys->normalForce = r.force * geom->normal;

	const Real dAdh = adhesionIncrement(r.adhesion);
	phys->adhesionWork += dAdh;
	phys->prevOverlap       = h;
	phys->prevAdhesionForce = r.adhesion;

	// ---- tangential force: incremental Mindlin spring, capped by mu Fcrit (2.12)
	Vector3r& Ft = geom->rotate(phys->shearForce);
	phys->ks     = epa::tangentialStiffness(k, r.radius);
	Ft -= phys->ks * geom->shearIncrement();
	const Real FtMax = epa::frictionLimit(k, r);
	Real       dSlip = 0;
	const Real Ft2   = Ft.squaredNorm();
	if (Ft2 > FtMax * FtMax) {
		const Vector3r trial = Ft;
		Ft *= FtMax / math::sqrt(Ft2);
		if (phys->ks > 0) dSlip = (trial - Ft).dot(Ft) / phys->ks; // slip displacement x force
		phys->frictionDissipation += dSlip;
	}

	if (scene->trackEnergy) {
		phys->elasticEnergy = epa::elasticEnergy(k, hist, h) + (phys->ks > 0 ? Real(0.5) * Ft.squaredNorm() / phys->ks : Real(0));
		scene->energy->add(phys->elasticEnergy, "elasticStored", elasticIx, /*reset every step*/ true);
		if (dPlastic != 0) scene->energy->add(dPlastic, "plasticDissipation", plasticIx, false);
		if (dAdh != 0) scene->energy->add(dAdh, "adhesionWork", adhesionIx, false);
		if (dSlip != 0) scene->energy->add(dSlip, "frictionDissipation", frictionIx, false);
	}

	// ---- apply at the contact point (torques matter for 3D runs with rotations)
	const State*   s1     = Body::byId(id1, scene)->state.get();
	const State*   s2     = Body::byId(id2, scene)->state.get();
	const Vector3r shift2 = scene->isPeriodic ? Vector3r(scene->cell->hSize * I->cellDist.cast<Real>()) : Vector3r::Zero();
	applyForceAtContactPoint(-phys->normalForce - Ft, geom->contactPoint, id1, s1->se3.position, id2, s2->se3.position + shift2);
	return true;
}

// ------------------------------------------------------------------ fault check engine
void ElastoPlasticAdhesiveFaultCheck::report(const std::string& message)
{
	const std::lock_guard<std::mutex> lock(faultMutex);
	if (!faultPending) {
		faultMessage = message;
		faultPending = true;
	}
	// Stop even if the FaultCheck engine is missing from O.engines: no silent garbage.
	Scene* scene = Omega::instance().getScene().get();
	if (scene) scene->stopAtIter = scene->iter + 1;
	LOG_ERROR(message);
}

bool ElastoPlasticAdhesiveFaultCheck::pending() { return faultPending; }

std::string ElastoPlasticAdhesiveFaultCheck::take()
{
	const std::lock_guard<std::mutex> lock(faultMutex);
	faultPending = false;
	std::string m;
	m.swap(faultMessage);
	return m;
}

void ElastoPlasticAdhesiveFaultCheck::action()
{
	if (faultPending) throw std::runtime_error(take());
}

} // namespace yade
