/*************************************************************************
*  yade_ext — SphereContactLoop: O.save / O.load of the contacts, and    *
*  reading them from Python                                              *
*************************************************************************/
#include "SphereContactLoop.hpp"
#include <core/Omega.hpp>
#include <core/Scene.hpp>
#include <boost/python.hpp>

namespace yade {

namespace {
	// The variables packed for O.save, in a fixed order (unpack reads the same).
	constexpr int variableReals = 21;
	void          pack(std::vector<Real>& out, const SphereContactLoop::Variables& v)
	{
		for (int i = 0; i < 3; ++i)
			out.push_back(v.shearForce[i]);
		for (Real x : { v.ks, Real(v.yielded), v.maxOverlap, v.maxContactRadius, v.residualOverlap, v.plasticDissipation, v.adhesionWork,
		                v.frictionDissipation, v.prevOverlap, v.prevAdhesionForce, v.overlap, v.contactRadius, Real(v.branch),
		                v.normalForceNoAdhesion, v.adhesionForce, v.kn, v.normalForce, v.elasticEnergy })
			out.push_back(x);
	}
	const Real* unpack(const Real* p, SphereContactLoop::Variables& v)
	{
		for (int i = 0; i < 3; ++i)
			v.shearForce[i] = *p++;
		v.ks                    = *p++;
		v.yielded               = *p++ != 0;
		v.maxOverlap            = *p++;
		v.maxContactRadius      = *p++;
		v.residualOverlap       = *p++;
		v.plasticDissipation    = *p++;
		v.adhesionWork          = *p++;
		v.frictionDissipation   = *p++;
		v.prevOverlap           = *p++;
		v.prevAdhesionForce     = *p++;
		v.overlap               = *p++;
		v.contactRadius         = *p++;
		v.branch                = int(*p++);
		v.normalForceNoAdhesion = *p++;
		v.adhesionForce         = *p++;
		v.kn                    = *p++;
		v.normalForce           = *p++;
		v.elasticEnergy         = *p++;
		return p;
	}
} // namespace

// ------------------------------------------------------------------ O.save / O.load
// The pair list is saved in its order with the positions of the last build, so that a loaded scene
// continues with the same pairs, the same summation order and the same rebuild steps: identically.
void SphereContactLoop::preSave(SphereContactLoop&)
{
	// The scene's engines are written before its bodies: the held tools are saved in the collider
	// (Body.bounded true), so that the file loaded with other engines (the generic path, engines given by
	// hand) meets them; this engine holds them again at its next step (holdToolsAgain), and a loaded one
	// at its first.
	if (!heldTools.empty()) {
		const shared_ptr<Scene>& current = Omega::instance().getScene();
		for (Body::id_t id : heldTools)
			if (const auto& b = Body::byId(id, current)) b->setBounded(true);
		toolsBoundForSave = true;
	}
	savedPairs.clear();
	savedRecords.clear();
	savedSeparated.clear();
	savedBuild.clear();
	savedToolBuild.clear();
	if (!ready) return;
	savedBuild.push_back(skinUsed);
	for (size_t t = 0; t < tools.size(); ++t) {
		const Se3r& b = tools[t].se3AtBuild;
		savedToolBuild.push_back(Real(localIds[nParticles + t]));
		for (int d = 0; d < 3; ++d)
			savedToolBuild.push_back(b.position[d]);
		for (Real q : { b.orientation.w(), b.orientation.x(), b.orientation.y(), b.orientation.z() })
			savedToolBuild.push_back(q);
	}
	for (size_t i = 0; i < posAtBuild.size() && i < localIds.size(); ++i) {
		savedBuild.push_back(Real(localIds[i]));
		for (int d = 0; d < 3; ++d)
			savedBuild.push_back(posAtBuild[i][d]);
	}
	for (size_t k = 0; k < pairList.size(); ++k) {
		const Pair& p = pairList[k];
		savedPairs.insert(savedPairs.end(), { p.id1, p.id2, int(p.active) | int(p.hasHistory) << 1, p.frictionModel });
		const Record& r = pairRecords[k];
		for (int d = 0; d < 3; ++d)
			savedRecords.push_back(r.normal[d]);
		for (int d = 0; d < 3; ++d)
			savedRecords.push_back(r.contactPoint[d]);
		savedRecords.push_back(r.bulkForce);
		savedRecords.push_back(r.bulkStiffness);
		pack(savedRecords, variables(k));
	}
	for (const auto& q : parked) {
		if (q.second.active || !isCurrent(q.second)) continue;
		savedSeparated.push_back(firstOf(q.first));
		savedSeparated.push_back(secondOf(q.first));
		pack(savedRecords, q.second.v);
	}
}

void SphereContactLoop::postLoad(SphereContactLoop&)
{
	restorePending = !savedBuild.empty();
	ready          = false;
	// the tools it held are out of the collider in the loaded scene: they are its own again
	heldTools.clear();
	for (size_t j = 0; j + 7 < savedToolBuild.size(); j += 8)
		heldTools.push_back(Body::id_t(savedToolBuild[j]));
}

void SphereContactLoop::restoreSaved()
{
	restorePending = false;
	const size_t nSaved = savedPairs.size() / 4;
	if (savedRecords.size() != nSaved * (8 + variableReals) + savedSeparated.size() / 2 * variableReals || savedBuild.empty())
		throw std::runtime_error("SphereContactLoop: the saved contact state is inconsistent (a damaged file?)");
	auto localIndex = [&](long id) { return (id >= 0 && id < (long)localOf.size()) ? localOf[id] : -1; };
	skinUsed        = savedBuild[0];
	posAtBuild.assign(nParticles, Vector3r::Zero());
	size_t seen = 0;
	for (size_t j = 1; j + 3 < savedBuild.size(); j += 4) {
		const int i = localIndex(long(savedBuild[j]));
		if (i < 0) continue;
		posAtBuild[i] = Vector3r(savedBuild[j + 1], savedBuild[j + 2], savedBuild[j + 3]);
		++seen;
	}
	if (seen != nParticles) posAtBuild.clear(); // the particles changed: rebuild at once
	size_t toolsSeen = 0;
	for (size_t j = 0; j + 7 < savedToolBuild.size(); j += 8) {
		const int i = localIndex(long(savedToolBuild[j]));
		if (i < 0 || !isTool(i)) continue;
		Se3r& b     = tools[size_t(i) - nParticles].se3AtBuild;
		b.position  = Vector3r(savedToolBuild[j + 1], savedToolBuild[j + 2], savedToolBuild[j + 3]);
		b.orientation = Quaternionr(savedToolBuild[j + 4], savedToolBuild[j + 5], savedToolBuild[j + 6], savedToolBuild[j + 7]);
		++toolsSeen;
	}
	if (toolsSeen != tools.size()) posAtBuild.clear(); // the tools changed: rebuild at once
	pairList.clear();
	pairRecords.clear();
	pairIndexValid = false;
	const Real* q = savedRecords.data();
	for (size_t k = 0; k < nSaved; ++k) {
		const int* s = &savedPairs[4 * k];
		Record     r;
		for (int d = 0; d < 3; ++d)
			r.normal[d] = *q++;
		for (int d = 0; d < 3; ++d)
			r.contactPoint[d] = *q++;
		r.bulkForce     = *q++;
		r.bulkStiffness = *q++;
		Variables v;
		q = unpack(q, v); // the saved outputs are the step's, which variables() recomputes
		r.carry(v);
		const int a = localIndex(s[0]), b = localIndex(s[1]);
		if (a < 0 || b < 0) {
			posAtBuild.clear();
			continue;
		}
		pairList.push_back({ s[0], s[1], a, b, bool(s[2] & 1), bool(s[2] & 2), true, false, s[3] });
		pairRecords.push_back(r);
		if (pairList.back().active) setConstants(pairList.size() - 1);
	}
	for (size_t j = 0; j + 1 < savedSeparated.size(); j += 2) {
		Parked p;
		q       = unpack(q, p.v);
		p.body1 = Body::byId(savedSeparated[j], scene);
		p.body2 = Body::byId(savedSeparated[j + 1], scene);
		parked[key(savedSeparated[j], savedSeparated[j + 1])] = p;
	}
	firstToolPair = 0;
	while (firstToolPair < pairList.size() && !isTool(pairList[firstToolPair].a))
		++firstToolPair;
	pairCount = int(pairList.size());
	savedToolBuild.clear();
	savedPairs.clear();
	savedRecords.clear();
	savedSeparated.clear();
	savedBuild.clear();
}

// ------------------------------------------------------------------ reading
boost::python::dict SphereContactLoop::contacts() const
{
	namespace py = boost::python;
	py::list id1, id2, overlap, normal, contactPoint, normalForce, shearForce, contactRadius, branch, yielded, maxOverlap, kn, ks, elastic, bulk;
	for (size_t k = 0; k < pairList.size(); ++k) {
		const Pair& p = pairList[k];
		if (!p.active) continue;
		const Record&   r = pairRecords[k];
		const Variables v = variables(k);
		id1.append(p.id1);
		id2.append(p.id2);
		overlap.append(v.overlap);
		normal.append(r.normal);
		contactPoint.append(r.contactPoint);
		normalForce.append(normalForceOf(k, v));
		shearForce.append(v.shearForce);
		contactRadius.append(v.contactRadius);
		branch.append(v.branch);
		yielded.append(v.yielded);
		maxOverlap.append(v.maxOverlap);
		kn.append(v.kn);
		ks.append(v.ks);
		elastic.append(v.elasticEnergy);
		bulk.append(r.bulkForce);
	}
	py::dict d;
	d["id1"]           = id1;
	d["id2"]           = id2;
	d["overlap"]       = overlap;
	d["normal"]        = normal;
	d["contactPoint"]  = contactPoint;
	d["normalForce"]   = normalForce;
	d["shearForce"]    = shearForce;
	d["contactRadius"] = contactRadius;
	d["branch"]        = branch;
	d["yielded"]       = yielded;
	d["maxOverlap"]    = maxOverlap;
	d["kn"]            = kn;
	d["ks"]            = ks;
	d["elasticEnergy"] = elastic;
	d["bulkForce"]     = bulk;
	return d;
}

} // namespace yade
