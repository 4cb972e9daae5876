// Draco geometry helpers shared by the frame and mesh codecs.
#include "draco_geometry.h"

#include <draco/attributes/geometry_attribute.h>

#include <array>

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

std::optional<std::vector<float>> read_positions(const draco::PointCloud& cloud) {
  const draco::PointAttribute* attribute =
      cloud.GetNamedAttribute(draco::GeometryAttribute::POSITION);
  if (attribute == nullptr || attribute->num_components() != 3) return std::nullopt;
  std::vector<float> out(static_cast<std::size_t>(cloud.num_points()) * 3);
  for (draco::PointIndex i(0); i < cloud.num_points(); ++i) {
    if (!attribute->ConvertValue<float, 3>(attribute->mapped_index(i), &out[3 * i.value()])) {
      return std::nullopt;
    }
  }
  return out;
}

}  // namespace tp::protocol::detail
