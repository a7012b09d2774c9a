/*************************************************************************
*  yade_ext — elasto-plastic adhesive contact law (see the .hpp)        *
*************************************************************************/
#include "ElastoPlasticAdhesive.hpp"
#include "BulkResponse.hpp"
#include "ContactStep.hpp"
#include "EnergySlots.hpp"
#include "TangentialMass.hpp"
#include <core/InteractionLoop.hpp>
#include <core/Omega.hpp>
#include <core/Scene.hpp>
#include <core/Cell.hpp>
#include <pkg/common/Sphere.hpp>
#include <algorithm>
#include <atomic>
#include <sstream>
#ifdef YADE_OPENMP
#include <omp.h>
#endif

namespace yade {

YADE_PLUGIN((ElastoPlasticAdhesiveMat)(ElastoPlasticAdhesivePhys)(Ip2_ElastoPlasticAdhesiveMat_ElastoPlasticAdhesiveMat_ElastoPlasticAdhesivePhys)(
        Ip2_FrictMat_ElastoPlasticAdhesiveMat_ElastoPlasticAdhesivePhys)(Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive)(
        ElastoPlasticAdhesiveFaultCheck));

CREATE_LOGGER(Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive);
CREATE_LOGGER(ElastoPlasticAdhesiveFaultCheck);

namespace {
	std::mutex        faultMutex;
	std::string       faultMessage;
	std::string       raisedMessage; // last fault thrown by the engine, for runner.run_steps
	std::atomic<bool> faultPending { false };

	// the energy names (cpp/EnergySlots.hpp: built once)
	const std::string& elasticStoredName       = epa::elasticStoredName();
	const std::string& plasticDissipationName  = epa::plasticDissipationName();
	const std::string& adhesionWorkName        = epa::adhesionWorkName();
	const std::string& frictionDissipationName = epa::frictionDissipationName();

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
		else if (m.frictionModel != "spring" && m.frictionModel != "sliding")
			o << "frictionModel='" << m.frictionModel << "' must be 'spring' or 'sliding'";
		else if (m.highDensity != "none" && m.highDensity != "bulk")
			o << "highDensity='" << m.highDensity << "' must be 'none' or 'bulk'";
		else if (!(m.psiB > 0 && m.psiB < 1)) o << "psiB=" << m.psiB << " (psi_b, the bulk trigger) must be in (0, 1)";
		else if (m.highDensity == "bulk" && !(m.poisson < 0.5))
			o << "poisson=" << m.poisson << " must be < 0.5 with highDensity='bulk' (the bulk modulus E/(3(1-2 nu)) must be finite)";
		return o.str();
	}

	int frictionModelCode(const ElastoPlasticAdhesiveMat& m) { return m.frictionModel == "sliding" ? 1 : 0; }

	Real bodyRadius(const shared_ptr<Body>& b)
	{
		// Spheres have their radius; every other shape (Wall, Box, Facet...) is flat: R = infinity.
		if (b) {
			if (const auto* s = dynamic_cast<const Sphere*>(b->shape.get())) return s->radius;
		}
		return std::numeric_limits<Real>::infinity();
	}

	bool bothSpheres(const Interaction& I, Scene* scene)
	{
		return std::isfinite(bodyRadius(Body::byId(I.getId1(), scene))) && std::isfinite(bodyRadius(Body::byId(I.getId2(), scene)));
	}

