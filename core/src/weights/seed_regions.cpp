// Seed regions: r_i, seed potential labels and island removal (Eqn. 3.1); see seed_regions.h.
#include "weights/seed_regions.h"

#include <algorithm>
#include <limits>
#include <span>
#include <string>

#include "tensepose/core/geodesic.h"

namespace tp {
namespace {

// A vertex farther than kSeedReach * max(1, alpha_i) times its nearest joint's distance from p_i
// is not a seed of joint i (seed_regions.h says why).
constexpr double kSeedReach = 1.5;

Eigen::Vector3d vertex(const Mesh& mesh, std::int32_t v) { return mesh.positions.row(v); }

std::vector<std::int32_t> face_vertices(const Mesh& mesh, std::int32_t f) {
  if (f < 0) return {};
  return {mesh.faces(f, 0), mesh.faces(f, 1), mesh.faces(f, 2)};
}

}  // namespace

Result<std::vector<double>> seed_radii(const Mesh& mesh, const MeshTopology& topology,
                                       const std::vector<WeightJoint>& joints) {
  GeodesicSearch search(topology);
  std::vector<double> radii(joints.size(), 0.0);
  for (std::size_t i = 0; i < joints.size(); ++i) {
    const WeightJoint& joint = joints[i];
    std::vector<std::int32_t> first = face_vertices(mesh, joint.seed_faces[0]);
    std::vector<std::int32_t> second = face_vertices(mesh, joint.seed_faces[1]);
    std::vector<std::int32_t> measured = first;
    measured.insert(measured.end(), second.begin(), second.end());
    if (!second.empty() && joint.seed_faces[0] != joint.seed_faces[1]) {
      std::int32_t reached = -1;
      search.run(first, std::numeric_limits<double>::infinity(), [&](std::int32_t v, double) {
        if (std::find(second.begin(), second.end(), v) == second.end()) return true;
        reached = v;
        return false;
      });
      if (reached >= 0) {
        const std::vector<std::int32_t> path = search.path_to(reached);
        measured.insert(measured.end(), path.begin(), path.end());
      }
    }
    double r = 0.0;
    for (std::int32_t v : measured) r = std::max(r, (vertex(mesh, v) - joint.position).norm());
    if (!(r > 0.0)) {
      return invalid_argument("joint " + std::to_string(i) +
                              ": seed faces are degenerate (seed radius r_i is 0)");
    }
    radii[i] = r;
  }
  return radii;
}

SeedLabels label_seed_potential(const Mesh& mesh, const MeshTopology& topology,
                                const std::vector<WeightJoint>& joints,
                                const std::vector<double>& radii) {
  const std::int32_t n = static_cast<std::int32_t>(mesh.num_vertices());
  SeedLabels labels{std::vector<std::int32_t>(n, -1), std::vector<double>(n, 0.0)};
  std::vector<double> distance(joints.size());
  for (std::int32_t v = 0; v < n; ++v) {
    if (topology.component[v] < 0) continue;
    const Eigen::Vector3d q = vertex(mesh, v);
    double nearest = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < joints.size(); ++i) {
      distance[i] = (q - joints[i].position).norm();
      nearest = std::min(nearest, distance[i]);
    }
    for (std::size_t i = 0; i < joints.size(); ++i) {
      if (distance[i] > kSeedReach * std::max(1.0, joints[i].alpha) * nearest) continue;
      const double e = 1.0 - distance[i] / (joints[i].alpha * radii[i]);
      if (e > labels.potential[v]) {
        labels.potential[v] = e;
        labels.joint[v] = static_cast<std::int32_t>(i);
      }
    }
  }
  return labels;
}

std::int64_t remove_islands(const Mesh& mesh, const MeshTopology& topology,
                            const std::vector<WeightJoint>& joints, SeedLabels& labels) {
  const std::int32_t n = static_cast<std::int32_t>(mesh.num_vertices());
  // Edge-connected pieces of equal label, found by one flood per piece.
  std::vector<std::int32_t> piece(n, -1);
  std::vector<std::int32_t> piece_joint;
  std::vector<double> piece_x;
  std::vector<std::int32_t> stack;
  for (std::int32_t s = 0; s < n; ++s) {
    if (labels.joint[s] < 0 || piece[s] >= 0) continue;
    const std::int32_t id = static_cast<std::int32_t>(piece_joint.size());
    const std::int32_t joint = labels.joint[s];
    double x = 0.0;
    piece[s] = id;
    stack.assign(1, s);
    while (!stack.empty()) {
      const std::int32_t v = stack.back();
      stack.pop_back();
      x += topology.vertex_area[v] * labels.potential[v];
      for (std::int32_t k = topology.offsets[v]; k < topology.offsets[v + 1]; ++k) {
        const std::int32_t u = topology.neighbors[k];
        if (piece[u] < 0 && labels.joint[u] == joint) {
          piece[u] = id;
          stack.push_back(u);
        }
      }
    }
    piece_joint.push_back(joint);
    piece_x.push_back(x);
  }
  std::vector<std::int32_t> kept(joints.size(), -1);
  for (std::size_t p = 0; p < piece_joint.size(); ++p) {
    std::int32_t& best = kept[piece_joint[p]];
    if (best < 0 || piece_x[p] > piece_x[best]) best = static_cast<std::int32_t>(p);
  }
  std::int64_t removed = 0;
  for (std::int32_t v = 0; v < n; ++v) {
    if (labels.joint[v] >= 0 && kept[labels.joint[v]] != piece[v]) {
      labels.joint[v] = -1;
      labels.potential[v] = 0.0;
      ++removed;
    }
  }
  // A joint left without seed vertices claims the vertex of its seed faces nearest to it, taken
  // from another seed region when that region keeps at least one other vertex.
  std::vector<std::int64_t> count(joints.size(), 0);
  for (std::int32_t j : labels.joint) {
    if (j >= 0) ++count[static_cast<std::size_t>(j)];
  }
  for (std::size_t i = 0; i < joints.size(); ++i) {
    if (count[i] > 0) continue;
    std::int32_t nearest = -1;
    double nearest_d = std::numeric_limits<double>::infinity();
    for (std::int32_t f : joints[i].seed_faces) {
      for (std::int32_t v : face_vertices(mesh, f)) {
        const std::int32_t owner = labels.joint[v];
        if (topology.component[v] < 0 || (owner >= 0 && count[owner] < 2)) continue;
        const double d = (vertex(mesh, v) - joints[i].position).norm();
        if (d < nearest_d) {
          nearest = v;
          nearest_d = d;
        }
      }
    }
    if (nearest < 0) continue;
    if (labels.joint[nearest] >= 0) --count[labels.joint[nearest]];
    labels.joint[nearest] = static_cast<std::int32_t>(i);
    labels.potential[nearest] = 0.0;
    ++count[i];
  }
  return removed;
}

}  // namespace tp
