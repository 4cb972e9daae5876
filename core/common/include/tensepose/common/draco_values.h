// Checked reads of decoded Draco attributes, for Draco data from users (DRC uploads in core,
// meshes and frames in protocol).
//
// Values are read straight from the attribute's buffer, never through
// GeometryAttribute::ConvertValue: that loads the attribute's `normalized` bool, which Draco
// 1.5's decoder copies from a byte of the data unchecked, and a value other than 0 or 1 is
// undefined behaviour (UBSan: "load of value 252, which is not a valid value for type 'const
// bool'", tests/fuzz/regressions/mesh_drc). Float positions do not depend on that flag; integer
// positions would (normalized or not changes their value) and are refused. Draco's quantized
// positions are not integer positions: its decoder restores them to float32. For every point the
// point-to-value mapping, the value index and the byte range are checked.
#pragma once

#include <draco/attributes/point_attribute.h>
#include <draco/point_cloud/point_cloud.h>

#include <cstdint>
#include <optional>
#include <vector>

namespace tp::common {

enum class PositionsRead {
  kOk,
  kMissing,     // no POSITION attribute with 3 components
  kNotFloat,    // integer positions (see above)
  kOutOfRange,  // a point maps outside the attribute's values or buffer
};

// The POSITION attribute's float32 or float64 values as doubles, 3 per point in point order.
PositionsRead read_positions(const draco::PointCloud& cloud, std::vector<double>& xyz);

// The attribute's int32 values in point order (`components` per point), or nullopt unless it is
// int32 with exactly `components` components and every point maps inside its buffer.
std::optional<std::vector<std::int32_t>> read_int32_values(const draco::PointCloud& cloud,
                                                           const draco::PointAttribute& attribute,
                                                           int components);

}  // namespace tp::common
