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
		R lo[3], hi[3], rmax = 0;
		for (int d = 0; d < 3; ++d)
			lo[d] = hi[d] = pos[0][d];
		for (int i = 0; i < n; ++i) {
			for (int d = 0; d < 3; ++d) {
				lo[d] = std::min(lo[d], R(pos[i][d]));
				hi[d] = std::max(hi[d], R(pos[i][d]));
			}
			rmax = std::max(rmax, radius[i]);
		}
		R    cell = 2 * rmax + skin;
		long dims[3];
		for (;;) { // at most a few cells per sphere (a sparse scene: larger cells)
			long total = 1;
			for (int d = 0; d < 3; ++d) {
				dims[d] = long((hi[d] - lo[d]) / cell) + 1;
				total *= dims[d];
			}
			if (total <= 8L * n + 64) break;
			cell *= R(1.5);
		}
		auto cellOf = [&](int i, int d) { return std::min(dims[d] - 1, long((pos[i][d] - lo[d]) / cell)); };
		const long        nCells = dims[0] * dims[1] * dims[2];
		std::vector<long> start(nCells + 1, 0), of(n);
		for (int i = 0; i < n; ++i) {
			of[i] = (cellOf(i, 2) * dims[1] + cellOf(i, 1)) * dims[0] + cellOf(i, 0);
			++start[of[i] + 1];
		}
		for (long c = 0; c < nCells; ++c)
			start[c + 1] += start[c];
		std::vector<int>  members(n);
		std::vector<long> fill(start.begin(), start.end() - 1);
		for (int i = 0; i < n; ++i)
			members[fill[of[i]]++] = i;
		struct Keyed {
			uint64_t key;
			int      a, b;
		};
		std::vector<Keyed> keyed;
		keyed.reserve(size_t(n) * 8);
		for (int i = 0; i < n; ++i) {
			const long cx = cellOf(i, 0), cy = cellOf(i, 1), cz = cellOf(i, 2);
			for (long z = std::max(0L, cz - 1); z <= std::min(dims[2] - 1, cz + 1); ++z)
				for (long y = std::max(0L, cy - 1); y <= std::min(dims[1] - 1, cy + 1); ++y)
					for (long x = std::max(0L, cx - 1); x <= std::min(dims[0] - 1, cx + 1); ++x) {
						const long c = (z * dims[1] + y) * dims[0] + x;
						for (long m = start[c]; m < start[c + 1]; ++m) {
							const int j = members[m];
							if (j <= i) continue;
							R d2 = 0, mid[3];
							for (int d = 0; d < 3; ++d) {
								const R dd = pos[j][d] - pos[i][d];
								d2 += dd * dd;
								mid[d] = R(0.5) * (pos[i][d] + pos[j][d]);
							}
							const R reach = radius[i] + radius[j] + skin;
							if (d2 >= reach * reach) continue;
							uint64_t q[3];
							for (int d = 0; d < 3; ++d)
								q[d] = uint64_t(std::max(R(0), (mid[d] - lo[d]) / orderCell));
							keyed.push_back({ mortonKey(q[0], q[1], q[2]), i, j });
						}
					}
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
