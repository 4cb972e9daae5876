// The one DRC mesh codec: what core writes and reads as .drc files and protocol sends, saves and
// receives as a session's mesh, so that a mesh saved by one is read back by the other in the
// same order.
//
// Positions are one float32 POSITION attribute with identity mapping (point i is vertex i) and
// the mesh is encoded with MESH_SEQUENTIAL_ENCODING (edgebreaker would reorder the vertices with
// no mapping back), so vertex i of the data is vertex i of the mesh, unreferenced ones included.
#pragma once

#include <draco/mesh/mesh.h>

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace tp::common {

// `xyz` holds 3 coordinates per vertex, `faces` 3 vertex indices per triangle.
std::unique_ptr<draco::Mesh> make_drc_mesh(std::span<const double> xyz,
                                           std::span<const std::int32_t> faces);

// Explicit position quantization: `bits` per coordinate over the cube at `origin` of side
// `range`. Without it positions are stored losslessly as float32.
struct DrcQuantization {
  int bits = 0;
  std::array<float, 3> origin{};
  float range = 1.0f;
};

// The encoded bytes, or Draco's error message.
struct DrcEncoded {
  std::vector<std::uint8_t> bytes;
  std::optional<std::string> error;
};
DrcEncoded encode_drc(const draco::Mesh& mesh, const DrcQuantization* quantization);

// The Draco mesh in `bytes` (its attributes read with draco_values.h), or Draco's error message.
struct DrcDecoded {
  std::unique_ptr<draco::Mesh> mesh;
  std::string error;
};
DrcDecoded decode_drc(std::span<const std::uint8_t> bytes);

}  // namespace tp::common
