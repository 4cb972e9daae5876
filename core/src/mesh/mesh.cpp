// Mesh helpers: the bounding box of the part of the mesh that the algorithms see.
#include "tensepose/core/mesh.h"

#include <vector>

namespace tp {

BoundingBox bounding_box(const Mesh& mesh) {
  BoundingBox box;
  const Eigen::Index n = mesh.num_vertices();
  if (n == 0) return box;
  std::vector<char> used(static_cast<std::size_t>(n), mesh.num_faces() == 0 ? 1 : 0);
  for (Eigen::Index f = 0; f < mesh.num_faces(); ++f) {
    for (int k = 0; k < 3; ++k) used[static_cast<std::size_t>(mesh.faces(f, k))] = 1;
  }
  bool first = true;
  for (Eigen::Index v = 0; v < n; ++v) {
    if (!used[static_cast<std::size_t>(v)]) continue;
    const Eigen::Vector3d p = mesh.positions.row(v).transpose();
    if (first) {
      box.min = p;
      box.max = p;
      first = false;
    } else {
      box.min = box.min.cwiseMin(p);
      box.max = box.max.cwiseMax(p);
    }
  }
  return box;
}

}  // namespace tp
