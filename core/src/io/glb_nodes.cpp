// local_matrix: a glTF node's transform, see glb_nodes.h.
#include "io/glb_nodes.h"

#include <Eigen/Geometry>
#include <optional>
#include <vector>

namespace tp::detail {

Result<Eigen::Matrix4d> local_matrix(const JsonValue& node, const std::string& what) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  const auto matrix = numbers_member(node, "matrix", 16, what);
  const auto t = numbers_member(node, "translation", 3, what);
  const auto r = numbers_member(node, "rotation", 4, what);
  const auto s = numbers_member(node, "scale", 3, what);
  for (const auto* result : {&matrix, &t, &r, &s}) {
    if (!*result) return result->error();
  }
  if (*matrix) {
    for (int i = 0; i < 16; ++i) m(i % 4, i / 4) = (**matrix)[static_cast<std::size_t>(i)];
    return m;
  }
  if (*r) {
    const std::vector<double>& q = **r;
    m.topLeftCorner<3, 3>() = Eigen::Quaterniond(q[3], q[0], q[1], q[2]).normalized().matrix();
  }
  if (*s) {
    const std::vector<double>& k = **s;
    m.topLeftCorner<3, 3>() *= Eigen::Vector3d(k[0], k[1], k[2]).asDiagonal();
  }
  if (*t) m.topRightCorner<3, 1>() = Eigen::Vector3d((**t)[0], (**t)[1], (**t)[2]);
  return m;
}

}  // namespace tp::detail
