// Tests of what the GLB mesh walk decides (core/src/io/mesh_io_glb.cpp): node transforms, several
// primitives and placements welded by position, Draco-compressed primitives decoded from their
// bufferView, and the primitives and accessors it refuses, each with a message naming them.
// Files are built byte by byte (glb_test_files.h); positions are small integers, so every
// transformed coordinate below is exact in float32 and double and compared exactly.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cstring>
#include <string>
#include <vector>

#include "glb_test_files.h"
#include "tensepose/core/mesh_io.h"

namespace tp {
namespace {

using test::Bytes;
using test::make_glb;
using test::tetrahedron_bin;
using test::tetrahedron_json;

// `json` with `from` replaced by `to` (once; the test fails when `from` is absent).
std::string edit(std::string json, const std::string& from, const std::string& to) {
  const std::size_t at = json.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) json.replace(at, from.size(), to);
  return json;
}

Result<LoadedMesh> load(const std::string& json, const Bytes& bin = tetrahedron_bin()) {
  return load_mesh_bytes(make_glb(json, bin), MeshFormat::kGlb);
}

// The load's message, after checking its code.
std::string refusal(const std::string& json, StatusCode code,
                    const Bytes& bin = tetrahedron_bin()) {
  const Result<LoadedMesh> r = load(json, bin);
  EXPECT_EQ(r.error().code(), code) << r.error().to_string();
  return r.error().message();
}

Eigen::RowVector3d row(double x, double y, double z) { return {x, y, z}; }

TEST(GlbMesh, TranslationRotationScaleAndMatrixPlaceTheMeshInTheirOrder) {
  // Node 0 translates by (10,0,0) and places the tetrahedron; its child translates by (0,0,3)
  // and scales by 2 (world T * T' * S: 2p + (10,0,3)); a second root's matrix (column-major)
  // turns 90 degrees about z and lifts by 5: (x,y,z) -> (-y, x, z + 5). No two placements share
  // a position, so each adds its 4 vertices in accessor order.
  const std::string json =
      edit(edit(tetrahedron_json(), R"("scenes":[{"nodes":[0]}])", R"("scenes":[{"nodes":[0,2]}])"),
           R"("nodes":[{"mesh":0}])",
           R"("nodes":[{"mesh":0,"translation":[10,0,0],"children":[1]},)"
           R"({"mesh":0,"translation":[0,0,3],"scale":[2,2,2]},)"
           R"({"mesh":0,"matrix":[0,1,0,0, -1,0,0,0, 0,0,1,0, 0,0,5,1]}])");
  const Result<LoadedMesh> r = load(json);
  ASSERT_TRUE(r) << r.error().to_string();
  const Mesh& m = r->mesh;
  ASSERT_EQ(m.num_vertices(), 12);
  EXPECT_EQ(m.num_faces(), 12);
  EXPECT_EQ(m.positions.row(1), row(11, 0, 0));   // (1,0,0) translated
  EXPECT_EQ(m.positions.row(5), row(12, 0, 3));   // scaled by the child, then both translations
  EXPECT_EQ(m.positions.row(7), row(10, 0, 5));   // (0,0,1)
  EXPECT_EQ(m.positions.row(9), row(0, 1, 5));    // (1,0,0) turned, lifted
  EXPECT_EQ(m.positions.row(10), row(-1, 0, 5));  // (0,1,0)
  EXPECT_EQ(r->report.components, 3);
}

TEST(GlbMesh, PrimitivesAndPlacementsAreWeldedWherePositionsAreEqual) {
  // Two primitives share the POSITION accessor, each with two of the four triangles (accessors
  // 0 and 2 read the indices bytes from offset 0 and 12): one closed tetrahedron of 4 vertices,
  // not two open halves of 4 vertices each.
  const std::string json =
      R"({"asset":{"version":"2.0"},"scenes":[{"nodes":[0]}],"nodes":[{"mesh":0}],)"
      R"("meshes":[{"primitives":[{"attributes":{"POSITION":1},"indices":0},)"
      R"({"attributes":{"POSITION":1},"indices":2}]}],)"
      R"("accessors":[{"bufferView":0,"componentType":5123,"count":6,"type":"SCALAR"},)"
      R"({"bufferView":1,"componentType":5126,"count":4,"type":"VEC3"},)"
      R"({"bufferView":0,"byteOffset":12,"componentType":5123,"count":6,"type":"SCALAR"}],)"
      R"("bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":24},)"
      R"({"buffer":0,"byteOffset":24,"byteLength":48}],"buffers":[{"byteLength":72}]})";
  Result<LoadedMesh> r = load(json);
  ASSERT_TRUE(r) << r.error().to_string();
  EXPECT_EQ(r->mesh.num_vertices(), 4);
  EXPECT_EQ(r->mesh.num_faces(), 4);
  EXPECT_EQ(r->report.boundary_edges, 0);

  // The tetrahedron placed twice at the same place: the same 4 vertices, its faces repeated
  // (and removed as duplicates by the repair).
  r = load(
      edit(tetrahedron_json(), R"("scenes":[{"nodes":[0]}])", R"("scenes":[{"nodes":[0,0]}])"));
  ASSERT_TRUE(r) << r.error().to_string();
  EXPECT_EQ(r->mesh.num_vertices(), 4);
  EXPECT_EQ(r->mesh.num_faces(), 4);
  EXPECT_EQ(r->report.duplicate_faces_removed, 4);
}

TEST(GlbMesh, ASeamSplitByTheExporterIsWeldedAndUnreferencedVerticesAreKept) {
  // Five positions, the fifth repeating the first (a vertex split at a seam) and used by the last
  // triangle in its place; a sixth, unreferenced, vertex at (5,5,5) comes after them.
  const std::uint16_t indices[12] = {0, 2, 1, 0, 1, 3, 4, 3, 2, 1, 2, 3};
  const float positions[18] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 5, 5, 5};
  Bytes bin(sizeof(indices) + sizeof(positions));
  std::memcpy(bin.data(), indices, sizeof(indices));
  std::memcpy(bin.data() + sizeof(indices), positions, sizeof(positions));
  std::string json =
      edit(tetrahedron_json(), R"("count":4,"type":"VEC3")", R"("count":6,"type":"VEC3")");
  json = edit(json, R"("byteOffset":24,"byteLength":48)", R"("byteOffset":24,"byteLength":72)");
  json = edit(json, R"("buffers":[{"byteLength":72}])", R"("buffers":[{"byteLength":96}])");
  const Result<LoadedMesh> r = load(json, bin);
  ASSERT_TRUE(r) << r.error().to_string();
  ASSERT_EQ(r->mesh.num_vertices(), 5);  // the seam welded, the unreferenced vertex kept
  EXPECT_EQ(r->mesh.positions.row(4), row(5, 5, 5));
  EXPECT_EQ(r->report.unreferenced_vertices, 1);
  EXPECT_EQ(r->report.boundary_edges, 0);
  EXPECT_EQ(r->mesh.faces(2, 0), 0);  // the seam's copy is vertex 0
}

