// Frame-order layout and residual loop of codec 4 frames (frame_residuals.h).
#include "frame_residuals.h"

#include <draco/core/bit_utils.h>

#include <algorithm>

namespace tp::protocol::detail {

FrameResiduals::FrameResiduals(const FrameBasis& basis)
    : order_(basis.order), rest_(basis.rest.size()) {
  for (std::size_t k = 0; k < order_.size(); ++k) {
    for (std::size_t a = 0; a < 3; ++a) {
      rest_[3 * k + a] = basis.rest[3 * std::size_t{order_[k]} + a];
    }
  }
}

void FrameResiduals::use_skin(const SkinBasis* skin) {
  if (skin == skin_ && (!skin || skin->version == skin_version_)) return;
  skin_ = skin;
  skin_version_ = skin ? skin->version : 0;
  offsets_.clear();
  entries_.clear();
  if (!skin) return;
  offsets_.reserve(order_.size() + 1);
  entries_.reserve(skin->joint.size());
  offsets_.push_back(0);
  for (const std::uint32_t v : order_) {
    for (std::uint32_t e = skin->offsets[v]; e < skin->offsets[v + 1]; ++e) {
      entries_.push_back({skin->joint[e], skin->weight[e]});
    }
    offsets_.push_back(static_cast<std::uint32_t>(entries_.size()));
  }
}

void FrameResiduals::symbols(std::span<const double> xyz, std::span<const JointMotion> motions,
                             double step, const std::array<double, 3>& lo,
                             const std::array<double, 3>& hi, std::span<std::uint32_t> out) const {
  const bool predicted = skin_ != nullptr;
  for (std::size_t k = 0; k < order_.size(); ++k) {
    const double rest[3] = {static_cast<double>(rest_[3 * k]),
                            static_cast<double>(rest_[3 * k + 1]),
                            static_cast<double>(rest_[3 * k + 2])};
    std::int64_t predict[3] = {0, 0, 0};
    if (predicted && offsets_[k] != offsets_[k + 1]) {
      // predict_displacement's operations in its order, on operands read in frame order.
      const double x = rest[0], y = rest[1], z = rest[2];
      double s0 = 0.0, s1 = 0.0, s2 = 0.0;
      for (std::uint32_t e = offsets_[k]; e < offsets_[k + 1]; ++e) {
        const JointMotion& m = motions[entries_[e].joint];
        const double w = static_cast<double>(entries_[e].weight);
        const double dx = x - m.origin[0], dy = y - m.origin[1], dz = z - m.origin[2];
        s0 = s0 + w * (m.position[0] + ((m.r[0] * dx + m.r[1] * dy) + m.r[2] * dz));
        s1 = s1 + w * (m.position[1] + ((m.r[3] * dx + m.r[4] * dy) + m.r[5] * dz));
        s2 = s2 + w * (m.position[2] + ((m.r[6] * dx + m.r[7] * dy) + m.r[8] * dz));
      }
      constexpr double kOne = static_cast<double>(kSkinWeightOne);
      predict[0] = round_steps((s0 / kOne - x) / step);
      predict[1] = round_steps((s1 / kOne - y) / step);
      predict[2] = round_steps((s2 / kOne - z) / step);
    }
    const double* p = &xyz[3 * std::size_t{order_[k]}];
    for (std::size_t a = 0; a < 3; ++a) {
      const std::int64_t d = floor_steps((std::clamp(p[a], lo[a], hi[a]) - rest[a]) / step + 0.5);
      out[3 * k + a] = draco::ConvertSignedIntToSymbol(static_cast<std::int32_t>(d - predict[a]));
    }
  }
}

}  // namespace tp::protocol::detail
