// Rest edges and rotation candidates of the codec 3 predictor (frame_prediction.h).
#include "frame_prediction.h"

#include <algorithm>
#include <cmath>

namespace tp::protocol::detail {

std::vector<std::int32_t> rest_edges(const FrameBasis& basis, double step) {
  std::vector<std::int32_t> edges(3 * basis.order.size(), 0);
  for (std::size_t k = 1; k < basis.order.size(); ++k) {
    const std::size_t v = basis.order[k], u = basis.order[k - 1];
    for (std::size_t a = 0; a < 3; ++a) {
      const double e = (static_cast<double>(basis.rest[3 * v + a]) -
                        static_cast<double>(basis.rest[3 * u + a])) /
                       step;
      edges[3 * k + a] = static_cast<std::int32_t>(std::floor(e + 0.5));
    }
  }
  return edges;
}

namespace {

// round(x * 2^14), x a rotation matrix entry clamped to [-1, 1], NaN taken as 0 (no-ops for a
// unit quaternion; a corrupt frame's rotation, whose products may overflow to inf - inf, must
// not overflow the integers).
std::int64_t fixed(double x) {
  const double bounded = std::isnan(x) ? 0.0 : std::clamp(x, -1.0, 1.0);
  return static_cast<std::int64_t>(std::floor(bounded * static_cast<double>(kRotationOne) + 0.5));
}

}  // namespace

std::vector<RotationStep> rotation_candidates(std::span<const FrameJoint> joints) {
  std::vector<RotationStep> out(1 + joints.size(), RotationStep{});
  for (std::size_t j = 0; j < joints.size(); ++j) {
    const auto [x, y, z, w] = joints[j].rotation;
    // The rotation matrix of the unit quaternion, each entry evaluated exactly as written (the
    // README's order; a decoder in another language repeats it).
    const std::array<double, 9> r = {
        1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - z * w),       2.0 * (x * z + y * w),
        2.0 * (x * y + z * w),       1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - x * w),
        2.0 * (x * z - y * w),       2.0 * (y * z + x * w),       1.0 - 2.0 * (x * x + y * y)};
    RotationStep& a = out[1 + j];
    for (std::size_t i = 0; i < 9; ++i) a[i] = fixed(r[i]) - (i % 4 == 0 ? kRotationOne : 0);
  }
  return out;
}

}  // namespace tp::protocol::detail