	//! A material with the bulk option in a scene without a BulkResponse engine would silently be the
	//! pairwise law alone: the contact is invalid and the run stops saying what to add.
	bool reportMissingBulkEngine(ElastoPlasticAdhesivePhys& phys, const Interaction& I, Scene* scene, const Material& m)
	{
		const auto* own = dynamic_cast<const ElastoPlasticAdhesiveMat*>(&m);
		if (!own || own->highDensity != "bulk") return false;
		for (const auto& e : scene->engines)
			if (dynamic_cast<const BulkResponse*>(e.get())) return false;
		std::ostringstream o;
		o << "ElastoPlasticAdhesive: material " << materialName(m) << " has highDensity='bulk' but O.engines has no BulkResponse (contact of bodies "
		  << I.getId1() << " and " << I.getId2() << "): add BulkResponse() right after InteractionLoop (yade_ext.engines.standard_engines does)";
		phys.valid = false;
		ElastoPlasticAdhesiveFaultCheck::report(o.str());
		return true;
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
	        Real                       c2of2,
	        int                        frictionModel)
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
		phys.frictionModel          = frictionModel;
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
	// tangensOfFrictionAngle may be changed during a run (density-dependent die-wall friction sets it on
	// the live wall contacts): the cached mu follows it.
	if (!constantsCached || cachedConstants.mu != tangensOfFrictionAngle) {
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
	// prevOverlap / prevAdhesionForce are not history: a new contact starts at h = 0, Fad = 0.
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
	if (a->frictionModel != b->frictionModel
	    && reportInvalid(
	            *phys,
	            *I,
	            *b,
	            "frictionModel='" + b->frictionModel + "' differs from '" + a->frictionModel + "' of " + materialName(*a)
	                    + ": both materials of a contact must use the same friction model"))
		return;
	// the bulk response (BulkResponse) is per particle: two spheres in contact must agree on it
	if (a->highDensity != b->highDensity && bothSpheres(*I, scene)
	    && reportInvalid(
	            *phys,
	            *I,
	            *b,
	            "highDensity='" + b->highDensity + "' differs from '" + a->highDensity + "' of " + materialName(*a)
	                    + ": two spheres in contact must use the same high-density model (set it on both materials, or make a loading "
	                      "element a wall, box or facet, which is a rigid flat for it)"))
		return;
	if (reportMissingBulkEngine(*phys, *I, scene, *a) || reportMissingBulkEngine(*phys, *I, scene, *b)) return;
	setPairConstants(
	        *phys, *I, scene, *a, *b, a->yieldStress, b->yieldStress, a->workOfAdhesion, b->workOfAdhesion, a->c2, b->c2, frictionModelCode(*a));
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
	// A plain FrictMat sphere has no bulk response: it cannot touch a sphere that has one.
	for (const auto* own : { own1, own2 }) {
		if (own && own->highDensity != "none" && bothSpheres(*I, scene)
		    && reportInvalid(
		            *phys,
		            *I,
		            *own,
		            "highDensity='" + own->highDensity + "' touches a FrictMat sphere, which has none: two spheres in contact must use the "
		                                                 "same high-density model"))
			return;
	}
	if (reportMissingBulkEngine(*phys, *I, scene, *m1) || reportMissingBulkEngine(*phys, *I, scene, *m2)) return;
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
	        own2 ? own2->c2 : 1.43,
	        frictionModelCode(own1 ? *own1 : *own2));
}

// ------------------------------------------------------------------ Law2: history lifecycle
bool Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive::isCurrent(const ElastoPlasticAdhesivePhys& p) const
{
	const auto& bodies = *scene->bodies;
	auto        same   = [&](int id, const boost::weak_ptr<Body>& ref) {
                if (id < 0 || id >= static_cast<int>(bodies.size())) return false;
                const shared_ptr<Body>& b = bodies[id];
                return b && ref.lock() == b;
	};
	return same(p.id1, p.body1) && same(p.id2, p.body2);
}

void Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive::rebuildHistoryIndex()
{
	// After O.load the entries are not bound to bodies yet: the saved scene was purged before saving
	// (preSave), so they belong to the bodies that now have their ids.
	const auto& bodies = *scene->bodies;
	auto        bind   = [&](int id, boost::weak_ptr<Body>& ref) {
                if (ref.expired() && id >= 0 && id < static_cast<int>(bodies.size())) ref = bodies[id];
	};
	historyIndex.clear();
	std::vector<shared_ptr<ElastoPlasticAdhesivePhys>> kept;
	kept.reserve(contactHistory.size());
	for (const auto& p : contactHistory) {
		if (!p) continue;
		if (!p->registeredBy) {
			bind(p->id1, p->body1);
			bind(p->id2, p->body2);
		}
		if (!isCurrent(*p) || historyIndex.count(key(p->id1, p->id2))) continue;
		historyIndex[key(p->id1, p->id2)] = kept.size();
		kept.push_back(p);
	}
	contactHistory.swap(kept);
	historyIndexBuilt = true;
}

int Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive::purgeHistory()
{
	scene = Omega::instance().getScene().get(); // called from Python or between steps: the current scene
	const std::lock_guard<std::mutex> lock(historyMutex);
	const size_t                      before = contactHistory.size();
	rebuildHistoryIndex(); // drops the entries of erased or replaced bodies
	return static_cast<int>(before - contactHistory.size());
}

std::vector<shared_ptr<ElastoPlasticAdhesivePhys>> Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive::separatedContacts()
{
	purgeHistory();
	std::vector<shared_ptr<ElastoPlasticAdhesivePhys>> out;
	for (const auto& p : contactHistory)
		if (p->separated) out.push_back(p);
	return out;
}

int Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive::countSeparated() { return static_cast<int>(separatedContacts().size()); }

boost::python::list Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive::separatedHistory()
{
	boost::python::list out;
	for (const auto& p : separatedContacts())
		out.append(p);
	return out;
}

void Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive::adoptHistory(
        const shared_ptr<Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive>& other)
{
	if (!other || other.get() == this) return;
	scene = Omega::instance().getScene().get(); // called from Python or between steps: the current scene
	other->purgeHistory();
	const std::lock_guard<std::mutex> lock(historyMutex);
	if (!historyIndexBuilt) rebuildHistoryIndex();
	for (const auto& p : other->contactHistory) {
		const long long k = key(p->id1, p->id2);
		if (historyIndex.count(k)) continue; // ours is newer
		historyIndex[k] = contactHistory.size();
		contactHistory.push_back(p);
		p->registeredBy = this;
	}
}

// Called once per interaction and law instance (not per step): a new contact resumes the history of
// its pair if the two bodies are the same objects; a live contact that another instance started
// (O.engines replaced, or after O.load) is taken into this law's history as it is.
void Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive::registerContact(
        ElastoPlasticAdhesivePhys& phys, const shared_ptr<IPhys>& ip, const Interaction& I)
{
	const std::lock_guard<std::mutex> lock(historyMutex);
	if (!historyIndexBuilt) rebuildHistoryIndex();
	const auto self = boost::static_pointer_cast<ElastoPlasticAdhesivePhys>(ip);
	phys.body1      = Body::byId(phys.id1, scene);
	phys.body2      = Body::byId(phys.id2, scene);
	const long long k  = key(phys.id1, phys.id2);
	const auto      it = historyIndex.find(k);
	if (!phys.started) {
		phys.started = true;
		if (it != historyIndex.end()) {
			const auto& old = contactHistory[it->second];
			if (old.get() != &phys && isCurrent(*old)) phys.resumeFrom(*old);
		}
		// A new geometric contact starts at h = 0 with a = 0, hence Fad = 0: the first step's
		// trapezoidal adhesion work starts from there, whatever the gap was when they separated.
		phys.prevOverlap       = 0;
		phys.prevAdhesionForce = 0;
	} else if (it == historyIndex.end() && !warnedUnknownContact && !contactHistory.empty()) {
		warnedUnknownContact = true;
		LOG_WARN("Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive: contact " << I.getId1() << "-" << I.getId2()
		                                                                                 << " was started by another instance of the law (O.engines replaced?); "
		                                                                                    "the histories of separated contacts kept by that instance are not "
		                                                                                    "known to this one: use newLaw.adoptHistory(oldLaw) "
		                                                                                    "(yade_ext.engines.replace_engines does it)");
	}
	phys.separated    = false;
	phys.registeredBy = this;
	if (it != historyIndex.end()) contactHistory[it->second] = self;
	else {
		historyIndex[k] = contactHistory.size();
		contactHistory.push_back(self);
	}
}

void Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive::ensureEnergyIds()
{
	const long iter = scene->iter;
	if (energyIdsIter.load(std::memory_order_acquire) == iter) return;
	const std::lock_guard<std::mutex> lock(energyMutex);
	if (energyIdsIter.load(std::memory_order_relaxed) == iter) return;
	epa::lookUpLawEnergySlots(*scene->energy, elasticIx, plasticIx, adhesionIx, frictionIx);
	energyIdsIter.store(iter, std::memory_order_release);
}

// ------------------------------------------------------------------ Law2: the law
namespace {
	// The Phys's history and outputs as the plain variables of epa::advanceContact, and back.
	epa::ContactVariables<Real, Vector3r> variablesOf(const ElastoPlasticAdhesivePhys& p)
	{
		epa::ContactVariables<Real, Vector3r> v;
		v.shearForce            = p.shearForce;
		v.ks                    = p.ks;
		v.yielded               = p.yielded;
		v.maxOverlap            = p.maxOverlap;
		v.maxContactRadius      = p.maxContactRadius;
		v.residualOverlap       = p.residualOverlap;
		v.plasticDissipation    = p.plasticDissipation;
		v.adhesionWork          = p.adhesionWork;
		v.frictionDissipation   = p.frictionDissipation;
		v.prevOverlap           = p.prevOverlap;
		v.prevAdhesionForce     = p.prevAdhesionForce;
		v.overlap               = p.overlap;
		v.contactRadius         = p.contactRadius;
		v.branch                = p.branch;
		v.normalForceNoAdhesion = p.normalForceNoAdhesion;
		v.adhesionForce         = p.adhesionForce;
		v.kn                    = p.kn;
		v.elasticEnergy         = p.elasticEnergy;
		return v;
	}

	void storeVariables(ElastoPlasticAdhesivePhys& p, const epa::ContactVariables<Real, Vector3r>& v, const Vector3r& normal)
	{
		p.shearForce            = v.shearForce;
		p.ks                    = v.ks;
		p.yielded               = v.yielded;
		p.maxOverlap            = v.maxOverlap;
		p.maxContactRadius      = v.maxContactRadius;
		p.residualOverlap       = v.residualOverlap;
		p.plasticDissipation    = v.plasticDissipation;
		p.adhesionWork          = v.adhesionWork;
		p.frictionDissipation   = v.frictionDissipation;
		p.prevOverlap           = v.prevOverlap;
		p.prevAdhesionForce     = v.prevAdhesionForce;
		p.overlap               = v.overlap;
		p.contactRadius         = v.contactRadius;
		p.branch                = v.branch;
		p.normalForceNoAdhesion = v.normalForceNoAdhesion;
		p.adhesionForce         = v.adhesionForce;
		p.kn                    = v.kn;
		p.elasticEnergy         = v.elasticEnergy;
		p.normalForce           = v.normalForce * normal;
	}
} // namespace

