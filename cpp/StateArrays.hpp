/*************************************************************************
*  yade_ext — StateArrays: whole-scene state read in C++ for sampling   *
*************************************************************************/
#pragma once

#include <lib/serialization/Serializable.hpp>

namespace yade {

/*! A scenario samples its state every ~100 steps (3D impact: every 0.1 µs). In Python, a loop over
    3000 bodies reading state.pos or the leapfrog kinetic energy cost 20-30 ms a pass, more than
    the 100 steps it sampled (3D impact: 30 % of the run). These static functions do those loops
    in C++. */
class StateArrays : public Serializable {
public:
	//! Kinetic energy paired with the last force evaluation (yade_ext.energy.kinetic_on_step):
	//! sum over dynamic bodies that are not clump members of 1/2 m v(n+1/2).v(n-1/2), with
	//! v(n-1/2) = v(n+1/2) - F(n) dt / m on free DOFs (likewise for rotations).
	static Real kineticOnStep();
	//! Positions of bodies ``ids`` as float64 bytes (x0 y0 z0 x1 ...), for numpy.frombuffer.
	static boost::python::object positions(const std::vector<int>& ids);
	//! Translational kinetic energy of bodies ``ids`` at their current (mid-step) velocities:
	//! sum of 1/2 m v.v, in the order of ``ids`` (the 3D impact's stroke-end test, every sample).
	static Real translationalKinetic(const std::vector<int>& ids);
	//! Rotational kinetic energy of bodies ``ids`` at their current angular velocities: sum of
	//! 1/2 w'.I w' with w' the angular velocity in the body's principal frame (the stroke-end test).
	static Real rotationalKinetic(const std::vector<int>& ids);
	//! Over the real interactions: the largest overlap / radius (the smaller particle radius of the
	//! pair; ``radii[k]`` belongs to ``ids[k]``, other bodies count as infinitely large) and the
	//! number of particle-particle contacts with positive overlap (the 3D sample's coordination).
	static boost::python::tuple contactStats(const std::vector<int>& ids, const std::vector<Real>& radii);
	//! Trace of the Love-Weber stress of each body of ``ids`` (YADE's utils.bodyStressTensors, the
	//! same arithmetic in the same interaction order), float64 bytes: the 3D sample's slice stress
	//! read it from 3000 Python matrices every sample (~12 ms at compaction density).
	static boost::python::object stressTraces(const std::vector<int>& ids);
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS_CTOR_PY(StateArrays,Serializable,"Scene state read in C++ for the scenarios' sampling (static functions): :yref:`kineticOnStep<StateArrays.kineticOnStep>`, :yref:`positions<StateArrays.positions>`, :yref:`translationalKinetic<StateArrays.translationalKinetic>`, :yref:`rotationalKinetic<StateArrays.rotationalKinetic>`, :yref:`contactStats<StateArrays.contactStats>` and :yref:`stressTraces<StateArrays.stressTraces>`.",
		/*attrs*/,
		/*ctor*/,
		.def("kineticOnStep",&StateArrays::kineticOnStep,"Kinetic energy [J] at the last force evaluation: sum over dynamic bodies (clump members excluded: their clump's slot holds their forces) of 1/2 m v(n+1/2).(v(n+1/2) - F dt/m) on free DOFs, and the same for rotations with the principal inertia; for an aspherical body rotating freely (a clump) 1/2 w(n+1/2).(L(n+1/2) - T dt) with its world angular momentum L (see yade_ext.energy.kinetic_on_step).").staticmethod("kineticOnStep")
		.def("positions",&StateArrays::positions,(boost::python::arg("ids")),"Positions of bodies ``ids`` as bytes of float64 (x, y, z per body): ``numpy.frombuffer(StateArrays.positions(ids)).reshape(-1, 3)``. ValueError for an id that is not a body.").staticmethod("positions")
		.def("translationalKinetic",&StateArrays::translationalKinetic,(boost::python::arg("ids")),"Translational kinetic energy [J] of bodies ``ids`` at their current velocities, sum of 1/2 m v.v in the order of ``ids`` (no rotation, no leapfrog correction). ValueError for an id that is not a body.").staticmethod("translationalKinetic")
		.def("rotationalKinetic",&StateArrays::rotationalKinetic,(boost::python::arg("ids")),"Rotational kinetic energy [J] of bodies ``ids`` at their current angular velocities: sum of $\\frac12\\sum_i I_i \\omega_i'^2$ with $\\omega'$ the angular velocity in the body's principal frame (:yref:`State.inertia`), in the order of ``ids`` (no leapfrog correction). ValueError for an id that is not a body.").staticmethod("rotationalKinetic")
		.def("contactStats",&StateArrays::contactStats,(boost::python::arg("ids"),boost::python::arg("radii")),"(largest penetrationDepth / r, particle contacts) over the real interactions (ScGeom): r is the smaller of the two bodies' radii, ``radii[k]`` for body ``ids[k]`` and infinite for any other body; particle contacts count the pairs of two listed bodies with positive overlap. ValueError for an id that is not a body, for lengths that differ, for a radius that is not > 0.").staticmethod("contactStats")
		.def("stressTraces",&StateArrays::stressTraces,(boost::python::arg("ids")),"Trace [Pa] of the stress tensor of each body of ``ids`` as :yref:`bodyStressTensors<yade._utils.bodyStressTensors>` defines it ($\\sigma=\\frac{3}{4\\pi r^3}\\sum_c \\mp f_c\\otimes(x_c-x)$ over the real contacts with :yref:`GenericSpheresContact` geometry and :yref:`NormShearPhys` physics, $r$ the contact's refR of the body), as bytes of float64: ``numpy.frombuffer(StateArrays.stressTraces(ids))``; the mean stress is minus a third of it. Same arithmetic and interaction order as bodyStressTensors, for the listed bodies only. ValueError for an id that is not a body.").staticmethod("stressTraces")
	);
	// clang-format on
	DECLARE_LOGGER;
};
REGISTER_SERIALIZABLE(StateArrays);

} // namespace yade
