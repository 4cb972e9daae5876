// Internal: building and reading the Draco geometry of frames and meshes (positions as one
// 3 x float32 POSITION attribute with identity point mapping, so point i is vertex i).
#pragma once

#include <draco/attributes/point_attribute.h>
#include <draco/point_cloud/point_cloud.h>

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "tensepose/protocol/quantization.h"

namespace tp::protocol::detail {

// Adds the POSITION attribute for `count` points (the cloud's point count); returns its id.
int add_positions(draco::PointCloud& cloud, std::uint32_t count);
// Writes xyz (3 * count) into the attribute, clamped to `grid` when given.
void set_positions(draco::PointAttribute& attribute, std::span<const double> xyz,
                   const QuantizationGrid* grid);
// Adds a GENERIC int32 attribute of `components` values per point for `count` points (the
// cloud's point count); returns its id.
int add_ints(draco::PointCloud& cloud, std::uint32_t count, int components);
// Writes values (components * count, as int32 bit patterns) into the attribute.
void set_ints(draco::PointAttribute& attribute, std::span<const std::uint32_t> values);
void set_ints(draco::PointAttribute& attribute, std::span<const std::int32_t> values);
// The attribute's values in point order (components per point, cloud.num_points() points), or
// nullopt unless it is int32 with exactly `components` components and every point maps inside
// its buffer.
std::optional<std::vector<std::int32_t>> read_ints(const draco::PointCloud& cloud,
                                                   const draco::PointAttribute& attribute,
                                                   int components);
// The decoded positions in point order, or nullopt when the geometry has no usable
// 3-component POSITION attribute.
std::optional<std::vector<float>> read_positions(const draco::PointCloud& cloud);

}  // namespace tp::protocol::detail
