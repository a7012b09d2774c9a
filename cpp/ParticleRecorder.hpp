/*************************************************************************
*  yade_ext — ParticleRecorder: fast sampling of particle time series   *
*  (position, velocity, net force, deformation) for the scenarios.      *
*  Sampling in C++ keeps recording out of the per-step Python cost.      *
*************************************************************************/
#pragma once

#include <pkg/common/PeriodicEngines.hpp>
#include <boost/python.hpp>

namespace yade {

class ParticleRecorder : public PeriodicEngine {
	std::vector<int> column; // body id -> column in a sample (-1: not recorded)
	void             buildColumns();

public:
	static constexpr int nValues = 10; // x y z vx vy vz fx fy fz deformation
	void                 action() override;
	//! The samples as bytes of float64, shape (nSamples, len(ids), 10), for numpy.frombuffer.
	boost::python::object rawBytes() const;
	int                   nSamples() const { return static_cast<int>(times.size()); }
	void                  clear()
	{
		times.clear();
		data.clear();
	}
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS_CTOR_PY(ParticleRecorder,PeriodicEngine,"Record, every period (:yref:`PeriodicEngine` timing: iterPeriod/virtPeriod), the position, velocity and net force (from :yref:`O.forces<Omega.forces>`; for a clump, the sum over its members) of the bodies in :yref:`ids<ParticleRecorder.ids>`, and their deformation: the sum over their contacts (:yref:`ElastoPlasticAdhesivePhys`) of their share of the contact deformation — half of a sphere–sphere contact, all of a contact with a non-sphere body — where the contact deformation is the overlap $h$ while the contact is closed and its permanent deformation $h_{res}$ once it has opened (also after the interaction was deleted: the law's kept history counts). Summed over particles this is the total overlap of the contacts, so it equals the shortening of a gap-free chain. Place after the interaction loop and before :yref:`NewtonIntegrator` (forces and positions of the same step).",
		((vector<int>,ids,,Attr::triggerPostLoad,"Bodies to record, in the order of the columns."))
		((vector<Real>,times,,(Attr::readonly | Attr::hidden),"Sample times [s]."))
		((vector<Real>,data,,(Attr::readonly | Attr::hidden),"Samples, flattened (sample, body, value)."))
		,
		/*ctor*/,
		.def("rawBytes",&ParticleRecorder::rawBytes,"Samples as float64 bytes of shape (nSamples, len(ids), 10): x, y, z, vx, vy, vz, fx, fy, fz, deformation.")
		.def("timesBytes",&ParticleRecorder::timesBytes,"Sample times as float64 bytes.")
		.def("nSamples",&ParticleRecorder::nSamples,"Number of samples.")
		.def("clear",&ParticleRecorder::clear,"Forget all samples.")
	);
	// clang-format on
	boost::python::object timesBytes() const;
	void                  postLoad(ParticleRecorder&) { column.clear(); }
};
REGISTER_SERIALIZABLE(ParticleRecorder);

} // namespace yade
