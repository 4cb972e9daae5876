// Region growth by the growth potential (Eqn. 3.2); see region_growth.h.
#include "weights/region_growth.h"

#include <algorithm>
#include <limits>

#include "weights/parallel_chunks.h"

namespace tp {
namespace {

struct Front {
  double key;  // t_i / g_i
  std::int32_t v;
  std::int32_t joint;
  bool operator<(const Front& o) const { return key > o.key; }  // min-heap
};

}  // namespace

bool grow_regions(const Mesh& mesh, const MeshTopology& topology,
                  const std::vector<WeightJoint>& joints, double segment_length,
                  const std::vector<std::int32_t>& seed_region, std::vector<std::int32_t>& region,
                  const std::atomic<bool>* cancel) {
  const std::int32_t n = static_cast<std::int32_t>(mesh.num_vertices());
  std::vector<double> inverse_power(joints.size());
  for (std::size_t i = 0; i < joints.size(); ++i) {
    inverse_power[i] = 1.0 / (joints[i].beta * segment_length);
  }
  region.assign(n, -1);
  std::vector<double> key(n, std::numeric_limits<double>::infinity());
  std::vector<Front> heap;
  // Seed vertices keep their seed region and start at their distance from the joint.
  for (std::int32_t v = 0; v < n; ++v) {
    const std::int32_t s = seed_region[v];
    if (s < 0) continue;
    region[v] = s;
    key[v] = (Eigen::Vector3d(mesh.positions.row(v)) - joints[static_cast<std::size_t>(s)].position)
                 .norm() *
             inverse_power[static_cast<std::size_t>(s)];
    heap.push_back({key[v], v, s});
  }
  std::make_heap(heap.begin(), heap.end());
  std::int64_t settled = 0;
  while (!heap.empty()) {
    std::pop_heap(heap.begin(), heap.end());
    const Front f = heap.back();
    heap.pop_back();
    if (f.key > key[f.v]) continue;  // reached again later with a smaller key
    region[f.v] = f.joint;
    if ((++settled & 0xffff) == 0 && is_cancelled(cancel)) return false;
    for (std::int32_t k = topology.offsets[f.v]; k < topology.offsets[f.v + 1]; ++k) {
      const std::int32_t u = topology.neighbors[k];
      const double nk = f.key + topology.edge_length[k] * inverse_power[f.joint];
      if (seed_region[u] >= 0 || nk >= key[u]) continue;
      key[u] = nk;
      heap.push_back({nk, u, f.joint});
      std::push_heap(heap.begin(), heap.end());
    }
  }
  // Components without any seed region: nearest joint by Euclidean distance.
  for (std::int32_t v = 0; v < n; ++v) {
    if (region[v] >= 0 || topology.component[v] < 0) continue;
    const Eigen::Vector3d q = mesh.positions.row(v);
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < joints.size(); ++i) {
      const double d = (q - joints[i].position).squaredNorm();
      if (d < best) {
        best = d;
        region[v] = static_cast<std::int32_t>(i);
      }
    }
  }
  return true;
}

}  // namespace tp
