// Internal: the int32 GENERIC attributes of frames and meshes (frame displacements, the frame
// order), identity point mapping so that point i is vertex i. Positions and checked reads are in
// common/ (tensepose/common/drc_mesh.h, draco_values.h).
#pragma once

#include <draco/attributes/point_attribute.h>
#include <draco/point_cloud/point_cloud.h>

#include <cstdint>
#include <span>

namespace tp::protocol::detail {

// Adds a GENERIC int32 attribute of `components` values per point for `count` points (the
// cloud's point count); returns its id.
int add_ints(draco::PointCloud& cloud, std::uint32_t count, int components);
// Writes values (components * count, as int32 bit patterns) into the attribute.
void set_ints(draco::PointAttribute& attribute, std::span<const std::uint32_t> values);
void set_ints(draco::PointAttribute& attribute, std::span<const std::int32_t> values);
}  // namespace tp::protocol::detail
