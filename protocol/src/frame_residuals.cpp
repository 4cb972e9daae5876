// Frame-order layout and residual loop of codec 4 frames (frame_residuals.h).
#include "frame_residuals.h"

#include <draco/core/bit_utils.h>

#include <algorithm>
#include <cstring>

namespace tp::protocol::detail {
namespace {

using FloatLanes = float __attribute__((vector_size(16)));

// What the loop reads, in frame order.
struct Layout {
  std::size_t points;
  const std::uint32_t* order;
  const float* rest;             // 4 per point
  const std::uint32_t* offsets;  // null: no skin
  const SkinEntry* entries;
  const MotionLanes* motions;
};

// predict_displacement and the displacement of section 6 for every point, the axes in lanes.
__attribute__((target_clones("avx2", "default"))) void residual_symbols(
    const Layout& l, const double* xyz, double step, const double* lo, const double* hi,
    std::uint32_t* out) {
  constexpr double kOne = static_cast<double>(kSkinWeightOne);
  for (std::size_t k = 0; k < l.points; ++k) {
    FloatLanes rest_float;
    std::memcpy(&rest_float, l.rest + 4 * k, sizeof rest_float);
    const Lanes rest = __builtin_convertvector(rest_float, Lanes);
    std::int64_t predict[3] = {0, 0, 0};
    if (l.offsets && l.offsets[k] != l.offsets[k + 1]) {
      Lanes sum = {0.0, 0.0, 0.0, 0.0};
      for (std::uint32_t e = l.offsets[k]; e < l.offsets[k + 1]; ++e) {
        const MotionLanes& m = l.motions[l.entries[e].joint];
        const Lanes d = rest - m.origin;  // dx, dy, dz
        const Lanes moved =
            m.position + ((m.column[0] * d[0] + m.column[1] * d[1]) + m.column[2] * d[2]);
        sum = sum + static_cast<double>(l.entries[e].weight) * moved;
      }
      const Lanes t = (sum / kOne - rest) / step;
      for (int a = 0; a < 3; ++a) predict[a] = round_steps(t[a]);
    }
    const double* p = xyz + 3 * std::size_t{l.order[k]};
    const Lanes clamped = {std::clamp(p[0], lo[0], hi[0]), std::clamp(p[1], lo[1], hi[1]),
                           std::clamp(p[2], lo[2], hi[2]), 0.0};
    const Lanes q = (clamped - rest) / step + 0.5;
    for (int a = 0; a < 3; ++a) {
      const std::int64_t d = floor_steps(q[a]);
      out[3 * k + std::size_t(a)] =
          draco::ConvertSignedIntToSymbol(static_cast<std::int32_t>(d - predict[a]));
    }
  }
}

}  // namespace

FrameResiduals::FrameResiduals(const FrameBasis& basis)
    : order_(basis.order), rest_(4 * basis.order.size(), 0.0f) {
  for (std::size_t k = 0; k < order_.size(); ++k) {
    for (std::size_t a = 0; a < 3; ++a) {
      rest_[4 * k + a] = basis.rest[3 * std::size_t{order_[k]} + a];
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
                             const std::array<double, 3>& hi, std::span<std::uint32_t> out) {
  motions_.resize(skin_ ? motions.size() : 0);
  for (std::size_t j = 0; j < motions_.size(); ++j) {
    const JointMotion& m = motions[j];
    for (std::size_t i = 0; i < 3; ++i) {
      motions_[j].column[i] = Lanes{m.r[i], m.r[3 + i], m.r[6 + i], 0.0};
    }
    motions_[j].position = Lanes{m.position[0], m.position[1], m.position[2], 0.0};
    motions_[j].origin = Lanes{m.origin[0], m.origin[1], m.origin[2], 0.0};
  }
  const Layout layout{order_.size(),   order_.data(),
                      rest_.data(),    skin_ ? offsets_.data() : nullptr,
                      entries_.data(), motions_.data()};
  residual_symbols(layout, xyz.data(), step, lo.data(), hi.data(), out.data());
}

}  // namespace tp::protocol::detail
