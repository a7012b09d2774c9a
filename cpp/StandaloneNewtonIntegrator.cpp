/*************************************************************************
*  yade_ext — StandaloneNewtonIntegrator (see the .hpp)                  *
*  Every formula below is NewtonIntegrator.cpp's (YADE 2025.2.0), in its *
*  order; only the reads ahead and the scenes it leaves to it are ours.  *
*************************************************************************/
#include "StandaloneNewtonIntegrator.hpp"
#include <core/Scene.hpp>
#include <core/Bound.hpp>
#include <core/State.hpp>

namespace yade {

YADE_PLUGIN((StandaloneNewtonIntegrator));
CREATE_LOGGER(StandaloneNewtonIntegrator);

namespace newton {

	// NewtonIntegrator::cundallDamp2nd: 2nd-order non-viscous damping of an acceleration
	inline void cundallDamp2nd(Real damping, const Real& dt, const Vector3r& vel, Vector3r& accel)
	{
		for (int i = 0; i < 3; i++)
			accel[i] *= 1 - damping * math::sign(accel[i] * (vel[i] + 0.5 * dt * accel[i]));
	}

	// NewtonIntegrator::computeAccel, computeAccelWithoutGravity, addGravity, computeAngAccel
	inline Vector3r computeAccel(const Vector3r& force, const Real& mass, int blockedDOFs, const Vector3r& gravity)
	{
		if (blockedDOFs == 0) return (force / mass + gravity);
		Vector3r ret(Vector3r::Zero());
		for (int i = 0; i < 3; i++)
			if (!(blockedDOFs & State::axisDOF(i, false))) ret[i] += force[i] / mass + gravity[i];
		return ret;
	}
	inline Vector3r computeAccelWithoutGravity(const Vector3r& force, const Real& mass, int blockedDOFs)
	{
		if (blockedDOFs == 0) return (force / mass);
		Vector3r ret(Vector3r::Zero());
		for (int i = 0; i < 3; i++)
			if (!(blockedDOFs & State::axisDOF(i, false))) ret[i] += force[i] / mass;
		return ret;
	}
	inline Vector3r addGravity(int blockedDOFs, const Vector3r& gravity)
	{
		if (blockedDOFs == 0) return (gravity);
		Vector3r ret(Vector3r::Zero());
		for (int i = 0; i < 3; i++)
			if (!(blockedDOFs & State::axisDOF(i, false))) ret[i] = gravity[i];
		return ret;
	}
	inline Vector3r computeAngAccel(const Vector3r& torque, const Vector3r& inertia, int blockedDOFs)
	{
		if (blockedDOFs == 0) return torque.cwiseQuotient(inertia);
		Vector3r ret(Vector3r::Zero());
		for (int i = 0; i < 3; i++)
			if (!(blockedDOFs & State::axisDOF(i, true))) ret[i] += torque[i] / inertia[i];
		return ret;
	}

