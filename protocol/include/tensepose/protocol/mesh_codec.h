// Draco meshes as the server serves and stores them: sequential connectivity (edgebreaker
// reorders vertices), so Draco point i is vertex i, the same i as in every frame.
//
// With a grid the positions are quantized on it (GET /sessions/{id}/mesh: the positions frames
// are displacements from); without, they are float32, lossless for float32 input (the session
// document). GET /mesh also carries the session's frame order (frame_order.h) as a 1-component
// int32 GENERIC attribute whose metadata entry "name" is "tensepose_frame_order".
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "tensepose/protocol/error.h"
#include "tensepose/protocol/quantization.h"

namespace tp::protocol {

inline constexpr const char* kFrameOrderAttributeName = "tensepose_frame_order";

// xyz: 3 * V coordinates; faces: 3 * F vertex indices; frame_order: empty, or V vertex indices.
std::vector<std::uint8_t> encode_draco_mesh(std::span<const double> xyz,
                                            std::span<const std::int32_t> faces,
                                            const QuantizationGrid* grid,
                                            std::span<const std::uint32_t> frame_order = {});

struct DecodedMesh {
  std::vector<float> positions;            // 3 * V
  std::vector<std::int32_t> faces;         // 3 * F
  std::vector<std::uint32_t> frame_order;  // V, or empty when the file has none
};

// A frame-order attribute that is not a permutation of the vertices is a parse error.
Result<DecodedMesh> decode_draco_mesh(std::span<const std::uint8_t> bytes);

}  // namespace tp::protocol
