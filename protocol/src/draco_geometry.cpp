// Draco geometry helpers shared by the frame and mesh codecs.
#include "draco_geometry.h"

#include <draco/attributes/geometry_attribute.h>

#include <array>
#include <cstring>

namespace tp::protocol::detail {

int add_positions(draco::PointCloud& cloud, std::uint32_t count) {
  cloud.set_num_points(count);
  draco::GeometryAttribute position;
  position.Init(draco::GeometryAttribute::POSITION, nullptr, 3, draco::DT_FLOAT32, false,
                sizeof(float) * 3, 0);
  return cloud.AddAttribute(position, true, count);
}

void set_positions(draco::PointAttribute& attribute, std::span<const double> xyz,
                   const QuantizationGrid* grid) {
  const std::size_t count = xyz.size() / 3;
  for (std::size_t i = 0; i < count; ++i) {
    std::array<float, 3> p{};
    for (int a = 0; a < 3; ++a) {
      double v = xyz[3 * i + static_cast<std::size_t>(a)];
      p[static_cast<std::size_t>(a)] = static_cast<float>(grid != nullptr ? grid->clamp(a, v) : v);
    }
    attribute.SetAttributeValue(draco::AttributeValueIndex(static_cast<std::uint32_t>(i)),
                                p.data());
  }
}

int add_ints(draco::PointCloud& cloud, std::uint32_t count, int components) {
  cloud.set_num_points(count);
  draco::GeometryAttribute values;
  values.Init(draco::GeometryAttribute::GENERIC, nullptr, static_cast<std::uint8_t>(components),
              draco::DT_INT32, false, static_cast<std::int64_t>(sizeof(std::int32_t)) * components,
              0);
  return cloud.AddAttribute(values, true, count);
}

void set_ints(draco::PointAttribute& attribute, std::span<const std::int32_t> values) {
  const std::size_t components = attribute.num_components();
  for (std::size_t i = 0; i < values.size() / components; ++i) {
    attribute.SetAttributeValue(draco::AttributeValueIndex(static_cast<std::uint32_t>(i)),
                                values.data() + components * i);
  }
}

void set_ints(draco::PointAttribute& attribute, std::span<const std::uint32_t> values) {
  set_ints(attribute, {reinterpret_cast<const std::int32_t*>(values.data()), values.size()});
}

// Reads the values straight from the attribute's buffer rather than through ConvertValue, which
// loads the attribute's `normalized` bool: Draco's decoder copies that from a byte of the
// (client-supplied) data unchecked, and a value other than 0 or 1 is undefined behaviour. Float
// positions do not depend on the flag; integer ones would and are refused (nullopt): this
// protocol's encoders write float32, which Draco's decoder also restores quantized positions to.
// The point-to-value mapping, the value index and the byte range are checked for every point.
std::optional<std::vector<float>> read_positions(const draco::PointCloud& cloud) {
  const draco::PointAttribute* attribute =
      cloud.GetNamedAttribute(draco::GeometryAttribute::POSITION);
  if (attribute == nullptr || attribute->num_components() != 3) return std::nullopt;
  const draco::DataType type = attribute->data_type();
  const draco::DataBuffer* buffer = attribute->buffer();
  const std::int64_t size = type == draco::DT_FLOAT32 ? 4 : type == draco::DT_FLOAT64 ? 8 : 0;
  if (size == 0 || buffer == nullptr || attribute->byte_offset() < 0 ||
      attribute->byte_stride() < 3 * size) {
    return std::nullopt;
  }
  std::vector<float> out(static_cast<std::size_t>(cloud.num_points()) * 3);
  for (draco::PointIndex i(0); i < cloud.num_points(); ++i) {
    if (!attribute->is_mapping_identity() && i.value() >= attribute->indices_map_size()) {
      return std::nullopt;
    }
    const draco::AttributeValueIndex value = attribute->mapped_index(i);
    const auto at = static_cast<std::uint64_t>(attribute->byte_offset()) +
                    static_cast<std::uint64_t>(attribute->byte_stride()) * value.value();
    if (value.value() >= attribute->size() || at + 3 * size > buffer->data_size()) {
      return std::nullopt;
    }
    for (std::uint64_t a = 0; a < 3; ++a) {
      const std::uint8_t* src = buffer->data() + at + a * static_cast<std::uint64_t>(size);
      float& dst = out[3 * i.value() + a];
      if (size == 4) {
        std::memcpy(&dst, src, sizeof(float));
      } else {
        double d = 0;
        std::memcpy(&d, src, sizeof(double));
        dst = static_cast<float>(d);
      }
    }
  }
  return out;
}

}  // namespace tp::protocol::detail

namespace tp::protocol::detail {

// Raw buffer reads as in read_positions, for the same reason (no ConvertValue).
std::optional<std::vector<std::int32_t>> read_ints(const draco::PointCloud& cloud,
                                                   const draco::PointAttribute& attribute,
                                                   int components) {
  const draco::DataBuffer* buffer = attribute.buffer();
  const auto width = static_cast<std::uint64_t>(components);
  if (attribute.data_type() != draco::DT_INT32 || attribute.num_components() != components ||
      buffer == nullptr || attribute.byte_offset() < 0 ||
      attribute.byte_stride() < static_cast<std::int64_t>(4 * width)) {
    return std::nullopt;
  }
  std::vector<std::int32_t> out(static_cast<std::size_t>(cloud.num_points()) * width);
  for (draco::PointIndex i(0); i < cloud.num_points(); ++i) {
    if (!attribute.is_mapping_identity() && i.value() >= attribute.indices_map_size()) {
      return std::nullopt;
    }
    const draco::AttributeValueIndex value = attribute.mapped_index(i);
    const auto at = static_cast<std::uint64_t>(attribute.byte_offset()) +
                    static_cast<std::uint64_t>(attribute.byte_stride()) * value.value();
    if (value.value() >= attribute.size() || at + 4 * width > buffer->data_size()) {
      return std::nullopt;
    }
    std::memcpy(&out[width * i.value()], buffer->data() + at, 4 * width);
  }
  return out;
}

}  // namespace tp::protocol::detail