bool Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive::go(shared_ptr<IGeom>& ig, shared_ptr<IPhys>& ip, Interaction* I)
{
	auto*     geom = static_cast<ScGeom*>(ig.get());
	auto*     phys = static_cast<ElastoPlasticAdhesivePhys*>(ip.get());
	const int id1 = I->getId1(), id2 = I->getId2();
	if (!phys->valid) { // the Ip2 reported the invalid parameter; apply nothing
		phys->normalForce = phys->shearForce = Vector3r::Zero();
		return true;
	}
	if (phys->registeredBy != this) registerContact(*phys, ip, *I);
	const bool track = scene->trackEnergy;
	if (track) ensureEnergyIds();
	const Real h = geom->penetrationDepth;
	if (!std::isfinite(h)) {
		std::ostringstream o;
		o << "ElastoPlasticAdhesive: non-finite overlap h=" << h << " between bodies " << id1 << " and " << id2 << " at iteration " << scene->iter;
		ElastoPlasticAdhesiveFaultCheck::report(o.str());
		phys->normalForce = phys->shearForce = Vector3r::Zero();
		return true;
	}
	// du: the tangential displacement of the contact points over the step; the shear force carried with
	// the contact's rotation by the geometry (normal change and twist); then one step of the law
	// (cpp/ContactStep.hpp, shared with SphereContactLoop).
	const Vector3r du = contactPointShear(*geom, *I);
	Vector3r       FtRotated(phys->shearForce);
	geom->rotate(FtRotated);
	auto                    v = variablesOf(*phys);
	epa::StepEnergies<Real> e;
	const auto              inverseMass = [&]() {
                const Body& b1 = *Body::byId(id1, scene);
                const Body& b2 = *Body::byId(id2, scene);
                return epa::inverseTangentialMass(b1, geom->contactPoint, scene) + epa::inverseTangentialMass(b2, geom->contactPoint, scene);
	};
	const epa::StepStatus status = epa::advanceContact(
	        phys->constants(), v, e, h, FtRotated, du, phys->bulkForce, phys->frictionModel, scene->dt, slidingStopFraction, keepSeparated, track, inverseMass);
	if (status == epa::StepStatus::NonFiniteForce) {
		std::ostringstream o;
		o << "ElastoPlasticAdhesive: non-finite normal force between bodies " << id1 << " and " << id2 << " (h=" << h << " m) at iteration "
		  << scene->iter;
		ElastoPlasticAdhesiveFaultCheck::report(o.str());
		phys->normalForce = phys->shearForce = Vector3r::Zero();
		return true;
	}
	storeVariables(*phys, v, geom->normal);
	if (track) {
		if (status == epa::StepStatus::Closed) {
			scene->energy->add(e.elastic, elasticStoredName, elasticIx, /*reset every step*/ true);
			if (e.plastic != 0) scene->energy->add(e.plastic, plasticDissipationName, plasticIx, false);
		}
		if (e.adhesion != 0) scene->energy->add(e.adhesion, adhesionWorkName, adhesionIx, false);
		if (e.friction != 0) scene->energy->add(e.friction, frictionDissipationName, frictionIx, false);
	}
	if (status == epa::StepStatus::Opened) {
		phys->separated = true; // the interaction is deleted; the law keeps this phys in contactHistory
		return false;
	}

	if (bulkArmedAt + 1 == scene->iter) recordForBulk(*phys, *geom, *I);

	// ---- apply at the contact point (torques matter for 3D runs with rotations)
	const State*   s1     = Body::byId(id1, scene)->state.get();
	const State*   s2     = Body::byId(id2, scene)->state.get();
	const Vector3r shift2 = scene->isPeriodic ? Vector3r(scene->cell->hSize * I->cellDist.cast<Real>()) : Vector3r::Zero();
	applyForceAtContactPoint(-phys->normalForce - phys->shearForce, geom->contactPoint, id1, s1->se3.position, id2, s2->se3.position + shift2);
	return true;
}

// ------------------------------------------------------------------ Law2: the contacts for BulkResponse
void Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive::armBulkRecording(long iter, int threads)
{
	threads = std::max(1, threads);
	if (int(bulkEntries.size()) != threads) {
		bulkEntries.assign(threads, {});
		bulkEntriesIter.assign(threads, -1);
	}
	bulkOverflow = false;
	bulkArmedAt  = iter;
}

void Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive::recordForBulk(ElastoPlasticAdhesivePhys& phys, const ScGeom& geom, const Interaction& I)
{
#ifdef YADE_OPENMP
	const size_t t = static_cast<size_t>(omp_get_thread_num());
#else
	const size_t t = 0;
#endif
	if (t >= bulkEntries.size()) {
		bulkOverflow = true;
		return;
	}
	auto& entries = bulkEntries[t];
	if (bulkEntriesIter[t] != scene->iter) {
		entries.clear();
		bulkEntriesIter[t] = scene->iter;
	}
	entries.push_back({ &phys, I.linIx, I.getId1(), I.getId2(), geom.penetrationDepth, phys.contactRadius, geom.normal, geom.contactPoint });
	// BulkResponse sets them for the contacts with a bulk side (this step's friction has used them)
	phys.bulkForce = phys.bulkStiffness = 0;
}

bool Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive::bulkEntriesOf(long iter, std::vector<BulkEntry>& out) const
{
	out.clear();
	if (bulkArmedAt + 1 != iter || bulkOverflow) return false;
	for (size_t t = 0; t < bulkEntries.size(); ++t)
		if (bulkEntriesIter[t] == iter) out.insert(out.end(), bulkEntries[t].begin(), bulkEntries[t].end());
	// the threads took chunks of the container: put them back in its order (one thread: already)
	const auto byPlace = [](const BulkEntry& a, const BulkEntry& b) { return a.linIx < b.linIx; };
	if (!std::is_sorted(out.begin(), out.end(), byPlace)) std::sort(out.begin(), out.end(), byPlace);
	return true;
}

// The tangential displacement of the contact points over the step, (v2 + w2 x c2) - (v1 + w1 x c1)
// projected on the contact plane, times dt, with c the lever arms to the contact point: the
// displacement at which the force applied there does work. YADE's ScGeom::shearIncrement with
// avoidGranularRatcheting multiplies the translational part by (R1+R2)/(R1+R2-h) (about 1 % at the
// overlaps of compaction), which no equation of motion contains: the energy audit could not close.
Vector3r Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive::contactPointShear(const ScGeom& geom, const Interaction& I) const
{
	const State&   s1       = *Body::byId(I.getId1(), scene)->state;
	const State&   s2       = *Body::byId(I.getId2(), scene)->state;
	const Vector3r shift2   = scene->isPeriodic ? scene->cell->intrShiftPos(I.cellDist) : Vector3r::Zero();
	const Vector3r shiftVel = scene->isPeriodic ? scene->cell->intrShiftVel(I.cellDist) : Vector3r::Zero();
	const Vector3r c1       = geom.contactPoint - s1.pos;
	const Vector3r c2       = geom.contactPoint - (s2.pos + shift2);
	Vector3r       v        = (s2.vel + s2.angVel.cross(c2)) - (s1.vel + s1.angVel.cross(c1)) + shiftVel;
	v -= geom.normal.dot(v) * geom.normal;
	return v * scene->dt;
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

std::string ElastoPlasticAdhesiveFaultCheck::takeRaised()
{
	const std::lock_guard<std::mutex> lock(faultMutex);
	std::string                       m;
	m.swap(raisedMessage);
	return m;
}

void ElastoPlasticAdhesiveFaultCheck::action()
{
	if (faultPending) {
		std::string m = take();
		{
			const std::lock_guard<std::mutex> lock(faultMutex);
			raisedMessage = m;
		}
		throw std::runtime_error(m);
	}
	// A serial point after the interaction loop: purge the histories of erased bodies now and then.
	for (const auto& e : scene->engines) {
		const auto* loop = dynamic_cast<const InteractionLoop*>(e.get());
		if (!loop) continue;
		for (const auto& f : loop->lawDispatcher->functors) {
			auto* law = dynamic_cast<Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive*>(f.get());
			if (law && law->historyPurgeInterval > 0 && scene->iter % law->historyPurgeInterval == 0) law->purgeHistory();
		}
	}
}

} // namespace yade
