/*************************************************************************
*  yade_ext._contact_law: the pure functions of the contact law         *
*  (ElastoPlasticAdhesiveFormulas.hpp, the very code the Law2 runs),     *
*  exposed to Python so tests can check them without a simulation.      *
*************************************************************************/
#include "../ContactStep.hpp"
#include "../ElastoPlasticAdhesiveFormulas.hpp"
#include "../NeighbourGrid.hpp"
#include <Eigen/Core>
#include <array>
#include <boost/python.hpp>

namespace py  = boost::python;
namespace epa = yade::epa;
using K       = epa::PairConstants<double>;

namespace {
py::tuple normalResponse(const K& k, double h0, bool yielded, double h)
{
	epa::NormalHistory<double> hist { h0, yielded };
	const auto                 r = epa::normalResponse(k, hist, h);
	return py::make_tuple(r.force, r.forceNoAdhesion, r.adhesion, r.radius, int(r.branch), hist.h0, hist.yielded);
}
py::tuple unloading(const K& k, double h0, double h)
{
	const auto u = epa::unloading(k, h0, h);
	return py::make_tuple(u.force, u.radius);
}
double elasticEnergy(const K& k, double h0, bool yielded, double h) { return epa::elasticEnergy(k, epa::NormalHistory<double> { h0, yielded }, h); }
// the law's own path (ContactStep.hpp): the energy at the response normalResponse found, its asin reused
double elasticEnergyAtResponse(const K& k, double h0, bool yielded, double h)
{
	epa::NormalHistory<double> hist { h0, yielded };
	const auto                 r = epa::normalResponse(k, hist, h);
	return epa::elasticEnergy(k, hist, h, r);
}
double plasticDissipation(const K& k, double h0, bool yielded) { return epa::plasticDissipation(k, epa::NormalHistory<double> { h0, yielded }); }
double frictionLimit(const K& k, double forceNoAdhesion)
{
	epa::NormalResponse<double> r { 0, forceNoAdhesion, 0, 0, epa::Branch::Elastic };
	return epa::frictionLimit(k, r);
}
double criticalTimeStep(double m, double k, double ft) { return epa::criticalTimeStep(m, k, ft); }
// One step of the law (ContactStep.hpp's advanceContact, no tangential motion) from a contact's history, and
// the same step's normal outputs as lastStepOutputs gives them back from what the step carried forward (the
// history and the last overlap only: SphereContactLoop's records keep no more).
py::tuple stepAndRecompute(const K& k, double h0, bool yielded, double prevOverlap, double h, bool keepSeparated)
{
	using V = Eigen::Vector3d;
	epa::ContactVariables<double, V> v;
	v.maxOverlap  = h0;
	v.yielded     = yielded;
	v.prevOverlap = prevOverlap;
	epa::StepEnergies<double> e;
	const auto                status = epa::advanceContact(
                k, v, e, h, V(V::Zero()), V(V::Zero()), 0.0, 0, 1e-9, 0.5, keepSeparated, true, [] { return 0.0; });
	epa::ContactVariables<double, V> carried; // what the records keep: the carried variables only
	epa::copyCarried(carried, v);
	epa::lastStepOutputs(k, carried);
	const auto outputs = [](const epa::ContactVariables<double, V>& x) {
		return py::make_tuple(x.overlap, x.contactRadius, x.branch, x.normalForceNoAdhesion, x.adhesionForce, x.kn, x.normalForce);
	};
	return py::make_tuple(int(status), outputs(v), outputs(carried));
}
// SphereContactLoop's neighbour list (NeighbourGrid.hpp): positions as a list of (x, y, z), radii a list
py::list pairsWithin(const py::list& positions, const py::list& radii, double skin, double orderCell)
{
	std::vector<std::array<double, 3>> pos;
	std::vector<double>                rad;
	for (long i = 0; i < py::len(positions); ++i) {
		py::object p = positions[i];
		pos.push_back({ py::extract<double>(p[0]), py::extract<double>(p[1]), py::extract<double>(p[2]) });
		rad.push_back(py::extract<double>(radii[i]));
	}
	py::list out;
	for (const auto& ab : yade::nbr::pairsWithin(pos, rad, skin, orderCell))
		out.append(py::make_tuple(ab.first, ab.second));
	return out;
}
unsigned long long mortonKey(unsigned long long x, unsigned long long y, unsigned long long z) { return yade::nbr::mortonKey(x, y, z); }
} // namespace