// A GLB whose only primitive is KHR_draco_mesh_compression of the tetrahedron: `drc` in
// bufferView 0, accessors that carry counts only (the ones given here).
Bytes draco_glb(std::uint64_t index_count, Bytes drc, std::uint64_t position_count = 4) {
  const std::uint64_t length = drc.size();
  while (drc.size() % 4 != 0) drc.push_back(0);
  const std::string json =
      R"({"asset":{"version":"2.0"},"extensionsUsed":["KHR_draco_mesh_compression"],)"
      R"("extensionsRequired":["KHR_draco_mesh_compression"],)"
      R"("scenes":[{"nodes":[0]}],"nodes":[{"mesh":0}],)"
      R"("meshes":[{"primitives":[{"attributes":{"POSITION":0},"indices":1,)"
      R"("extensions":{"KHR_draco_mesh_compression":{"bufferView":0,"attributes":{"POSITION":0}}}}]}],)"
      R"("accessors":[{"componentType":5126,"count":)" +
      std::to_string(position_count) +
      R"(,"type":"VEC3"},)"
      R"({"componentType":5123,"count":)" +
      std::to_string(index_count) +
      R"(,"type":"SCALAR"}],"bufferViews":[{"buffer":0,"byteLength":)" + std::to_string(length) +
      R"(}],"buffers":[{"byteLength":)" + std::to_string(drc.size()) + "}]}";
  return make_glb(json, drc);
}

