// Per-vertex smoothing radius: per-joint Gamma_k and its 1-Lipschitz field; see
// smoothing_radius.h.
#include "weights/smoothing_radius.h"

#include <algorithm>
#include <limits>
#include <queue>
#include <span>

#include "tensepose/core/geodesic.h"

namespace tp {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Edge-graph distance from the vertex of `joint`'s region nearest the joint position to the
// nearest vertex of another region; infinity when no other region is reachable.
double region_depth(const Mesh& mesh, const std::vector<std::int32_t>& region, std::int32_t joint,
                    const Eigen::Vector3d& position, GeodesicSearch& search) {
  std::int32_t nearest = -1;
  double best = kInf;
  for (std::int32_t v = 0; v < static_cast<std::int32_t>(region.size()); ++v) {
    if (region[v] != joint) continue;
    const double d = (Eigen::Vector3d(mesh.positions.row(v)) - position).squaredNorm();
    if (d < best) {
      best = d;
      nearest = v;
    }
  }
  if (nearest < 0) return kInf;
  double depth = kInf;
  search.run(std::span(&nearest, 1), kInf, [&](std::int32_t u, double t) {
    if (region[u] == joint) return true;
    depth = t;
    return false;
  });
  return depth;
}

}  // namespace

std::vector<double> smoothing_radii(const Mesh& mesh, const MeshTopology& topology,
                                    const std::vector<WeightJoint>& joints,
                                    const std::vector<std::int32_t>& region, double segment_length,
                                    const WeightOptions& options) {
  const auto n = static_cast<std::int32_t>(region.size());
  std::vector<double> joint_radius(joints.size(), options.gamma * segment_length);
  if (options.per_joint_radius) {
    GeodesicSearch search(topology);
    for (std::size_t k = 0; k < joints.size(); ++k) {
      const WeightJoint& j = joints[k];
      if (j.smoothing_length > 0.0) {
        joint_radius[k] = options.gamma * std::min(j.smoothing_length, segment_length);
      }
      if (j.limb_end) {
        joint_radius[k] =
            std::min(joint_radius[k],
                     region_depth(mesh, region, static_cast<std::int32_t>(k), j.position, search));
      }
    }
  }
  std::vector<double> radius(n, kInf);
  using Entry = std::pair<double, std::int32_t>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> queue;
  for (std::int32_t v = 0; v < n; ++v) {
    if (region[v] < 0) continue;
    radius[v] = joint_radius[static_cast<std::size_t>(region[v])];
    queue.emplace(radius[v], v);
  }
  while (!queue.empty()) {
    const auto [r, v] = queue.top();
    queue.pop();
    if (r > radius[v]) continue;
    for (std::int32_t k = topology.offsets[v]; k < topology.offsets[v + 1]; ++k) {
      const std::int32_t u = topology.neighbors[k];
      const double ru = r + topology.edge_length[k];
      if (ru < radius[u]) {
        radius[u] = ru;
        queue.emplace(ru, u);
      }
    }
  }
  for (std::int32_t v = 0; v < n; ++v) {
    if (region[v] < 0) radius[v] = 0.0;
  }
  return radius;
}

}  // namespace tp
