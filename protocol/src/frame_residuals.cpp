// Frame-order layout and residual loop of codec 4 frames (frame_residuals.h).
#include "frame_residuals.h"

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <string_view>

namespace tp::protocol::detail {
namespace {

using FloatLanes = float __attribute__((vector_size(16)));
using IntLanes = std::int32_t __attribute__((vector_size(16)));
using SymbolLanes = std::uint32_t __attribute__((vector_size(16)));

// floor(x) per lane as int32 where |x| < 2^31, 0 elsewhere and where x is NaN. x + 1.5 2^52 lies
// in [2^52, 2^53) there, where the spacing of doubles is 1, so adding and subtracting that
// constant rounds x to the nearest integer exactly; one less where that went up: floor_steps'
// integers without leaving the vector. (Where floor_steps(NaN) gives INT64_MIN, the low 32 bits
// the residual keeps are 0 too.)
[[gnu::always_inline]] inline IntLanes floor_lanes(const Lanes& x) {
  constexpr double kRound = 6755399441055744.0;  // 1.5 * 2^52
  constexpr double kInt32 = 2147483648.0;
  Lanes r = (x + kRound) - kRound;
  r = r > x ? r - 1.0 : r;
  const Lanes zero = {0.0, 0.0, 0.0, 0.0};
  return __builtin_convertvector(x < kInt32 && x > -kInt32 ? r : zero, IntLanes);
}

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
// Rounded in lanes (floor_lanes) where the processor has AVX2; without it (SSE2 has no blend of
// lanes, so the lane selections become scalar code) a lane at a time with round_steps and
// floor_steps, which is faster there. The integers are the same either way.
template <bool kRoundInLanes>
[[gnu::always_inline]] inline void residual_symbols(const Layout& l, const double* xyz, double step,
                                                    const double* lo, const double* hi,
                                                    std::uint32_t* out) {
  constexpr double kOne = static_cast<double>(kSkinWeightOne);
  constexpr double kLimit = 1073741824.0;  // round_steps' bound, 2^30
  const Lanes zero = {0.0, 0.0, 0.0, 0.0};
  for (std::size_t k = 0; k < l.points; ++k) {
    FloatLanes rest_float;
    std::memcpy(&rest_float, l.rest + 4 * k, sizeof rest_float);
    const Lanes rest = __builtin_convertvector(rest_float, Lanes);
    Lanes t = zero;  // the prediction in steps, before rounding; 0 rounds to 0
    if (l.offsets && l.offsets[k] != l.offsets[k + 1]) {
      Lanes sum = zero;
      for (std::uint32_t e = l.offsets[k]; e < l.offsets[k + 1]; ++e) {
        const MotionLanes& m = l.motions[l.entries[e].joint];
        const Lanes d = rest - m.origin;  // dx, dy, dz
        const Lanes moved =
            m.position + ((m.column[0] * d[0] + m.column[1] * d[1]) + m.column[2] * d[2]);
        sum = sum + static_cast<double>(l.entries[e].weight) * moved;
      }
      t = (sum / kOne - rest) / step;
    }
    const double* p = xyz + 3 * std::size_t{l.order[k]};
    const Lanes clamped = {std::clamp(p[0], lo[0], hi[0]), std::clamp(p[1], lo[1], hi[1]),
                           std::clamp(p[2], lo[2], hi[2]), 0.0};
    // |(p - rest) / step| <= 2^20 + 1 on the grid's cube.
    const Lanes q = (clamped - rest) / step + 0.5;
    IntLanes residual = {0, 0, 0, 0};
    if constexpr (kRoundInLanes) {
      // round_steps: floor(t + 0.5), 0 where t is NaN or |t| >= 2^30. The residual of int64
      // values cut to int32 is their difference in int32 (both within +-2^30), taken unsigned.
      const IntLanes predict = floor_lanes(t < kLimit && t > -kLimit ? t + 0.5 : zero);
      residual = (IntLanes)((SymbolLanes)floor_lanes(q) - (SymbolLanes)predict);
    } else {
      for (int a = 0; a < 3; ++a) {
        residual[a] = static_cast<std::int32_t>(floor_steps(q[a]) - round_steps(t[a]));
      }
    }
    // draco::ConvertSignedIntToSymbol per lane: 2 r for r >= 0, 2 (-r - 1) + 1 = ~(2 r) below.
    const SymbolLanes symbol = ((SymbolLanes)residual << 1) ^ (SymbolLanes)(residual >> 31);
    std::memcpy(out + 3 * k, &symbol, 3 * sizeof(std::uint32_t));
  }
}

__attribute__((target("avx2"))) void residual_symbols_avx2(const Layout& l, const double* xyz,
                                                           double step, const double* lo,
                                                           const double* hi, std::uint32_t* out) {
  residual_symbols<true>(l, xyz, step, lo, hi, out);
}

void residual_symbols_sse2(const Layout& l, const double* xyz, double step, const double* lo,
                           const double* hi, std::uint32_t* out) {
  residual_symbols<false>(l, xyz, step, lo, hi, out);
}

// AVX2 when the CPU has it, unless TENSEPOSE_FRAME_SIMD=sse2 asks for the portable path (a
// machine without AVX2 runs it; its byte-for-byte tests force it here, tests/server).
bool use_avx2() {
  const char* forced = std::getenv("TENSEPOSE_FRAME_SIMD");
  if (forced != nullptr && std::string_view(forced) == "sse2") return false;
  return __builtin_cpu_supports("avx2");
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
  static const bool avx2 = use_avx2();
  (avx2 ? residual_symbols_avx2 : residual_symbols_sse2)(layout, xyz.data(), step, lo.data(),
                                                         hi.data(), out.data());
}

}  // namespace tp::protocol::detail
