/*************************************************************************
*  yade_ext — SphereContactLoop: the particles' contacts with tools      *
*  (facets, boxes, axis-aligned walls), issue 22: "scenes made only of   *
*  spheres, facets, walls and boxes"                                     *
*************************************************************************/
#include "SphereContactLoop.hpp"
#include "ElastoPlasticAdhesive.hpp"
#include "NeighbourGrid.hpp"
#include "ToolContactGeometry.hpp"
#include <core/InteractionLoop.hpp>
#include <core/Omega.hpp>
#include <core/Scene.hpp>
#include <pkg/common/Collider.hpp>
#include <pkg/common/Sphere.hpp>
#include <pkg/dem/Ig2_Box_Sphere_ScGeom.hpp>
#include <pkg/dem/Ig2_Facet_Sphere_ScGeom.hpp>
#include <algorithm>
#include <sstream>

namespace yade {

/* A tool is a facet, box or axis-aligned wall of ElastoPlasticAdhesiveMat whose contacts are all with
   particles: no other sphere (a clump member, a hammer's curved face...) shares a bit of its groupMask,
   and the InteractionLoop has the Ig2 functor of its shape at its defaults. Such a tool leaves the
   collider (Body.bounded false, no Bound) while this engine holds it: the collider's potential pairs
   of a tall facet or a punch's Box with every particle near it were most of the generic path's cost
   in the 3D die (docs/performance.rst). Its contacts are pairs of the pair list after the particle
   pairs, (tool, particle) in YADE's order (the Ig2 functors make the tool body 1), stepped with the
   Ig2's geometry (cpp/ToolContactGeometry.hpp) and the same law step as the particle pairs. */

namespace {

	//! The points that bound a tool's extent in its own frame (a facet's vertices, a box's corners; a wall has none).
	std::vector<Vector3r> toolPoints(const Shape& shape)
	{
		if (const auto* f = dynamic_cast<const Facet*>(&shape)) return f->vertices;
		std::vector<Vector3r> out;
		if (const auto* b = dynamic_cast<const Box*>(&shape))
			for (int i = 0; i < 8; ++i)
				out.emplace_back((i & 1) ? b->extents[0] : -b->extents[0], (i & 2) ? b->extents[1] : -b->extents[1], (i & 4) ? b->extents[2] : -b->extents[2]);
		return out;
	}

	//! A held tool leaves the collider: no Bound, so no potential pairs. True if it was in it.
	bool takeOutOfCollider(Body& b)
	{
		if (!b.isBounded()) return false;
		b.setBounded(false);
		b.bound.reset();
		return true;
	}

