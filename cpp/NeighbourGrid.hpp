/*************************************************************************
*  yade_ext — a sphere-metric neighbour list on a cell grid and the      *
*  Morton order of its pairs. Pure functions: no YADE types (V is any    *
*  3-vector with operator[]), exposed to Python for tests.               *
*************************************************************************/
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

namespace yade {
namespace nbr {

	//! The bits of x (21 of them) spread to every third bit: the Morton (Z-order) interleave.
	inline uint64_t spreadBits(uint64_t x)
	{
		x &= 0x1fffff;
		x = (x | x << 32) & 0x1f00000000ffffULL;
		x = (x | x << 16) & 0x1f0000ff0000ffULL;
		x = (x | x << 8) & 0x100f00f00f00f00fULL;
		x = (x | x << 4) & 0x10c30c30c30c30c3ULL;
		x = (x | x << 2) & 0x1249249249249249ULL;
		return x;
	}
	inline uint64_t mortonKey(uint64_t ix, uint64_t iy, uint64_t iz) { return spreadBits(ix) | spreadBits(iy) << 1 | spreadBits(iz) << 2; }

	//! Points on a grid of cells (CSR: the members of cell c are members[start[c] .. start[c + 1])), the cell
	//! at least ``cellSize`` and grown until there are at most a few cells per point (a sparse scene).
	//! Positions outside the points' box fall into its border cells.
	template <class V, class R> struct CellGrid {
		R                 lo[3] { 0, 0, 0 };
		R                 cell = 1;
		long              dims[3] { 1, 1, 1 };
		std::vector<long> start;
		std::vector<int>  members;

		void build(const std::vector<V>& pos, R cellSize)
		{
			const long n = long(pos.size());
			R          hi[3];
			for (int d = 0; d < 3; ++d)
				lo[d] = hi[d] = n ? R(pos[0][d]) : R(0);
			for (const auto& x : pos)
				for (int d = 0; d < 3; ++d) {
					lo[d] = std::min(lo[d], R(x[d]));
					hi[d] = std::max(hi[d], R(x[d]));
				}
			cell = cellSize;
			for (;;) {
				long total = 1;
				for (int d = 0; d < 3; ++d) {
					dims[d] = long((hi[d] - lo[d]) / cell) + 1;
					total *= dims[d];
				}
				if (total <= 8L * n + 64) break;
				cell *= R(1.5);
			}
			start.assign(size_t(dims[0] * dims[1] * dims[2] + 1), 0);
			std::vector<long> of(static_cast<size_t>(n));
			for (long i = 0; i < n; ++i) {
				of[size_t(i)] = index(cellOf(pos[i][0], 0), cellOf(pos[i][1], 1), cellOf(pos[i][2], 2));
				++start[size_t(of[size_t(i)] + 1)];
			}
			for (size_t c = 0; c + 1 < start.size(); ++c)
				start[c + 1] += start[c];
			members.resize(size_t(n));
			std::vector<long> fill(start.begin(), start.end() - 1);
			for (long i = 0; i < n; ++i)
				members[size_t(fill[size_t(of[size_t(i)])]++)] = int(i);
		}
		long cellOf(R x, int d) const { return std::max(0L, std::min(dims[d] - 1, long(std::floor((x - lo[d]) / cell)))); }
		long index(long x, long y, long z) const { return (z * dims[1] + y) * dims[0] + x; }
		//! f(member) for the members of the cells from (x0, y0, z0) to (x1, y1, z1), cell by cell
		template <class F> void forEachIn(const long c0[3], const long c1[3], F&& f) const
		{
			for (long z = c0[2]; z <= c1[2]; ++z)
				for (long y = c0[1]; y <= c1[1]; ++y)
					for (long x = c0[0]; x <= c1[0]; ++x) {
						const long c = index(x, y, z);
						for (long m = start[size_t(c)]; m < start[size_t(c + 1)]; ++m)
							f(members[size_t(m)]);
					}
		}
	};

	//! Every pair (a < b) of spheres whose centres are closer than r_a + r_b + skin, found on a grid of
	//! cells of edge 2 r_max + skin (a pair is then in the same or adjacent cells), sorted along the
	//! Morton curve of the pairs' midpoints on a grid of edge ``orderCell`` (ties: a, then b). The
	//! order depends only on the positions and the indices: reproducible.
	template <class V, class R>
	std::vector<std::pair<int, int>> pairsWithin(const std::vector<V>& pos, const std::vector<R>& radius, R skin, R orderCell)
	{
		std::vector<std::pair<int, int>> out;
		const int                        n = int(pos.size());
		if (n < 2) return out;
		R rmax = 0;
		for (int i = 0; i < n; ++i)
			rmax = std::max(rmax, radius[i]);
		CellGrid<V, R> grid;
		grid.build(pos, 2 * rmax + skin);
		const R* lo = grid.lo;
		struct Keyed {
			uint64_t key;
			int      a, b;
		};
		std::vector<Keyed> keyed;
		keyed.reserve(size_t(n) * 8);
		for (int i = 0; i < n; ++i) {
			long c0[3], c1[3];
			for (int d = 0; d < 3; ++d) {
				const long c = grid.cellOf(pos[i][d], d);
				c0[d]        = std::max(0L, c - 1);
				c1[d]        = std::min(grid.dims[d] - 1, c + 1);
			}
			grid.forEachIn(c0, c1, [&](int j) {
				if (j <= i) return;
				R d2 = 0, mid[3];
				for (int d = 0; d < 3; ++d) {
					const R dd = pos[j][d] - pos[i][d];
					d2 += dd * dd;
					mid[d] = R(0.5) * (pos[i][d] + pos[j][d]);
				}
				const R reach = radius[i] + radius[j] + skin;
				if (d2 >= reach * reach) return;
				uint64_t q[3];
				for (int d = 0; d < 3; ++d)
					q[d] = uint64_t(std::max(R(0), (mid[d] - lo[d]) / orderCell));
				keyed.push_back({ mortonKey(q[0], q[1], q[2]), i, j });
			});
		}
		std::sort(keyed.begin(), keyed.end(), [](const Keyed& u, const Keyed& w) {
			if (u.key != w.key) return u.key < w.key;
			if (u.a != w.a) return u.a < w.a;
			return u.b < w.b;
		});
		out.reserve(keyed.size());
		for (const auto& k : keyed)
			out.emplace_back(k.a, k.b);
		return out;
	}

} // namespace nbr
} // namespace yade
