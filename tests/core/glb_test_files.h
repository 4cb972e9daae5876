// GLB files built byte by byte for the tests of the GLB checks and the mesh walk: a container
// around any JSON and BIN chunk, and a valid tetrahedron (uint16 indices, float32 positions)
// whose JSON a test edits in one place to make the variant it needs.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace tp::test {

using Bytes = std::vector<std::uint8_t>;

// A GLB with this JSON chunk (space-padded) and, when not empty, this BIN chunk.
inline Bytes make_glb(std::string json, const Bytes& bin) {
  while (json.size() % 4 != 0) json.push_back(' ');
  const std::size_t bin_chunk = bin.empty() ? 0 : 8 + bin.size();
  Bytes glb(20 + json.size() + bin_chunk);
  const auto put_u32 = [&glb](std::size_t at, std::size_t x) {
    for (std::size_t i = 0; i < 4; ++i) glb[at + i] = static_cast<std::uint8_t>(x >> (8 * i));
  };
  std::memcpy(glb.data(), "glTF", 4);
  put_u32(4, 2);
  put_u32(8, glb.size());
  put_u32(12, json.size());
  put_u32(16, 0x4E4F534A);  // "JSON"
  std::memcpy(glb.data() + 20, json.data(), json.size());
  if (!bin.empty()) {
    put_u32(20 + json.size(), bin.size());
    put_u32(24 + json.size(), 0x004E4942);  // "BIN\0"
    std::memcpy(glb.data() + 28 + json.size(), bin.data(), bin.size());
  }
  return glb;
}

// A tetrahedron: 12 uint16 indices (bytes 0-23 of the BIN chunk), then 4 float32 positions
// (bytes 24-71). `index_5` replaces the sixth index.
inline Bytes tetrahedron_bin(std::uint16_t index_5 = 3) {
  const std::uint16_t indices[12] = {0, 2, 1, 0, 1, index_5, 0, 3, 2, 1, 2, 3};
  const float positions[12] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
  Bytes bin(sizeof(indices) + sizeof(positions));
  std::memcpy(bin.data(), indices, sizeof(indices));
  std::memcpy(bin.data() + sizeof(indices), positions, sizeof(positions));
  return bin;
}

// The tetrahedron's JSON with `from` replaced by `to` (once) in it.
inline std::string tetrahedron_json(const std::string& from = "", const std::string& to = "") {
  std::string json =
      R"({"asset":{"version":"2.0"},"scenes":[{"nodes":[0]}],"nodes":[{"mesh":0}],)"
      R"("meshes":[{"primitives":[{"attributes":{"POSITION":1},"indices":0,"mode":4}]}],)"
      R"("accessors":[{"bufferView":0,"componentType":5123,"count":12,"type":"SCALAR"},)"
      R"({"bufferView":1,"componentType":5126,"count":4,"type":"VEC3",)"
      R"("min":[0,0,0],"max":[1,1,1]}],)"
      R"("bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":24},)"
      R"({"buffer":0,"byteOffset":24,"byteLength":48}],"buffers":[{"byteLength":72}]})";
  if (!from.empty()) {
    const std::size_t at = json.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) json.replace(at, from.size(), to);
  }
  return json;
}

}  // namespace tp::test
