// The int32 attributes of frames and meshes; see draco_geometry.h.
#include "draco_geometry.h"

#include <draco/attributes/geometry_attribute.h>

namespace tp::protocol::detail {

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

}  // namespace tp::protocol::detail
