// Draco meshes as the server serves and stores them: sequential connectivity (edgebreaker
// reorders vertices), so Draco point i is vertex i, the same i as in every frame.
//
// With a grid the positions are quantized on it (GET /sessions/{id}/mesh: a rest-pose frame
// decodes to the same positions); without, they are float32, lossless for float32 input
// (the session document).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "tensepose/protocol/error.h"
#include "tensepose/protocol/quantization.h"

namespace tp::protocol {

// xyz: 3 * V coordinates; faces: 3 * F vertex indices.
std::vector<std::uint8_t> encode_draco_mesh(std::span<const double> xyz,
                                            std::span<const std::int32_t> faces,
                                            const QuantizationGrid* grid);

struct DecodedMesh {
  std::vector<float> positions;     // 3 * V
  std::vector<std::int32_t> faces;  // 3 * F
};

Parsed<DecodedMesh> decode_draco_mesh(std::span<const std::uint8_t> bytes);

}  // namespace tp::protocol
