// The prediction of codec 4 frames (README section 6.1): the linear blend of Eqn. 3.8 evaluated
// from the skin basis (skin_basis.h) and the frame's own joint records, shared by the encoder
// and the decoder so both round to the same integers.
//
// A vertex v with influences (j_i, W_i) (W_i integers summing to kSkinWeightOne) moves to
// sum_i W_i (p'_j + R_j (rest_v - c_j)) / kSkinWeightOne, p'_j and R_j the joint record's
// position and rotation (F'_j F_j^-1 of rig.h: the record's rotation is relative to rest, its
// position the deformed frame origin), c_j the rest origin of the skin basis. Its displacement
// from rest in grid steps, rounded, is the prediction; the payload holds what is left (the
// weights cut to the 8 largest and quantised, the server's float rounding, the grid's rounding of
// rest).
//
// Determinism: every value is a float64 computed by one IEEE operation at a time in the order
// written here and in the README (the library is compiled with -ffp-contract=off, so no fused
// multiply-add changes a rounding); JavaScript repeats the same operations on doubles and gets
// the same bits, and floor(x + 0.5) rounds on both sides.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include "tensepose/protocol/frame_codec.h"
#include "tensepose/protocol/skin_basis.h"

namespace tp::protocol::detail {

using Steps = std::array<std::int64_t, 3>;

// One joint's motion in a frame: R row-major from the record's quaternion, p' and c.
struct JointMotion {
  std::array<double, 9> r{};
  Vec3 position{};
  Vec3 origin{};
};

// One per joint record into `out` (resized; its storage is reused from frame to frame),
// joints.size() == skin.origins.size() (the caller checks).
void joint_motions(std::span<const FrameJoint> joints, const SkinBasis& skin,
                   std::vector<JointMotion>& out);

// floor(x) as an integer, |x| < 2^62 (callers bound x). Equal to std::floor's for every such x
// (truncation toward zero, then one less when that went up), without the library call std::floor
// is on x86-64 without SSE 4.1.
inline std::int64_t floor_steps(double x) {
  const auto truncated = static_cast<std::int64_t>(x);
  return static_cast<double>(truncated) > x ? truncated - 1 : truncated;
}

// Grid steps x rounded as floor(x + 0.5); 0 when x is NaN or beyond +-2^30 (a corrupt frame's
// joints: the integers stay bounded, the decoded positions are then wrong but finite; and a
// displacement on a grid of at most 20 bits minus a prediction fits the payload's int32).
inline std::int64_t round_steps(double x) {
  if (!(std::fabs(x) < 1073741824.0)) return 0;
  return floor_steps(x + 0.5);
}

// The predicted displacement of vertex v in grid steps (0 for a vertex without influences).
inline Steps predict_displacement(const SkinBasis& skin, std::span<const JointMotion> motions,
                                  const float* rest, std::size_t v, double step) {
  const double x = static_cast<double>(rest[0]), y = static_cast<double>(rest[1]),
               z = static_cast<double>(rest[2]);
  std::array<double, 3> sum{0.0, 0.0, 0.0};
  const std::uint32_t begin = skin.offsets[v], end = skin.offsets[v + 1];
  if (begin == end) return Steps{};
  for (std::uint32_t e = begin; e < end; ++e) {
    const JointMotion& m = motions[skin.joint[e]];
    const double w = static_cast<double>(skin.weight[e]);
    const double dx = x - m.origin[0], dy = y - m.origin[1], dz = z - m.origin[2];
    for (std::size_t a = 0; a < 3; ++a) {
      const double moved =
          m.position[a] + ((m.r[3 * a] * dx + m.r[3 * a + 1] * dy) + m.r[3 * a + 2] * dz);
      sum[a] = sum[a] + w * moved;
    }
  }
  const std::array<double, 3> r{x, y, z};
  Steps out{};
  for (std::size_t a = 0; a < 3; ++a) {
    const double blended = sum[a] / static_cast<double>(kSkinWeightOne);
    out[a] = round_steps((blended - r[a]) / step);
  }
  return out;
}

}  // namespace tp::protocol::detail
