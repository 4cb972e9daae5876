// The fixed per-session quantization grid (README section 7).
#include "tensepose/protocol/quantization.h"

#include <algorithm>
#include <cmath>

namespace tp::protocol {

QuantizationGrid QuantizationGrid::around(const Box& box, int bits) {
  double d2 = 0.0, side = 0.0;
  for (int a = 0; a < 3; ++a) {
    double e = box.max[a] - box.min[a];
    d2 += e * e;
    side = std::max(side, e);
  }
  double d = std::sqrt(d2);
  QuantizationGrid grid;
  grid.bits = std::clamp(bits, kMinQuantizationBits, kMaxQuantizationBits);
  if (!(d > 0.0)) {
    grid.range = 1.0;
    for (int a = 0; a < 3; ++a) grid.origin[a] = box.min[a] - 0.5;
    return grid;
  }
  grid.range = side + 2.0 * d;
  for (int a = 0; a < 3; ++a) grid.origin[a] = box.min[a] - d;
  return grid;
}

double QuantizationGrid::step() const { return range / static_cast<double>((1 << bits) - 1); }

double QuantizationGrid::max_error() const { return 0.5 * step(); }

double QuantizationGrid::clamp(int axis, double value) const {
  return std::clamp(value, origin[axis], origin[axis] + range);
}

nlohmann::json to_json(const QuantizationGrid& grid) {
  return {{"bits", grid.bits},
          {"origin", grid.origin},
          {"range", grid.range},
          {"step", grid.step()},
          {"max_error", grid.max_error()}};
}

}  // namespace tp::protocol
