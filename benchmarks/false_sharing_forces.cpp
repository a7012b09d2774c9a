// The pattern of YADE 2025.2.0's ForceContainer::addForce/addTorque (core/ForceContainerParallel.cpp)
// and the fix of tools/yade-patches/0001-forcecontainer-no-shared-writes-per-add.patch, in isolation:
// each call wrote the shared `synced` flag and its thread's slot of `_maxId` (adjacent for all
// threads), so with 2 threads those cache lines bounced between the cores at every force added.
//
//   g++ -O2 -fopenmp benchmarks/false_sharing_forces.cpp -o /tmp/false_sharing && /tmp/false_sharing
//
// Prints µs per "step" (16 000 interactions x 4 adds on 3000 bodies, as in the 3D die) with 1 and 2
// threads, for the original pattern and for read-before-write. Not a test: numbers only.
#include <algorithm>
#include <cstdio>
#include <omp.h>
#include <vector>

struct Vec { double x, y, z; };

struct Forces {
	std::vector<std::vector<Vec>> data; // per-thread buffers, as YADE's _forceData
	std::vector<int>              maxId;
	bool                          synced = true;
	Forces(int threads, int bodies)
	{
		for (int t = 0; t < threads; ++t) {
			data.emplace_back(bodies, Vec { 0, 0, 0 });
			maxId.push_back(0);
		}
	}
	void addOriginal(int id, const Vec& f)
	{
		const int t = omp_get_thread_num();
		maxId[t]    = std::max(maxId[t], id); // a store on every call
		synced      = false;                  // a store on every call
		Vec& d      = data[t][id];
		d.x += f.x; d.y += f.y; d.z += f.z;
	}
	void addPatched(int id, const Vec& f)
	{
		const int t = omp_get_thread_num();
		if (id > maxId[t]) maxId[t] = id;
		if (synced) synced = false;
		Vec& d = data[t][id];
		d.x += f.x; d.y += f.y; d.z += f.z;
	}
};

int main()
{
	const int        bodies = 3000, interactions = 16000, steps = 2000;
	std::vector<int> a(interactions), b(interactions);
	for (int i = 0; i < interactions; ++i) {
		a[i] = (i * 7) % bodies;
		b[i] = (i * 13 + 5) % bodies;
	}
	for (int patched = 0; patched < 2; ++patched)
		for (int threads = 1; threads <= 2; ++threads) {
			Forces forces(2, bodies);
			omp_set_num_threads(threads);
			const double t0 = omp_get_wtime();
			for (int s = 0; s < steps; ++s) {
#pragma omp parallel for schedule(guided)
				for (int i = 0; i < interactions; ++i) {
					const Vec f { 1e-3 * i, 2.0, 3.0 };
					for (int k = 0; k < 2; ++k) { // force and torque on both bodies
						if (patched) { forces.addPatched(a[i], f); forces.addPatched(b[i], f); }
						else { forces.addOriginal(a[i], f); forces.addOriginal(b[i], f); }
					}
				}
			}
			std::printf("%-28s %d thread(s): %8.1f µs per step\n", patched ? "read before write (patched)" : "YADE 2025.2.0 pattern", threads,
			            (omp_get_wtime() - t0) / steps * 1e6);
		}
}