BOOST_PYTHON_MODULE(_contact_law)
{
	py::scope().attr("__doc__") = "Pure functions of the elasto-plastic adhesive contact law (C++, shared with the YADE Law2 functor).";
	py::class_<K>("PairConstants", "Pair constants and derived values (see ElastoPlasticAdhesivePhys).")
	        .def_readonly("R0", &K::R0)
	        .def_readonly("Estar", &K::Estar)
	        .def_readonly("Gstar", &K::Gstar)
	        .def_readonly("sigmaY", &K::sigmaY)
	        .def_readonly("c2", &K::c2)
	        .def_readonly("w", &K::w)
	        .def_readonly("mu", &K::mu)
	        .def_readonly("p0", &K::p0)
	        .def_readonly("hertzCoeff", &K::hertzCoeff)
	        .def_readonly("plasticStiff", &K::plasticStiff)
	        .def_readonly("adhesionCoeff", &K::adhesionCoeff)
	        .def_readonly("yieldOverlap", &K::yieldOverlap);
	py::def("makePairConstants",
	        &epa::makePairConstants<double>,
	        (py::arg("R0"), py::arg("Estar"), py::arg("Gstar"), py::arg("sigmaY"), py::arg("c2"), py::arg("w"), py::arg("mu")));
	py::def("effectiveRadius", &epa::effectiveRadius<double>, (py::arg("Rp"), py::arg("Rq")));
	py::def("effectiveModulus", &epa::effectiveModulus<double>, (py::arg("Ep"), py::arg("nup"), py::arg("Eq"), py::arg("nuq")));
	py::def("effectiveShearModulus", &epa::effectiveShearModulus<double>, (py::arg("Ep"), py::arg("nup"), py::arg("Eq"), py::arg("nuq")));
	py::def("hertzForce", &epa::hertzForce<double>, (py::arg("k"), py::arg("h")));
	py::def("plasticForce", &epa::plasticForce<double>, (py::arg("k"), py::arg("h")));
	py::def("hertzContactRadius", &epa::hertzContactRadius<double>, (py::arg("k"), py::arg("h")));
	py::def("plasticContactRadius", &epa::plasticContactRadius<double>, (py::arg("k"), py::arg("h")));
	py::def("residualOverlap", &epa::residualOverlap<double>, (py::arg("k"), py::arg("h0")));
	py::def("adhesionForce", &epa::adhesionForce<double>, (py::arg("k"), py::arg("a")));
	py::def("unloading", &unloading, (py::arg("k"), py::arg("h0"), py::arg("h")), "(force without adhesion, contact radius) on the unloading curve from h0.");
	py::def("normalResponse",
	        &normalResponse,
	        (py::arg("k"), py::arg("h0"), py::arg("yielded"), py::arg("h")),
	        "(force, forceNoAdhesion, adhesion, radius, branch, new h0, new yielded) for overlap h and history (h0, yielded).");
	py::def("elasticEnergy", &elasticEnergy, (py::arg("k"), py::arg("h0"), py::arg("yielded"), py::arg("h")));
	py::def("elasticEnergyAtResponse", &elasticEnergyAtResponse, (py::arg("k"), py::arg("h0"), py::arg("yielded"), py::arg("h")),
	        "elasticEnergy as the law computes it in a step: at the point normalResponse found (its h0 advanced), the unloading branch's asin reused.");
	py::def("plasticDissipation", &plasticDissipation, (py::arg("k"), py::arg("h0"), py::arg("yielded")));
	py::def("loadingWork", &epa::loadingWork<double>, (py::arg("k"), py::arg("h0")));
	py::def("frictionLimit", &frictionLimit, (py::arg("k"), py::arg("forceNoAdhesion")));
	py::def("tangentialStiffness", &epa::tangentialStiffness<double>, (py::arg("k"), py::arg("a")));
	py::def("stepAndRecompute", &stepAndRecompute,
	        (py::arg("k"), py::arg("h0"), py::arg("yielded"), py::arg("prevOverlap"), py::arg("h"), py::arg("keepSeparated") = false),
	        "(status 0 closed / 1 opened / 2 non-finite, the step's normal outputs, lastStepOutputs' from the carried history): outputs are "
	        "(overlap, contactRadius, branch, normalForceNoAdhesion, adhesionForce, kn, normalForce).");
	py::def("criticalTimeStep", &criticalTimeStep, (py::arg("mass"), py::arg("stiffness"), py::arg("ft") = 0.01));
	py::def("pairsWithin", &pairsWithin, (py::arg("positions"), py::arg("radii"), py::arg("skin"), py::arg("orderCell")),
	        "SphereContactLoop's neighbour list: the pairs (a, b), a < b, closer than r_a + r_b + skin, in its Morton order.");
	py::def("mortonKey", &mortonKey, (py::arg("ix"), py::arg("iy"), py::arg("iz")), "Morton (Z-order) key of a cell, x in bit 0.");
}