	//! Ask for the memory of a body's integration: the fields of its State that the step reads and
	//! writes (se3 to densityScaling) and its Bound's reference position and sweep length.
	inline void fetchAhead(const Body* b)
	{
		if (!b) return;
		if (const State* s = b->state.get()) {
			const char* first = reinterpret_cast<const char*>(&s->se3);
			const char* last  = reinterpret_cast<const char*>(&s->densityScaling);
			for (const char* p = first; p <= last; p += 64)
				__builtin_prefetch(p, 1);
			__builtin_prefetch(last, 1);
		}
		if (const Bound* bd = b->bound.get()) {
			__builtin_prefetch(&bd->refPos, 0);
			__builtin_prefetch(&bd->sweepLength, 0);
		}
	}

} // namespace newton

std::string StandaloneNewtonIntegrator::unsupported()
{
	if (scene->isPeriodic) return "a periodic cell";
	BodyContainer& bodies = *scene->bodies;
	const size_t   n      = bodies.size();
	const size_t   ahead  = size_t(std::max(0, prefetchDistance)) * 2;
	for (size_t i = 0; i < n; ++i) { // the flags only, in a short loop, asking for the bodies ahead
		if (ahead > 0 && i + ahead < n) __builtin_prefetch(bodies[i + ahead].get());
		const shared_ptr<Body>& b = bodies[i];
		if (!b) continue;
		if (b->isClump()) return "clumps (body " + std::to_string(b->id) + ")";
		if (exactAsphericalRot && b->isAspherical() && ((b->state->blockedDOFs & State::DOF_RXRYRZ) == State::DOF_NONE))
			return "a body integrated with the aspherical rotation (body " + std::to_string(b->id) + ")";
	}
	return "";
}

// EnergyTracker::add without its name once the term has an index: the call with a string literal builds a
// std::string per body and term (12 % of the integration of a scene in cache); the same sums otherwise
void StandaloneNewtonIntegrator::addEnergyTerm(const Real& val, const char* name, int& ix, bool reset)
{
	if (ix < 0) scene->energy->add(val, name, ix, reset);
	else
		scene->energy->energies.add(ix, val);
}

// NewtonIntegrator::updateEnergy
void StandaloneNewtonIntegrator::addEnergy(const Body& b, const State* state, const Vector3r& fluctVel, const Vector3r& f, const Vector3r& m)
{
	if (damping != 0. && state->isDamped) {
		addEnergyTerm(
		        fluctVel.cwiseAbs().dot((f + state->mass * gravity).cwiseAbs()) * damping * scene->dt, "nonviscDamp", nonviscDampIx, /*non-incremental*/ false);
		addEnergyTerm(state->angVel.cwiseAbs().dot(m.cwiseAbs()) * damping * scene->dt, "nonviscDamp", nonviscDampIx, false);
	}
	Real Etrans = .5 * state->mass * fluctVel.squaredNorm();
	Real Erot;
	if (b.isAspherical()) { // a box or facet whose rotations are blocked (unsupported() leaves the others to the base)
		const Matrix3r mI = state->inertia.asDiagonal();
		Matrix3r       T  = state->ori.toRotationMatrix();
		Erot              = .5 * b.state->angVel.dot((T * mI * T.transpose()) * b.state->angVel);
	} else {
		Erot = 0.5 * state->angVel.dot(state->inertia.cwiseProduct(state->angVel));
	}
	if (!kinSplit) addEnergyTerm(Etrans + Erot, "kinetic", kinEnergyIx, /*non-incremental*/ true);
	else {
		addEnergyTerm(Etrans, "kinTrans", kinEnergyTransIx, true);
		addEnergyTerm(Erot, "kinRot", kinEnergyRotIx, true);
	}
	addEnergyTerm(-gravity.dot(b.state->vel) * b.state->mass * scene->dt, "gravWork", fieldWorkIx, /*non-incremental*/ false);
}

// NewtonIntegrator::action's work on one standalone body of an aperiodic scene, with the spherical rotation
void StandaloneNewtonIntegrator::integrate(Body& b, const Real& dt, bool trackEnergy)
{
	State*            state = b.state.get();
	const Body::id_t& id    = b.getId();
	Vector3r          f     = scene->forces.getForce(id);
	Vector3r          m     = scene->forces.getTorque(id);
	Vector3r          fluctVel = state->vel; // aperiodic: the absolute velocity
	if (trackEnergy) addEnergy(b, state, fluctVel, f, m);
	if (state->blockedDOFs != State::DOF_ALL) {
		Vector3r linAccel;
		if (dampGravity) {
			linAccel = newton::computeAccel(f, state->mass, state->blockedDOFs, gravity);
			if (densityScaling) linAccel *= state->densityScaling;
			if (state->isDamped) newton::cundallDamp2nd(damping, dt, fluctVel, linAccel);
		} else {
			linAccel = newton::computeAccelWithoutGravity(f, state->mass, state->blockedDOFs);
			if (state->isDamped) newton::cundallDamp2nd(damping, dt, fluctVel, linAccel);
			linAccel += newton::addGravity(state->blockedDOFs, gravity);
			if (densityScaling) linAccel *= state->densityScaling;
		}
		state->vel += dt * linAccel;
		Vector3r angAccel = newton::computeAngAccel(m, state->inertia, state->blockedDOFs);
		if (densityScaling) angAccel *= state->densityScaling;
		if (state->isDamped) newton::cundallDamp2nd(damping, dt, state->angVel, angAccel);
		state->angVel += dt * angAccel;
	}
	state->pos += state->vel * dt; // leapfrogTranslate
	Real angle2 = state->angVel.squaredNorm(); // leapfrogSphericalRotate
	if (angle2 != 0) {
		Real        angle = sqrt(angle2);
		Quaternionr q(AngleAxisr(angle * dt, state->angVel / angle));
		state->ori = q * state->ori;
	}
	state->ori.normalize();
}

void StandaloneNewtonIntegrator::action()
{
	timingDeltas->start();
	fallbackBecause = baseCode ? "baseCode" : unsupported();
	if (!fallbackBecause.empty()) {
		NewtonIntegrator::action(); // its timings start again there
		return;
	}
	timingDeltas->checkpoint("bodies' flags");
	scene->forces.sync();
	timingDeltas->checkpoint("forces sync");
	if (warnNoForceReset && scene->forces.lastReset < scene->iter)
		LOG_WARN(
		        "O.forces last reset in step " << scene->forces.lastReset << ", while the current step is " << scene->iter
		                                       << ". Did you forget to include ForceResetter in O.engines?");
	const Real& dt = scene->dt;
	if (scene->cell->velGradChanged || scene->cell->nextVelGrad != Matrix3r::Zero()) {
		scene->cell->velGrad        = scene->cell->nextVelGrad;
		scene->cell->velGradChanged = 0;
		scene->cell->nextVelGrad    = Matrix3r::Zero();
	}
	maxVelocitySq          = 0; // aperiodic (the cell's motion counts only in a periodic scene)
	const bool trackEnergy = scene->trackEnergy;
#ifdef YADE_OPENMP
	for (Real& thrMaxVSq : threadMaxVelocitySq)
		thrMaxVSq = 0;
#endif
	// YADE_PARALLEL_FOREACH_BODY_BEGIN's loop (the same bodies in the same threads' chunks), reading ahead
	BodyContainer& bodies = *scene->bodies;
	bodies.updateRealBodies();
	const vector<Body::id_t>& realBodies = bodies.realBodies;
	const bool                redirect   = bodies.useRedirection;
	const Body::id_t          sz(redirect ? realBodies.size() : bodies.size());
	const int                 ahead = std::max(0, prefetchDistance);
#ifdef YADE_OPENMP
#pragma omp parallel for
#endif
	for (int k = 0; k < sz; k++) {
		if (ahead > 0 && k + ahead < sz) newton::fetchAhead(bodies[redirect ? realBodies[k + ahead] : k + ahead].get());
		if (not redirect and not bodies[k]) continue;
		const shared_ptr<Body>& b = bodies[redirect ? realBodies[k] : k];
		if (b->isClumpMember()) continue; // as the base (a member of a clump is moved with it)
		if ((mask > 0) and not b->maskCompatible(mask)) continue;
		integrate(*b, dt, trackEnergy);
		saveMaximaDisplacement(b);
	}
	timingDeltas->checkpoint("motion integration");
#ifdef YADE_OPENMP
	for (const Real& thrMaxVSq : threadMaxVelocitySq)
		maxVelocitySq = math::max(maxVelocitySq, thrMaxVSq);
#endif
	timingDeltas->checkpoint("sync max vel");
	timingDeltas->checkpoint("terminate");
}

} // namespace yade
