// Tests of the GLB checks run before the mesh walk reads any geometry
// (core/src/io/glb_container.h): GLB files built byte by byte (glb_test_files.h), a valid
// tetrahedron and variants of it that would make a reader read outside its arrays or recurse
// without end, each refused with a message naming the fault.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "glb_test_files.h"
#include "tensepose/core/mesh_io.h"

namespace tp {
namespace {

using test::make_glb;
using test::tetrahedron_bin;
using test::tetrahedron_json;
using Bytes = std::vector<std::uint8_t>;

// The load's status message, after checking it is a parse error.
std::string parse_error_of(const Bytes& glb) {
  const Result<LoadedMesh> r = load_mesh_bytes(glb, MeshFormat::kGlb);
  EXPECT_EQ(r.error().code(), StatusCode::kParseError) << r.error().to_string();
  return r.error().message();
}

TEST(GlbContainer, ValidTetrahedronLoads) {
  const Result<LoadedMesh> r =
      load_mesh_bytes(make_glb(tetrahedron_json(), tetrahedron_bin()), MeshFormat::kGlb);
  ASSERT_TRUE(r) << r.error().to_string();
  EXPECT_EQ(r->mesh.num_vertices(), 4);
  EXPECT_EQ(r->mesh.num_faces(), 4);
}

TEST(GlbContainer, IndexPastTheVertexCountIsRefusedWithTheIndex) {
  const std::string message = parse_error_of(make_glb(tetrahedron_json(), tetrahedron_bin(4)));
  EXPECT_NE(message.find("glTF mesh 0 primitive 0 has index 4 (at position 5), past the 4 "
                         "vertices of its attributes"),
            std::string::npos)
      << message;
}

TEST(GlbContainer, AccessorOverrunningItsBufferViewIsRefusedWithTheAccessor) {
  const std::string json = tetrahedron_json(R"("count":4)", R"("count":5)");
  const std::string message = parse_error_of(make_glb(json, tetrahedron_bin()));
  EXPECT_NE(message.find("glTF accessor 1 reads past its bufferView"), std::string::npos)
      << message;
}

TEST(GlbContainer, BufferViewOverrunningTheBinChunkIsRefusedWithTheBufferView) {
  const std::string json =
      tetrahedron_json(R"("byteOffset":24,"byteLength":48)", R"("byteOffset":32,"byteLength":48)");
  const std::string message = parse_error_of(make_glb(json, tetrahedron_bin()));
  EXPECT_NE(message.find("glTF bufferView 1 lies outside buffer 0 (the BIN chunk)"),
            std::string::npos)
      << message;
}

TEST(GlbContainer, BufferLongerThanTheBinChunkIsRefused) {
  const std::string json = tetrahedron_json(R"("byteLength":72)", R"("byteLength":80)");
  const std::string message = parse_error_of(make_glb(json, tetrahedron_bin()));
  EXPECT_NE(message.find("glTF buffer 0 is longer than the BIN chunk"), std::string::npos)
      << message;
}

TEST(GlbContainer, AttributesOfDifferentCountsAreRefused) {
  const std::string json = tetrahedron_json(R"("POSITION":1})", R"("POSITION":1,"NORMAL":2})");
  const std::string with_normals = json.substr(0, json.find("],\"bufferViews\"")) +
                                   R"(,{"bufferView":1,"componentType":5126,"count":3,)"
                                   R"("type":"VEC3"})" +
                                   json.substr(json.find("],\"bufferViews\""));
  const std::string message = parse_error_of(make_glb(with_normals, tetrahedron_bin()));
  EXPECT_NE(message.find("glTF mesh 0 primitive 0 has attributes of different counts"),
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
                .find("glTF scene 0 names a missing node"),
            std::string::npos);
  EXPECT_NE(
      parse_error_of(make_glb(tetrahedron_json(R"("mesh":0)", R"("mesh":1)"), tetrahedron_bin()))
          .find("glTF node 0 names a missing mesh (1)"),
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
  EXPECT_EQ(r.error().code(), StatusCode::kUnsupported) << r.error().to_string();
}

TEST(GlbContainer, SceneNodesMultiplyingTheGeometryAreRefusedBeforeTheWalkBuildsIt) {
  // 4 triangles placed 300 times by one scene and 200 more by a second: the walk would build
  // 2000 triangles (the repair step would refuse them too, but only after they were allocated;
  // the message says which check refused).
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
  EXPECT_EQ(refused.error().code(), StatusCode::kLimitExceeded) << refused.error().to_string();
  EXPECT_NE(refused.error().message().find("decodes to 2000 triangles"), std::string::npos)
      << refused.error().message();
  options.max_faces = 4;  // the tetrahedron placed once fits exactly
  EXPECT_TRUE(
      load_mesh_bytes(make_glb(tetrahedron_json(), tetrahedron_bin()), MeshFormat::kGlb, options));
}

}  // namespace
}  // namespace tp
