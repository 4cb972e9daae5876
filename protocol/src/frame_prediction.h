// The rotation-aware predictor of codec 3 frames (README section 6.1), shared by the encoder and
// the decoder so both compute the same integers.
//
// A displacement field of a posed mesh is, joint by joint, nearly a rigid motion x -> p + R x: the
// displacement of vertex k differs from the one of its predecessor in the frame order by
// (R - I) e_k, e_k the rest edge between them. A plain difference (codec 2) predicts only the
// translation, so on a coarse mesh bent far (fox edges are ~400 grid steps) every value costs
// 8-10 bits. Here each vertex is predicted as d_(k-1) + round((R_l - I) e_k), R_l the rotation of
// the joint the walk is in, and the payload holds only what is left. Which joint: the decoder
// knows every decoded displacement, so the label is chosen backwards, from the last edge: it is
// kept while it explained that edge within kLabelTolerance steps (L1), otherwise the candidate (no
// rotation, then the frame's joints in order) that explains it best is taken. No side data: the
// frame's joint records carry the rotations, the rest mesh the edges.
//
// Determinism: everything past the rotation matrices is integer arithmetic (int64 here, exact
// doubles in JavaScript: |values| < 2^53). The matrices are rounded from the frame's float64
// quaternions in the order the README gives, with plain IEEE operations (the library is compiled
// with -ffp-contract=off, so no fused multiply-add changes a rounding).
#pragma once

#include <array>
#include <cstdint>
#include <cstdlib>
#include <span>
#include <vector>

#include "tensepose/protocol/frame_codec.h"

namespace tp::protocol::detail {

inline constexpr int kRotationShift = 14;  // matrices in units of 2^-14
inline constexpr std::int64_t kRotationOne = 1 << kRotationShift;
inline constexpr std::int64_t kLabelTolerance = 4;  // steps of quantization noise per edge

using Edge = std::array<std::int32_t, 3>;
using Steps = std::array<std::int64_t, 3>;
// R - I in units of 2^-14, row-major.
using RotationStep = std::array<std::int64_t, 9>;

// e_k = round((rest[order[k]] - rest[order[k - 1]]) / step) per axis, e_0 = 0: 3 * V values.
std::vector<std::int32_t> rest_edges(const FrameBasis& basis, double step);

// Candidate 0 is no rotation; candidate 1 + j the rotation of frame joint j.
std::vector<RotationStep> rotation_candidates(std::span<const FrameJoint> joints);

inline Steps rotated_edge(const RotationStep& a, const std::int32_t* e) {
  Steps out{};
  for (std::size_t r = 0; r < 3; ++r) {
    const std::int64_t sum = a[3 * r] * e[0] + a[3 * r + 1] * e[1] + a[3 * r + 2] * e[2];
    out[r] = (sum + kRotationOne / 2) >> kRotationShift;  // floor: C++20 shifts are arithmetic
  }
  return out;
}

// Walks the frame order with the label rule above; one per frame.
class RotationPredictor {
 public:
  RotationPredictor(std::span<const RotationStep> candidates, std::span<const std::int32_t> edges)
      : candidates_(candidates), edges_(edges) {}

  // The prediction of point k's displacement, given d_(k-1) (zero for k = 0).
  Steps predict(std::size_t k, const Steps& previous) const {
    Steps out = rotated_edge(candidates_[label_], &edges_[3 * k]);
    for (std::size_t a = 0; a < 3; ++a) out[a] += previous[a];
    return out;
  }

  // After point k is known: residual = d_k - predict(k, d_(k-1)), step = d_k - d_(k-1).
  void advance(std::size_t k, const Steps& residual, const Steps& step) {
    std::int64_t error = 0;
    for (std::size_t a = 0; a < 3; ++a) error += std::abs(residual[a]);
    if (error <= kLabelTolerance) return;
    std::size_t best = label_;
    std::int64_t best_error = error;
    for (std::size_t l = 0; l < candidates_.size(); ++l) {
      if (l == label_) continue;
      const Steps predicted = rotated_edge(candidates_[l], &edges_[3 * k]);
      std::int64_t e = 0;
      for (std::size_t a = 0; a < 3; ++a) e += std::abs(step[a] - predicted[a]);
      if (e < best_error) {
        best_error = e;
        best = l;
      }
    }
    label_ = best;
  }

 private:
  std::span<const RotationStep> candidates_;
  std::span<const std::int32_t> edges_;
  std::size_t label_ = 0;
};

}  // namespace tp::protocol::detail
