// Tests of the GLB checks run before Draco's glTF decoder (core/src/glb_container.h): GLB files
// built byte by byte here, a valid tetrahedron and variants of it that would make the decoder
// read outside its arrays or recurse without end, each refused with a message naming the fault.
#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

#include "tensepose/core/mesh_io.h"

namespace tp {
namespace {

using Bytes = std::vector<std::uint8_t>;

// A GLB with this JSON chunk (space-padded) and, when not empty, this BIN chunk.
Bytes make_glb(std::string json, const Bytes& bin) {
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
Bytes tetrahedron_bin(std::uint16_t index_5 = 3) {
  const std::uint16_t indices[12] = {0, 2, 1, 0, 1, index_5, 0, 3, 2, 1, 2, 3};
  const float positions[12] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
  Bytes bin(sizeof(indices) + sizeof(positions));
  std::memcpy(bin.data(), indices, sizeof(indices));
  std::memcpy(bin.data() + sizeof(indices), positions, sizeof(positions));
  return bin;
}

// The tetrahedron's JSON with `from` replaced by `to` (once) in it.
std::string tetrahedron_json(const std::string& from = "", const std::string& to = "") {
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

// The load's status message, after checking it is a parse error.
std::string parse_error_of(const Bytes& glb) {
  const Result<LoadedMesh> r = load_mesh_bytes(glb, MeshFormat::kGlb);
  EXPECT_EQ(r.status().code(), StatusCode::kParseError) << r.status().to_string();
  return r.status().message();
}

TEST(GlbContainer, ValidTetrahedronLoads) {
  const Result<LoadedMesh> r =
      load_mesh_bytes(make_glb(tetrahedron_json(), tetrahedron_bin()), MeshFormat::kGlb);
  ASSERT_TRUE(r) << r.status().to_string();
  EXPECT_EQ(r->mesh.num_vertices(), 4);
  EXPECT_EQ(r->mesh.num_faces(), 4);
}

TEST(GlbContainer, IndexPastTheVertexCountIsRefusedWithTheIndex) {
  const std::string message = parse_error_of(make_glb(tetrahedron_json(), tetrahedron_bin(4)));
  EXPECT_NE(message.find("GLB mesh 0 primitive 0 has index 4 (at position 5), past the 4 "
                         "vertices of its attributes"),
            std::string::npos)
      << message;
}

TEST(GlbContainer, AccessorOverrunningItsBufferViewIsRefusedWithTheAccessor) {
  const std::string json = tetrahedron_json(R"("count":4)", R"("count":5)");
  const std::string message = parse_error_of(make_glb(json, tetrahedron_bin()));
  EXPECT_NE(message.find("GLB accessor 1 reads past its bufferView"), std::string::npos) << message;
}

TEST(GlbContainer, BufferViewOverrunningTheBinChunkIsRefusedWithTheBufferView) {
  const std::string json =
      tetrahedron_json(R"("byteOffset":24,"byteLength":48)", R"("byteOffset":32,"byteLength":48)");
  const std::string message = parse_error_of(make_glb(json, tetrahedron_bin()));
  EXPECT_NE(message.find("GLB bufferView 1 lies outside buffer 0 (the BIN chunk)"),
            std::string::npos)
      << message;
}

TEST(GlbContainer, BufferLongerThanTheBinChunkIsRefused) {
  const std::string json = tetrahedron_json(R"("byteLength":72)", R"("byteLength":80)");
  const std::string message = parse_error_of(make_glb(json, tetrahedron_bin()));
  EXPECT_NE(message.find("GLB buffer 0 is longer than the BIN chunk"), std::string::npos)
      << message;
}

TEST(GlbContainer, AttributesOfDifferentCountsAreRefused) {
  const std::string json = tetrahedron_json(R"("POSITION":1})", R"("POSITION":1,"NORMAL":2})");
  const std::string with_normals = json.substr(0, json.find("],\"bufferViews\"")) +
                                   R"(,{"bufferView":1,"componentType":5126,"count":3,)"
                                   R"("type":"VEC3"})" +
                                   json.substr(json.find("],\"bufferViews\""));
  const std::string message = parse_error_of(make_glb(with_normals, tetrahedron_bin()));
  EXPECT_NE(message.find("GLB mesh 0 primitive 0 has attributes of different counts"),
            std::string::npos)
      << message;
}

TEST(GlbContainer, DanglingReferencesAreRefusedWithWhatTheyName) {
  EXPECT_NE(parse_error_of(
                make_glb(tetrahedron_json(R"("indices":0)", R"("indices":9)"), tetrahedron_bin()))
                .find("names a missing accessor (9)"),
            std::string::npos);
  EXPECT_NE(parse_error_of(make_glb(tetrahedron_json(R"("nodes":[0]}])", R"("nodes":[3]}])"),
                                    tetrahedron_bin()))
                .find("GLB scene 0 names a missing node"),
            std::string::npos);
  EXPECT_NE(
      parse_error_of(make_glb(tetrahedron_json(R"("mesh":0)", R"("mesh":1)"), tetrahedron_bin()))
          .find("GLB node 0 names a missing mesh (1)"),
      std::string::npos);
}

TEST(GlbContainer, NodeCycleIsRefused) {
  const std::string json =
      tetrahedron_json(R"("nodes":[{"mesh":0}])", R"("nodes":[{"mesh":0,"children":[1]},)"
                                                  R"({"children":[0]}])");
  EXPECT_NE(parse_error_of(make_glb(json, tetrahedron_bin())).find("in a cycle"),
            std::string::npos);
}

TEST(GlbContainer, DeeplyNestedOrDuplicateKeyJsonIsRefused) {
  const std::string deep = std::string(100, '[') + std::string(100, ']');
  const std::string nested = tetrahedron_json(R"("asset":{"version":"2.0"})",
                                              R"("asset":{"version":"2.0"},"extras":)" + deep);
  EXPECT_NE(parse_error_of(make_glb(nested, tetrahedron_bin())).find("nested too deeply"),
            std::string::npos);
  const std::string twice = tetrahedron_json(R"("count":4)", R"("count":4,"count":400)");
  EXPECT_NE(parse_error_of(make_glb(twice, tetrahedron_bin())).find("duplicate member name"),
            std::string::npos);
}

TEST(GlbContainer, SparseAccessorIsUnsupported) {
  const std::string json = tetrahedron_json(R"("count":4)", R"("count":4,"sparse":{})");
  const Result<LoadedMesh> r = load_mesh_bytes(make_glb(json, tetrahedron_bin()), MeshFormat::kGlb);
  EXPECT_EQ(r.status().code(), StatusCode::kUnsupported) << r.status().to_string();
}

TEST(GlbContainer, SceneNodesMultiplyingTheGeometryAreRefusedBeforeDracoDecodes) {
  // 4 triangles placed 300 times by one scene and 200 more by a second: Draco would build 2000
  // triangles (the repair step would refuse them too, but only after Draco allocated them; the
  // message says which check refused).
  std::string roots = "0";
  for (int i = 1; i < 300; ++i) roots += ",0";
  std::string second = "0";
  for (int i = 1; i < 200; ++i) second += ",0";
  const Bytes glb = make_glb(
      tetrahedron_json(R"("scenes":[{"nodes":[0]}])",
                       R"("scenes":[{"nodes":[)" + roots + R"(]},{"nodes":[)" + second + "]}]"),
      tetrahedron_bin());
  LoadOptions options;
  options.max_faces = 1999;
  const Result<LoadedMesh> refused = load_mesh_bytes(glb, MeshFormat::kGlb, options);
  EXPECT_EQ(refused.status().code(), StatusCode::kLimitExceeded) << refused.status().to_string();
  EXPECT_NE(refused.status().message().find("decodes to 2000 triangles"), std::string::npos)
      << refused.status().message();
  options.max_faces = 4;  // the tetrahedron placed once fits exactly
  EXPECT_TRUE(
      load_mesh_bytes(make_glb(tetrahedron_json(), tetrahedron_bin()), MeshFormat::kGlb, options));
}

}  // namespace
}  // namespace tp
