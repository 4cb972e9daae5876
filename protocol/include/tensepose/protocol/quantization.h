// The per-session quantization grid of frames and of the served mesh (README section 7).
//
// Fixed for the life of a session so that frames of an unchanged pose decode bit-identically:
// the rest bounding box grown by its diagonal on every side, as one cube (Draco's explicit
// quantization takes an origin and a single range).
#pragma once

#include <nlohmann/json.hpp>

#include "tensepose/protocol/types.h"

namespace tp::protocol {

inline constexpr int kDefaultQuantizationBits = 14;
inline constexpr int kMinQuantizationBits = 10;
inline constexpr int kMaxQuantizationBits = 20;

struct QuantizationGrid {
  Vec3 origin{};
  double range = 1.0;  // side of the cube, > 0
  int bits = kDefaultQuantizationBits;

  // The grid for a rest box: origin = min - d, range = largest side + 2 d (d = diagonal).
  // A degenerate box (a point) gets range 1.
  static QuantizationGrid around(const Box& rest_box, int bits = kDefaultQuantizationBits);

  double step() const;       // range / (2^bits - 1)
  double max_error() const;  // step / 2: the decode error bound inside the grid
  // The nearest point of the grid's cube (coordinates beyond it are clamped before encoding).
  double clamp(int axis, double value) const;
};

// {"bits","origin","range","step","max_error"}
nlohmann::json to_json(const QuantizationGrid& grid);

}  // namespace tp::protocol
