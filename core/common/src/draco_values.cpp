// Checked reads of decoded Draco attributes; see draco_values.h.
#include "tensepose/common/draco_values.h"

#include <cstring>

namespace tp::common {
namespace {

// The `width` bytes of point p's value, or nullptr when the mapping, the value index or the
// byte range is outside the attribute.
const std::uint8_t* point_value(const draco::PointAttribute& attribute, draco::PointIndex p,
                                std::uint64_t width) {
  const draco::DataBuffer* buffer = attribute.buffer();
  if (buffer == nullptr || attribute.byte_offset() < 0 ||
      attribute.byte_stride() < static_cast<std::int64_t>(width)) {
    return nullptr;
  }
  if (!attribute.is_mapping_identity() && p.value() >= attribute.indices_map_size()) {
    return nullptr;
  }
  const draco::AttributeValueIndex value = attribute.mapped_index(p);
  if (value.value() >= attribute.size()) return nullptr;
  const auto at = static_cast<std::uint64_t>(attribute.byte_offset()) +
                  static_cast<std::uint64_t>(attribute.byte_stride()) * value.value();
  if (at + width > buffer->data_size()) return nullptr;
  return buffer->data() + at;
}

template <typename T>
bool read_xyz(const draco::PointCloud& cloud, const draco::PointAttribute& attribute,
              std::vector<double>& xyz) {
  xyz.resize(3 * static_cast<std::size_t>(cloud.num_points()));
  for (draco::PointIndex p(0); p < cloud.num_points(); ++p) {
    const std::uint8_t* bytes = point_value(attribute, p, 3 * sizeof(T));
    if (bytes == nullptr) return false;
    T value[3];
    std::memcpy(value, bytes, sizeof(value));
    for (std::size_t a = 0; a < 3; ++a) xyz[3 * p.value() + a] = static_cast<double>(value[a]);
  }
  return true;
}

}  // namespace

PositionsRead read_positions(const draco::PointCloud& cloud, std::vector<double>& xyz) {
  const draco::PointAttribute* position =
      cloud.GetNamedAttribute(draco::GeometryAttribute::POSITION);
  if (position == nullptr || position->num_components() != 3) return PositionsRead::kMissing;
  const draco::DataType type = position->data_type();
  if (type != draco::DT_FLOAT32 && type != draco::DT_FLOAT64) return PositionsRead::kNotFloat;
  const bool read = type == draco::DT_FLOAT32 ? read_xyz<float>(cloud, *position, xyz)
                                              : read_xyz<double>(cloud, *position, xyz);
  return read ? PositionsRead::kOk : PositionsRead::kOutOfRange;
}

std::optional<std::vector<std::int32_t>> read_int32_values(const draco::PointCloud& cloud,
                                                           const draco::PointAttribute& attribute,
                                                           int components) {
  if (attribute.data_type() != draco::DT_INT32 || attribute.num_components() != components) {
    return std::nullopt;
  }
  const auto width = static_cast<std::uint64_t>(components);
  std::vector<std::int32_t> out(static_cast<std::size_t>(cloud.num_points()) * width);
  for (draco::PointIndex p(0); p < cloud.num_points(); ++p) {
    const std::uint8_t* bytes = point_value(attribute, p, 4 * width);
    if (bytes == nullptr) return std::nullopt;
    std::memcpy(&out[width * p.value()], bytes, 4 * width);
  }
  return out;
}

}  // namespace tp::common
