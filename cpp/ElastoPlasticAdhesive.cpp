/*************************************************************************
*  yade_ext — elasto-plastic adhesive contact law (see the .hpp):       *
*  material, phys and the two Ip2. The Law2 is in                      *
*  ElastoPlasticAdhesiveLaw.cpp, its contact history in                 *
*  ElastoPlasticAdhesiveHistory.cpp, the fault engine in                *
*  ElastoPlasticAdhesiveFaultCheck.cpp.                                 *
*************************************************************************/
#include "ElastoPlasticAdhesive.hpp"
#include <core/Omega.hpp>
#include <core/Scene.hpp>
#include <pkg/common/Sphere.hpp>
#include <sstream>

namespace yade {

YADE_PLUGIN((ElastoPlasticAdhesiveMat)(ElastoPlasticAdhesivePhys)(Ip2_ElastoPlasticAdhesiveMat_ElastoPlasticAdhesiveMat_ElastoPlasticAdhesivePhys)(
        Ip2_FrictMat_ElastoPlasticAdhesiveMat_ElastoPlasticAdhesivePhys)(Law2_ScGeom_ElastoPlasticAdhesivePhys_ElastoPlasticAdhesive)(
        ElastoPlasticAdhesiveFaultCheck));

namespace {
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
			// by class name, so that the law does not depend on the engine's type (BulkResponse.hpp depends on the law's)
			if (e && e->getClassName() == "BulkResponse") return false;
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

} // namespace yade