TEST(GlbMesh, DracoCompressedPrimitiveIsDecodedFromItsBufferView) {
  const Result<LoadedMesh> plain = load(tetrahedron_json());
  ASSERT_TRUE(plain) << plain.error().to_string();
  const Mesh& tet = plain->mesh;
  const Result<Bytes> drc = save_mesh_bytes(tet, tet.positions, MeshFormat::kDrc);
  ASSERT_TRUE(drc) << drc.error().to_string();
  const Result<LoadedMesh> r = load_mesh_bytes(draco_glb(12, *drc), MeshFormat::kGlb);
  ASSERT_TRUE(r) << r.error().to_string();
  EXPECT_EQ(r->mesh.positions, tet.positions);  // lossless float32, point i as vertex i
  EXPECT_EQ(r->mesh.faces, tet.faces);

  // Its accessors must declare what the Draco data holds (the size bounds count them).
  const Result<LoadedMesh> lying = load_mesh_bytes(draco_glb(6, *drc), MeshFormat::kGlb);
  EXPECT_EQ(lying.error().code(), StatusCode::kParseError);
  EXPECT_NE(lying.error().message().find("decodes to 4 triangles, not the 2 its indices"),
            std::string::npos)
      << lying.error().message();
  const Result<LoadedMesh> more = load_mesh_bytes(draco_glb(12, *drc, 5), MeshFormat::kGlb);
  EXPECT_NE(more.error().message().find("decodes to 4 vertices, not the 5 its POSITION"),
            std::string::npos)
      << more.error().message();
  Bytes broken = *drc;
  broken.resize(broken.size() / 2);
  const Result<LoadedMesh> cut = load_mesh_bytes(draco_glb(12, broken), MeshFormat::kGlb);
  EXPECT_EQ(cut.error().code(), StatusCode::kParseError);
  EXPECT_NE(cut.error().message().find("glTF mesh 0 primitive 0: could not decode its Draco data"),
            std::string::npos)
      << cut.error().message();
}

TEST(GlbMesh, NonTriangleModesAndUnknownRequiredExtensionsAreUnsupported) {
  EXPECT_NE(
      refusal(edit(tetrahedron_json(), R"("mode":4)", R"("mode":1)"), StatusCode::kUnsupported)
          .find("glTF mesh 0 primitive 0 has mode 1; only triangles"),
      std::string::npos);
  const std::string instanced = edit(tetrahedron_json(), R"("asset":{"version":"2.0"})",
                                     R"("asset":{"version":"2.0"},)"
                                     R"("extensionsRequired":["EXT_mesh_gpu_instancing"])");
  EXPECT_NE(refusal(instanced, StatusCode::kUnsupported)
                .find("requires the extension 'EXT_mesh_gpu_instancing'"),
            std::string::npos);
  // Appearance-only extensions change no geometry: the mesh loads.
  EXPECT_TRUE(
      load(edit(tetrahedron_json(), R"("asset":{"version":"2.0"})",
                R"("asset":{"version":"2.0"},"extensionsRequired":["KHR_materials_unlit"])")));
}

TEST(GlbMesh, MalformedAccessorsAreRefusedNamingThePrimitive) {
  const std::string indices = R"("componentType":5123,"count":12,"type":"SCALAR")";
  EXPECT_NE(refusal(edit(tetrahedron_json(), indices,
                         R"("componentType":5123,"count":11,"type":"SCALAR")"),
                    StatusCode::kParseError)
                .find("glTF mesh 0 primitive 0 has 11 corners, not a multiple of 3"),
            std::string::npos);
  EXPECT_NE(refusal(edit(tetrahedron_json(), indices,
                         R"("componentType":5122,"count":12,"type":"SCALAR")"),
                    StatusCode::kParseError)
                .find("glTF mesh 0 primitive 0 has indices that are not unsigned integer scalars"),
            std::string::npos);
  EXPECT_NE(
      refusal(edit(tetrahedron_json(), R"("count":4,"type":"VEC3")", R"("count":3,"type":"VEC4")"),
              StatusCode::kParseError)
          .find("glTF mesh 0 primitive 0 has a POSITION that is not VEC3"),
      std::string::npos);
  EXPECT_NE(refusal(edit(tetrahedron_json(), R"("componentType":5126,"count":4)",
                         R"("componentType":5123,"count":4)"),
                    StatusCode::kUnsupported)
                .find("glTF mesh 0 primitive 0 has integer positions"),
            std::string::npos);
  EXPECT_NE(refusal(edit(tetrahedron_json(), R"({"bufferView":1,"componentType":5126)",
                         R"({"componentType":5126)"),
                    StatusCode::kParseError)
                .find("glTF mesh 0 primitive 0 has a POSITION accessor without a bufferView"),
            std::string::npos);
  EXPECT_NE(refusal(edit(tetrahedron_json(), R"({"POSITION":1})", R"({"NORMAL":1})"),
                    StatusCode::kParseError)
                .find("glTF mesh 0 primitive 0 has no POSITION attribute"),
            std::string::npos);
  EXPECT_NE(refusal(edit(tetrahedron_json(), R"("scenes":[{"nodes":[0]}])", R"("scenes":[])"),
                    StatusCode::kParseError)
                .find("no mesh placed by a scene node"),
            std::string::npos);
}

}  // namespace
}  // namespace tp