	const InteractionLoop* interactionLoopOf(const Scene& scene)
	{
		for (const auto& e : scene.engines)
			if (const auto* l = dynamic_cast<const InteractionLoop*>(e.get())) return l;
		return nullptr;
	}

} // namespace

void SphereContactLoop::setUpTools(int mask)
{
	tools.clear();
	toolsGenericBecause.clear();
	// the held tools of a loaded scene are out of the collider already
	std::unordered_set<Body::id_t> held(heldTools.begin(), heldTools.end());
	heldTools.clear();
	bool giveBack = !takeTools || toolsReleased;
	// the Ig2 functors of the generic path, at their defaults
	bool facets = false, boxes = false, walls = false;
	if (const InteractionLoop* loop = interactionLoopOf(*scene)) {
		for (const auto& f : loop->geomDispatcher->functors) {
			const std::string name = f->getClassName();
			if (name == "Ig2_Facet_Sphere_ScGeom") {
				const auto* g = static_cast<const Ig2_Facet_Sphere_ScGeom*>(f.get());
				facets        = g->shrinkFactor == 0 && !g->hertzian;
			} else if (name == "Ig2_Box_Sphere_ScGeom") {
				const auto* g      = static_cast<const Ig2_Box_Sphere_ScGeom*>(f.get());
				boxes              = !g->hertzian;
				boxDetectionFactor = g->interactionDetectionFactor;
			} else if (name == "Ig2_Wall_Sphere_ScGeom")
				walls = !static_cast<const Ig2_Wall_Sphere_ScGeom*>(f.get())->hertzian;
		}
	}
	// the groupMask bits of every other body a tool could touch: spheres (and any other shape) that are not particles
	int others = 0;
	for (const auto& b : *scene->bodies) {
		if (!b || b->isClump() || (b->id < (Body::id_t)localOf.size() && localOf[b->id] >= 0)) continue;
		const Shape* s = b->shape.get();
		if (dynamic_cast<const Facet*>(s) || dynamic_cast<const Box*>(s) || dynamic_cast<const Wall*>(s) || (s && s->getClassName() == "FlatAnnulus"))
			continue;
		others |= b->groupMask;
	}
	bool changed = false;
	for (const auto& b : *scene->bodies) {
		if (!b || !b->shape || b->isClump() || b->isClumpMember() || !(b->groupMask & mask)) continue;
		if (b->id < (Body::id_t)localOf.size() && localOf[b->id] >= 0) continue; // a particle
		Tool t;
		if (dynamic_cast<const Facet*>(b->shape.get()) && facets) {
			t.kind            = Tool::FacetTool;
			t.refRadiusFactor = 2; // Ig2_Facet_Sphere_ScGeom's radius1
		} else if (dynamic_cast<const Box*>(b->shape.get()) && boxes) t.kind = Tool::BoxTool;
		else if (dynamic_cast<const Wall*>(b->shape.get()) && walls) t.kind = Tool::WallTool;
		else continue;
		if (!dynamic_cast<const ElastoPlasticAdhesiveMat*>(b->material.get())) continue;
		const bool ours = held.count(b->id) > 0;
		if (!b->isBounded() && !ours) continue; // a body the user keeps out of the collider: no contacts
		if (b->groupMask & others) {
			std::ostringstream o;
			o << "tool " << b->id << " (" << b->shape->getClassName() << ") shares a bit of its groupMask " << b->groupMask
			  << " with a body that is not a particle";
			if (toolsGenericBecause.empty()) toolsGenericBecause = o.str();
			if (ours) { // held before: back to the collider
				b->setBounded(true);
				changed = true;
			}
			continue;
		}
		if (giveBack) {
			if (ours) {
				b->setBounded(true);
				changed = true;
			}
			continue;
		}
		t.shape  = b->shape.get();
		t.points = toolPoints(*t.shape);
		t.se3    = t.se3AtBuild = b->state->se3;
		localOf[b->id]         = int(localIds.size());
		localIds.push_back(b->id);
		localBodies.push_back(b.get());
		localRefs.push_back(b);
		tools.push_back(t);
		heldTools.push_back(b->id);
		changed = takeOutOfCollider(*b) || changed;
	}
	for (Body::id_t id : held)
		if (id < (Body::id_t)localOf.size() && localOf[id] < 0 && Body::byId(id, scene))
			LOG_WARN("SphereContactLoop: tool " << id << " is no longer held (" << toolsGenericBecause
			                                     << "): its contacts continue on the generic path from their next contact");
	if (changed && collider) collider->invalidatePersistentData(); // a full sort at the collider's next step
	toolCount = int(tools.size());
}

// After O.save (preSave put the held tools back in the collider for the file): out of it again. The
// collider has run since, so it may have listed potential pairs of a tool with particles: they leave the
// container (the contacts themselves are this engine's pairs).
void SphereContactLoop::holdToolsAgain()
{
	toolsBoundForSave = false;
	bool changed      = false;
	for (size_t t = 0; t < tools.size(); ++t) {
		const shared_ptr<Body>& b = (*scene->bodies)[localIds[nParticles + t]];
		if (b) changed = takeOutOfCollider(*b) || changed;
	}
	if (!changed) return;
	if (collider) collider->invalidatePersistentData(); // a full sort at the collider's next step
	removeParticlePairs();
}

void SphereContactLoop::releaseTools()
{
	// their contacts (and the particles') into the container, for the engines that come next; a loaded scene
	// not stepped yet has them there already (O.save put them in)
	if (ready) mirrorAll();
	const shared_ptr<Scene>& current = Omega::instance().getScene();
	for (Body::id_t id : heldTools)
		if (const auto& b = Body::byId(id, current)) b->setBounded(true);
	if (!heldTools.empty())
		for (const auto& e : current->engines)
			if (auto* c = dynamic_cast<Collider*>(e.get())) c->invalidatePersistentData(); // a full sort at its next step
	heldTools.clear();
	toolsReleased = true;
}

bool SphereContactLoop::gatherTools()
{
	const auto& bodies = *scene->bodies;
	for (size_t t = 0; t < tools.size(); ++t) {
		const size_t            i = nParticles + t;
		const shared_ptr<Body>& b = bodies[localIds[i]];
		if (!b || b.get() != localBodies[i] || b->shape.get() != tools[t].shape) return false;
		const State& s = *b->state;
		tools[t].se3   = s.se3;
		tools[t].vel   = s.vel;
		tools[t].angVel = s.angVel;
	}
	return true;
}

// A tool's point moved more than skin/2 since the build (a particle that moved less is still listed
// if it can touch the tool): a wall by its offset along its axis, the others by their vertices or corners.
bool SphereContactLoop::toolsMoved() const
{
	const Real limit2 = 0.25 * skinUsed * skinUsed;
	for (const auto& t : tools) {
		if (t.kind == Tool::WallTool) {
			const int ax = static_cast<const Wall*>(t.shape)->axis;
			if (std::pow(t.se3.position[ax] - t.se3AtBuild.position[ax], 2) > limit2) return true;
			continue;
		}
		for (const auto& v : t.points)
			if (((t.se3.position + t.se3.orientation * v) - (t.se3AtBuild.position + t.se3AtBuild.orientation * v)).squaredNorm() > limit2) return true;
	}
	return false;
}

// Every (tool, particle) whose surfaces are closer than skin, by the tool's own geometry: tools in
// local order, particles ascending.
void SphereContactLoop::buildToolPairs(std::vector<Pair>& out) const
{
	if (tools.empty() || nParticles == 0) return;
	Real rmax = 0;
	for (Real r : radius)
		rmax = std::max(rmax, r);
	nbr::CellGrid<Vector3r, Real> grid;
	grid.build(pos, 2 * rmax + skinUsed);
	const Real reach = rmax + skinUsed;
	for (size_t t = 0; t < tools.size(); ++t) {
		const Tool& tool = tools[t];
		Vector3r    a, b; // the box of the particles' centres that can be within reach
		if (tool.kind == Tool::WallTool) { // an infinite plane: the slab within reach of it
			const int ax = static_cast<const Wall*>(tool.shape)->axis;
			for (int d = 0; d < 3; ++d) {
				a[d] = grid.lo[d];
				b[d] = grid.lo[d] + grid.dims[d] * grid.cell;
			}
			a[ax] = tool.se3.position[ax] - reach;
			b[ax] = tool.se3.position[ax] + reach;
		} else {
			a = b = tool.se3.position;
			for (const auto& v : tool.points) {
				const Vector3r x = tool.se3.position + tool.se3.orientation * v;
				a                = a.cwiseMin(x);
				b                = b.cwiseMax(x);
			}
			a -= Vector3r::Constant(reach);
			b += Vector3r::Constant(reach);
		}
		long c0[3], c1[3];
		for (int d = 0; d < 3; ++d) {
			c0[d] = grid.cellOf(a[d], d);
			c1[d] = grid.cellOf(b[d], d);
		}
		std::vector<int> near;
		grid.forEachIn(c0, c1, [&](int i) { near.push_back(i); });
		std::sort(near.begin(), near.end());
		const int toolLocal = int(nParticles + t);
		for (int i : near)
			if (toolContact(tool, i, true).depth > -skinUsed) out.push_back({ localIds[toolLocal], localIds[i], toolLocal, i, false, false, true, false, 0 });
	}
}

tool::Contact SphereContactLoop::toolContact(const Tool& tool, int i, bool real) const
{
	switch (tool.kind) {
		case Tool::FacetTool: return tool::facetSphere(*static_cast<const Facet*>(tool.shape), tool.se3, pos[i], radius[i], real);
		case Tool::BoxTool: return tool::boxSphere(*static_cast<const Box*>(tool.shape), tool.se3, pos[i], radius[i], boxDetectionFactor, real);
		case Tool::WallTool: break;
	}
	return tool::wallSphere(*static_cast<const Wall*>(tool.shape), tool.se3.position, pos[i], radius[i], real);
}

// The Ig2 functor's geometry of a tool's contact, then the same law step as a particle pair's.
void SphereContactLoop::stepToolPair(size_t k, ThreadSums& s)
{
	const Pair& p    = pairList[k];
	const Tool& tool = tools[size_t(p.a) - nParticles];
	const int   b    = p.b;
	const tool::Contact g = toolContact(tool, b, p.active);
	if (!g.touches) return; // not in contact (an existing contact always has its geometry)
	lawStep(k, !p.active, g.depth, g.normal, g.contactPoint, PairMotion { &tool.se3.position, &tool.vel, &tool.angVel, &pos[b], &vel[b], &angVel[b] }, s);
}

} // namespace yade
