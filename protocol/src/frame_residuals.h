// The payload values of a codec 4 frame (README section 6, 6.1) for all its points at once: per
// point k (vertex order[k]) and axis, the displacement round((p - rest) / step) of the clamped
// position minus the prediction of skin_prediction.h, as Draco's unsigned symbols
// (draco::ConvertSignedIntToSymbol).
//
// Why a layout of its own: the skin basis is in vertex order and the payload in frame order, so a
// loop over the payload read rest positions and skin rows at random. Here the rest positions
// and the skin rows are copied once into frame order (rows once per skin), and the loop reads
// them sequentially. The three axes of a point are computed side by side in the lanes of one
// float64 vector, each lane doing the IEEE operations of predict_displacement (the decoder's and
// the README's) on the same operands in the same order, so the integers, and the bytes, are the
// same. With AVX2 (chosen at run time) the rounding to integers and Draco's symbols are computed
// in lanes too, exactly (frame_residuals.cpp, floor_lanes).
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "skin_prediction.h"
#include "tensepose/protocol/frame_codec.h"
#include "tensepose/protocol/skin_basis.h"

namespace tp::protocol::detail {

// Four float64 lanes (GCC and Clang vector extensions): lanes 0-2 the axes x, y, z, lane 3 0.
using Lanes = double __attribute__((vector_size(32)));

// One joint's motion by lanes: column i of R down the axes (R[a][i] in lane a), p' and c.
struct MotionLanes {
  Lanes column[3];
  Lanes position;
  Lanes origin;
};

struct SkinEntry {
  std::uint16_t joint;
  std::uint16_t weight;
};

class FrameResiduals {
 public:
  explicit FrameResiduals(const FrameBasis& basis);

  // Lays out the skin's rows in frame order unless it is the skin already laid out (same object
  // and version); null: no prediction. The skin's vertex count is the basis' (the caller checks).
  void use_skin(const SkinBasis* skin);

  // xyz: 3 * V coordinates in vertex order; motions: one per joint of the skin in use; lo, hi:
  // the grid's cube per axis. Writes 3 * V symbols.
  void symbols(std::span<const double> xyz, std::span<const JointMotion> motions, double step,
               const std::array<double, 3>& lo, const std::array<double, 3>& hi,
               std::span<std::uint32_t> out);

 private:
  std::vector<std::uint32_t> order_;
  std::vector<float> rest_;  // 4 per point (x, y, z, 0), in frame order
  const SkinBasis* skin_ = nullptr;
  std::uint32_t skin_version_ = 0;
  std::vector<std::uint32_t> offsets_;  // rows of entries_ per point, in frame order (with a skin)
  std::vector<SkinEntry> entries_;
  std::vector<MotionLanes> motions_;  // this frame's, one per joint
};

}  // namespace tp::protocol::detail
