// glTF text written by our own code: one self-contained file (glTF 2.0 sections 3.6 and 3.7),
// read back by the same walk as GLB (mesh_io_glb.cpp).
//
// One scene, one node, one mesh of one TRIANGLES primitive: POSITION a float32 VEC3 accessor
// (with the min and max section 3.7.2.1 requires), indices a uint32 SCALAR accessor, each in its
// own bufferView of one buffer, the buffer a base64 data: URI. So the file needs nothing beside
// it, and vertex i of the mesh is vertex i of the file (the reader welds equal positions only).
#include <algorithm>
#include <array>
#include <bit>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "io/mesh_io_formats.h"
#include "tensepose/common/base64.h"

namespace tp::detail {
namespace {

void put_u32(std::vector<std::uint8_t>& out, std::uint32_t x) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<std::uint8_t>(x >> (8 * i)));
}

// Nine significant digits: a float32 printed so that it reads back exactly.
std::string number(float x) {
  std::array<char, 32> text{};
  std::snprintf(text.data(), text.size(), "%.9g", static_cast<double>(x));
  return text.data();
}

std::string triple(const std::array<float, 3>& v) {
  return "[" + number(v[0]) + "," + number(v[1]) + "," + number(v[2]) + "]";
}

}  // namespace

Result<Bytes> write_gltf(const Mesh& mesh, const Positions& positions) {
  const auto vertices = static_cast<std::size_t>(positions.rows());
  const auto corners = 3 * static_cast<std::size_t>(mesh.faces.rows());
  std::vector<std::uint8_t> buffer;
  buffer.reserve(12 * vertices + 4 * corners);
  std::array<float, 3> low{0, 0, 0}, high{0, 0, 0};
  for (std::size_t v = 0; v < vertices; ++v) {
    for (int k = 0; k < 3; ++k) {
      const auto x = static_cast<float>(positions(static_cast<Eigen::Index>(v), k));
      low[k] = v == 0 ? x : std::min(low[k], x);
      high[k] = v == 0 ? x : std::max(high[k], x);
      put_u32(buffer, std::bit_cast<std::uint32_t>(x));
    }
  }
  for (Eigen::Index f = 0; f < mesh.faces.rows(); ++f) {
    for (int k = 0; k < 3; ++k) put_u32(buffer, static_cast<std::uint32_t>(mesh.faces(f, k)));
  }
  const std::string position_bytes = std::to_string(12 * vertices);
  const std::string json =
      R"({"asset":{"version":"2.0","generator":"tensepose"},"scene":0,"scenes":[{"nodes":[0]}],)"
      R"("nodes":[{"mesh":0}],"meshes":[{"primitives":[{"attributes":{"POSITION":0},)"
      R"("indices":1,"mode":4}]}],"buffers":[{"byteLength":)" +
      std::to_string(buffer.size()) + R"(,"uri":"data:application/octet-stream;base64,)" +
      common::base64_encode(buffer) + R"("}],"bufferViews":[{"buffer":0,"byteLength":)" +
      position_bytes + R"(,"target":34962},{"buffer":0,"byteOffset":)" + position_bytes +
      R"(,"byteLength":)" + std::to_string(4 * corners) +
      R"(,"target":34963}],"accessors":[{"bufferView":0,"componentType":5126,"count":)" +
      std::to_string(vertices) + R"(,"type":"VEC3","min":)" + triple(low) + R"(,"max":)" +
      triple(high) + R"(},{"bufferView":1,"componentType":5125,"count":)" +
      std::to_string(corners) +
      R"(,"type":"SCALAR"}]})"
      "\n";
  return Bytes(json.begin(), json.end());
}

}  // namespace tp::detail
