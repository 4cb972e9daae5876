// glTF text files (.gltf) read by the same walk as GLB (core/src/io/mesh_io_glb.cpp) and written
// by our own writer (gltf_writer.cpp): the same content gives the same mesh as GLB, vertex order
// and unreferenced vertices included; files are self-contained, so a uri naming a file beside or
// outside is refused and nothing is read; bad base64, lying lengths and documents that would
// build huge meshes are refused before anything is built. Fixtures are generated here (the GLB
// tetrahedron of glb_test_files.h with its BIN chunk moved into a data: URI).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include "glb_test_files.h"
#include "tensepose/common/base64.h"
#include "tensepose/core/mesh_io.h"

namespace tp {
namespace {

using test::Bytes;

const std::string kDataUri = "data:application/octet-stream;base64,";

Bytes bytes_of(const std::string& text) { return Bytes(text.begin(), text.end()); }

// The GLB tetrahedron as glTF text: its BIN chunk as buffer 0's data: URI, then `from` -> `to`.
std::string tetrahedron_gltf(const std::string& from = "", const std::string& to = "") {
  const std::string uri = kDataUri + common::base64_encode(test::tetrahedron_bin());
  std::string json =
      test::tetrahedron_json(R"("buffers":[{"byteLength":72}])",
                             R"("buffers":[{"byteLength":72,"uri":")" + uri + R"("}])");
  if (!from.empty()) {
    const std::size_t at = json.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) json.replace(at, from.size(), to);
  }
  return json;
}

Result<LoadedMesh> load_gltf(const std::string& text, const LoadOptions& options = {}) {
  return load_mesh_bytes(bytes_of(text), MeshFormat::kGltf, options);
}

void expect_error(const Result<LoadedMesh>& r, StatusCode code, const std::string& part) {
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code(), code) << r.error().to_string();
  EXPECT_NE(r.error().message().find(part), std::string::npos) << r.error().message();
}

// A temporary folder, removed at the end of the test.
struct Folder {
  std::filesystem::path path = std::filesystem::temp_directory_path() /
                               ("tensepose-gltf-" + std::to_string(std::random_device{}()));
  Folder() { std::filesystem::create_directories(path); }
  ~Folder() { std::filesystem::remove_all(path); }
};

TEST(GltfText, TheSameContentAsGlbGivesTheSameMesh) {
  const Result<LoadedMesh> glb = load_mesh_bytes(
      test::make_glb(test::tetrahedron_json(), test::tetrahedron_bin()), MeshFormat::kGlb);
  const Result<LoadedMesh> gltf = load_gltf(tetrahedron_gltf());
  ASSERT_TRUE(glb) << glb.error().to_string();
  ASSERT_TRUE(gltf) << gltf.error().to_string();
  EXPECT_EQ(gltf->mesh.positions, glb->mesh.positions);  // float32 values copied: exact
  EXPECT_EQ(gltf->mesh.faces, glb->mesh.faces);
  EXPECT_EQ(gltf->mesh.num_faces(), 4);
}

// Vertex 3 is unreferenced and the vertices are listed in no face order: a reader that renumbers
// by first reference or drops unused vertices fails. Coordinates are float32-exact.
TEST(GltfText, OurWriterRoundTripsInOrderAndAgreesWithOurGlb) {
  Mesh mesh;
  mesh.positions.resize(5, 3);
  mesh.positions << 0, 0, 0.5, 1.25, 0, 0, 0, -1, 0, 9, 9, 9, 0.125, 0.25, -0.75;
  mesh.faces.resize(4, 3);
  mesh.faces << 0, 2, 1, 0, 1, 4, 0, 4, 2, 1, 2, 4;
  const Result<Bytes> text = save_mesh_bytes(mesh, mesh.positions, MeshFormat::kGltf);
  const Result<Bytes> binary = save_mesh_bytes(mesh, mesh.positions, MeshFormat::kGlb);
  ASSERT_TRUE(text) << text.error().to_string();
  ASSERT_TRUE(binary) << binary.error().to_string();
  const Result<LoadedMesh> from_text = load_mesh_bytes(*text, MeshFormat::kGltf);
  const Result<LoadedMesh> from_binary = load_mesh_bytes(*binary, MeshFormat::kGlb);
  ASSERT_TRUE(from_text) << from_text.error().to_string();
  ASSERT_TRUE(from_binary) << from_binary.error().to_string();
  EXPECT_EQ(from_text->mesh.positions, mesh.positions);
  EXPECT_EQ(from_text->mesh.faces, mesh.faces);
  EXPECT_EQ(from_text->report.unreferenced_vertices, 1);
  EXPECT_EQ(from_text->mesh.positions, from_binary->mesh.positions);
  EXPECT_EQ(from_text->mesh.faces, from_binary->mesh.faces);
}

