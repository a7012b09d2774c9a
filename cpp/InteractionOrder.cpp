#include "InteractionOrder.hpp"
#include "NeighbourGrid.hpp"
#include <core/InteractionContainer.hpp>
#include <core/Omega.hpp>
#include <core/Scene.hpp>
#include <pkg/common/Sphere.hpp>
#include <algorithm>
#include <cstdint>
#include <limits>
#ifdef YADE_OPENMP
#include <omp.h>
#endif

namespace yade {

YADE_PLUGIN((InteractionOrder));
CREATE_LOGGER(InteractionOrder);

using nbr::spreadBits; // the Morton interleave, shared with SphereContactLoop (NeighbourGrid.hpp)

void InteractionOrder::action()
{
	if (iterPeriod <= 0) return;
	if (lastSortIter >= 0 && scene->iter - lastSortIter < iterPeriod) return;
#ifdef YADE_OPENMP
	const int threads = omp_get_max_threads(); // after ThreadBudget: the threads this step's loops use
#else
	const int threads = 1;
#endif
	if (onlyWithThreads && threads < 2) return;
	if (static_cast<long>(scene->bodies->size()) < minBodies) return;
	sortNow();
}

void InteractionOrder::sortNow()
{
	if (!scene) scene = Omega::instance().getScene().get();
	auto& bodies = *scene->bodies;
	// the grid: the spheres' bounding box in cells of cellSize (default the smallest sphere diameter)
	Vector3r lo   = Vector3r::Constant(std::numeric_limits<Real>::infinity());
	Real     rMin = std::numeric_limits<Real>::infinity();
	for (const auto& b : bodies) {
		if (!b || !b->shape) continue;
		const auto* s = dynamic_cast<const Sphere*>(b->shape.get());
		if (!s) continue;
		lo   = lo.cwiseMin(b->state->pos);
		rMin = std::min(rMin, s->radius);
	}
	if (!(rMin < std::numeric_limits<Real>::infinity())) return; // no spheres: nothing to order by
	const Real cell = cellSize > 0 ? cellSize : 2 * rMin;
	// each body's key: the Morton code of its cell; bodies that are not spheres (walls, facets,
	// punches) get the largest key, so that a sphere-facet pair sorts by its sphere
	std::vector<uint64_t> key(bodies.size(), std::numeric_limits<uint64_t>::max());
	for (const auto& b : bodies) {
		if (!b || !b->shape || !dynamic_cast<const Sphere*>(b->shape.get())) continue;
		uint64_t c[3];
		for (int i = 0; i < 3; ++i)
			c[i] = static_cast<uint64_t>(std::min(Real(0x1fffff), std::max(Real(0), (b->state->pos[i] - lo[i]) / cell)));
		key[b->id] = spreadBits(c[0]) | spreadBits(c[1]) << 1 | spreadBits(c[2]) << 2;
	}
	InteractionContainer& container = *scene->interactions;
	const size_t          n         = container.size();
	struct Item {
		uint64_t                lowKey, highKey;
		shared_ptr<Interaction> I;
	};
	std::vector<Item> items;
	items.reserve(n);
	for (size_t i = 0; i < n; ++i) {
		const auto&    I = container[i];
		const uint64_t a = key[I->getId1()], b = key[I->getId2()];
		items.push_back(Item { std::min(a, b), std::max(a, b), I });
	}
	std::sort(items.begin(), items.end(), [](const Item& x, const Item& y) {
		if (x.lowKey != y.lowKey) return x.lowKey < y.lowKey;
		if (x.highKey != y.highKey) return x.highKey < y.highKey;
		// pairs in the same cells by their ids: the same order on every run
		if (x.I->getId1() != y.I->getId1()) return x.I->getId1() < y.I->getId1();
		return x.I->getId2() < y.I->getId2();
	});
	// the container's slots and each interaction's back-index (linIx) move together
	for (size_t i = 0; i < n; ++i) {
		container[i]        = items[i].I;
		container[i]->linIx = static_cast<int>(i);
	}
	lastSortIter = scene->iter;
	++sorts;
}

} // namespace yade