TEST(GltfText, AFileIsWrittenAloneAndReadBack) {
  const Folder folder;
  Mesh mesh;
  mesh.positions.resize(4, 3);
  mesh.positions << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1;
  mesh.faces.resize(4, 3);
  mesh.faces << 0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3;
  const std::string path = (folder.path / "tetra.gltf").string();
  ASSERT_TRUE(save_mesh_file(path, mesh, mesh.positions).is_ok());
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(folder.path),
                          std::filesystem::directory_iterator()),
            1)
      << "the .gltf needs a file beside it";
  const Result<LoadedMesh> loaded = load_mesh_file(path);
  ASSERT_TRUE(loaded) << loaded.error().to_string();
  EXPECT_EQ(loaded->mesh.positions, mesh.positions);
  EXPECT_EQ(loaded->mesh.faces, mesh.faces);
}

TEST(GltfText, BadBase64AndLyingLengthsAreParseErrors) {
  const std::string good = common::base64_encode(test::tetrahedron_bin());
  expect_error(load_gltf(tetrahedron_gltf(good, "@@@@" + good.substr(4))), StatusCode::kParseError,
               "not valid base64");
  expect_error(load_gltf(tetrahedron_gltf(good, good.substr(0, good.size() - 1))),
               StatusCode::kParseError, "not valid base64");
  expect_error(load_gltf(tetrahedron_gltf(R"("byteLength":72)", R"("byteLength":96)")),
               StatusCode::kParseError, "holds 72 bytes, not its byteLength 96");
  expect_error(load_gltf(tetrahedron_gltf(R"("byteOffset":24,"byteLength":48)",
                                          R"("byteOffset":24,"byteLength":4800)")),
               StatusCode::kParseError, "bufferView 1 lies outside buffer 0");
  expect_error(load_gltf(tetrahedron_gltf(R"("count":4,)", R"("count":4000000000,)")),
               StatusCode::kParseError, "accessor 1");
  expect_error(load_gltf("[]"), StatusCode::kParseError, "not a JSON object");
  expect_error(load_gltf("{\"asset\":"), StatusCode::kParseError, "glTF JSON");
}

// A .gltf naming a file (beside it, above it, absolute) is refused even when the file exists:
// nothing but the .gltf is ever read.
TEST(GltfText, AUriNamingAFileIsRefusedAndNothingIsRead) {
  const Folder folder;
  const Bytes bin = test::tetrahedron_bin();
  std::ofstream(folder.path / "tetra.bin", std::ios::binary)
      .write(reinterpret_cast<const char*>(bin.data()), static_cast<std::streamsize>(bin.size()));
  const std::string good = kDataUri + common::base64_encode(bin);
  for (const std::string uri : {"tetra.bin", "../tetra.bin", "/etc/passwd", "file:///etc/passwd"}) {
    const std::string path = (folder.path / "named.gltf").string();
    std::ofstream(path) << tetrahedron_gltf(good, uri);
    expect_error(load_mesh_file(path), StatusCode::kUnsupported, "refers to an external file");
  }
}

TEST(GltfText, ADocumentThatWouldBuildAHugeMeshIsRefusedBeforeBuilding) {
  std::string roots = "0";
  for (int i = 0; i < 999; ++i) roots += ",0";  // the mesh placed 1000 times: 4000 triangles
  LoadOptions options;
  options.max_faces = 1000;
  expect_error(load_gltf(tetrahedron_gltf(R"("scenes":[{"nodes":[0]}])",
                                          R"("scenes":[{"nodes":[)" + roots + "]}]"),
                         options),
               StatusCode::kLimitExceeded, "4000 triangles");
}

}  // namespace
}  // namespace tp
