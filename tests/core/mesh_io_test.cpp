// Tests of mesh loading and saving: round trips per format with the vertex order kept, every
// refusal with its StatusCode, every repair with its count (the shared real meshes in
// mesh_io_shared_meshes_test.cpp, fuzzing regressions in mesh_io_regressions_test.cpp).
#include "tensepose/core/mesh_io.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include "tensepose/core/mesh_topology.h"

namespace tp {
namespace {

using Bytes = std::vector<std::uint8_t>;

Bytes bytes_of(const std::string& text) { return Bytes(text.begin(), text.end()); }

Result<LoadedMesh> load_text(const std::string& text, MeshFormat format,
                             const LoadOptions& options = {}) {
  return load_mesh_bytes(bytes_of(text), format, options);
}

// Octahedron with coordinates exactly representable in float32 (multiples of 1/8), so every
// format, float32 ones included, must give the positions back bit for bit. The vertices are
// listed in an order unrelated to the faces and vertex 3 is unreferenced: a reader that renumbers
// by first reference or drops unused vertices fails the comparison.
Mesh scrambled_octahedron() {
  Mesh m;
  m.positions.resize(7, 3);
  m.positions << 0, 0, -1.5,  // 0: bottom
      0.125, 1, 0,            // 1: +y
      1, 0, 0.25,             // 2: +x
      7, 7, 7,                // 3: unreferenced
      0, 0, 1.5,              // 4: top
      -1, 0, -0.375,          // 5: -x
      0, -1, 0.5;             // 6: -y
  m.faces.resize(8, 3);
  m.faces << 4, 2, 1, 4, 1, 5, 4, 5, 6, 4, 6, 2, 0, 1, 2, 0, 5, 1, 0, 6, 5, 0, 2, 6;
  return m;
}

// The same octahedron renumbered so that vertices are first referenced in order 0, 1, 2, ...
// and every vertex is used: the order that STL files can express (see mesh_io.h).
Mesh first_reference_octahedron() {
  const Mesh s = scrambled_octahedron();
  std::vector<int> new_index(7, -1);
  std::vector<int> old_of_new;
  Mesh m;
  m.faces.resize(8, 3);
  for (int f = 0; f < 8; ++f) {
    for (int k = 0; k < 3; ++k) {
      const int old = s.faces(f, k);
      if (new_index[old] < 0) {
        new_index[old] = static_cast<int>(old_of_new.size());
        old_of_new.push_back(old);
      }
      m.faces(f, k) = new_index[old];
    }
  }
  m.positions.resize(static_cast<Eigen::Index>(old_of_new.size()), 3);
  for (std::size_t i = 0; i < old_of_new.size(); ++i) {
    m.positions.row(static_cast<Eigen::Index>(i)) = s.positions.row(old_of_new[i]);
  }
  return m;
}

void expect_same_mesh(const Mesh& expected, const Mesh& actual, const char* format) {
  ASSERT_EQ(actual.num_vertices(), expected.num_vertices()) << format;
  ASSERT_EQ(actual.num_faces(), expected.num_faces()) << format;
  for (Eigen::Index v = 0; v < expected.num_vertices(); ++v) {
    EXPECT_EQ(actual.positions.row(v), expected.positions.row(v)) << format << " vertex " << v;
  }
  EXPECT_EQ(actual.faces, expected.faces) << format;
}

Result<LoadedMesh> round_trip(const Mesh& mesh, MeshFormat format) {
  const Result<Bytes> bytes = save_mesh_bytes(mesh, mesh.positions, format);
  if (!bytes) return bytes.error();
  return load_mesh_bytes(*bytes, format);
}

TEST(MeshIo, KeepsInputVertexOrderForEveryFormat) {
  const Mesh mesh = scrambled_octahedron();
  for (const MeshFormat format : {MeshFormat::kObj, MeshFormat::kOff, MeshFormat::kPly,
                                  MeshFormat::kDrc, MeshFormat::kGlb, MeshFormat::kGltf}) {
    const Result<LoadedMesh> loaded = round_trip(mesh, format);
    ASSERT_TRUE(loaded) << mesh_format_name(format) << ": " << loaded.error().to_string();
    expect_same_mesh(mesh, loaded->mesh, mesh_format_name(format));
    EXPECT_EQ(loaded->report.unreferenced_vertices, 1) << mesh_format_name(format);
    EXPECT_EQ(loaded->report.components, 1);
    EXPECT_EQ(loaded->report.boundary_edges, 0);
  }
  // STL has no vertex list (vertices in order of first reference): a mesh numbered by first
  // reference, every vertex used, comes back as it was.
  const Mesh ordered = first_reference_octahedron();
  const Result<LoadedMesh> loaded = round_trip(ordered, MeshFormat::kStl);
  ASSERT_TRUE(loaded) << loaded.error().to_string();
  expect_same_mesh(ordered, loaded->mesh, "stl");
}

TEST(MeshIo, StlNumbersVerticesInOrderOfFirstReference) {
  const Result<LoadedMesh> loaded = round_trip(scrambled_octahedron(), MeshFormat::kStl);
  ASSERT_TRUE(loaded) << loaded.error().to_string();
  expect_same_mesh(first_reference_octahedron(), loaded->mesh, "stl");
}

TEST(MeshIo, TextFormatsRoundTripToFloatPrecision) {
  Mesh mesh = scrambled_octahedron();
  mesh.positions(2, 0) = 0.1;  // not representable in float32
  mesh.positions(5, 2) = 1.0 / 3.0;
  for (const MeshFormat format : {MeshFormat::kObj, MeshFormat::kOff}) {
    const Result<LoadedMesh> loaded = round_trip(mesh, format);
    ASSERT_TRUE(loaded) << loaded.error().to_string();
    // OpenMesh parses text coordinates into float32: exact after rounding to float.
    const Positions expected = mesh.positions.cast<float>().cast<double>();
    EXPECT_EQ(loaded->mesh.positions, expected) << mesh_format_name(format);
  }
}

TEST(MeshIo, SavesAndLoadsFilesOfEveryFormat) {
  const Mesh mesh = first_reference_octahedron();
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("tensepose_mesh_io_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  for (const char* name : {"obj", "off", "ply", "stl", "drc", "glb", "gltf"}) {
    const std::string path = (dir / (std::string("octahedron.") + name)).string();
    ASSERT_TRUE(save_mesh_file(path, mesh, mesh.positions)) << path;
    const Result<LoadedMesh> loaded = load_mesh_file(path);
    ASSERT_TRUE(loaded) << loaded.error().to_string();
    expect_same_mesh(mesh, loaded->mesh, name);
  }
  std::filesystem::remove_all(dir);
}

TEST(MeshIo, SaveWritesTheGivenPositions) {
  const Mesh mesh = scrambled_octahedron();
  const Positions moved = mesh.positions.array() + 0.5;
  const Result<Bytes> bytes = save_mesh_bytes(mesh, moved, MeshFormat::kOff);
  ASSERT_TRUE(bytes);
  const Result<LoadedMesh> loaded = load_mesh_bytes(*bytes, MeshFormat::kOff);
  ASSERT_TRUE(loaded);
  EXPECT_EQ(loaded->mesh.positions, moved);
  EXPECT_EQ(save_mesh_bytes(mesh, moved.topRows(3), MeshFormat::kOff).error().code(),
            StatusCode::kInvalidArgument);
}

TEST(MeshIo, FormatNamesAreCaseInsensitiveAndUnknownOnesUnsupported) {
  EXPECT_EQ(*mesh_format_from_name("PLY"), MeshFormat::kPly);
  EXPECT_EQ(*mesh_format_from_path("/a.b/Model.GLB"), MeshFormat::kGlb);
  EXPECT_EQ(mesh_format_from_name("fbx").error().code(), StatusCode::kUnsupported);
  EXPECT_EQ(mesh_format_from_path("/a.b/model").error().code(), StatusCode::kUnsupported);
  EXPECT_EQ(load_mesh_file("/tmp/mesh.fbx").error().code(), StatusCode::kUnsupported);
  EXPECT_STREQ(mesh_format_name(MeshFormat::kGltf), "gltf");
}

TEST(MeshIo, MissingFileIsNotFound) {
  const Result<LoadedMesh> r = load_mesh_file("/nonexistent/dir/mesh.obj");
  EXPECT_EQ(r.error().code(), StatusCode::kNotFound);
  EXPECT_NE(r.error().message().find("/nonexistent/dir/mesh.obj"), std::string::npos);
}

constexpr MeshFormat kByteFormats[] = {MeshFormat::kObj, MeshFormat::kOff, MeshFormat::kPly,
                                       MeshFormat::kStl, MeshFormat::kDrc, MeshFormat::kGlb};

TEST(MeshIo, EmptyDataIsAParseErrorForEveryFormat) {
  for (const MeshFormat format : kByteFormats) {
    const Result<LoadedMesh> r = load_mesh_bytes({}, format);
    EXPECT_EQ(r.error().code(), StatusCode::kParseError) << mesh_format_name(format);
    EXPECT_FALSE(r.error().message().empty());
  }
}

TEST(MeshIo, GarbageBytesAreAParseErrorForEveryFormat) {
  std::mt19937 rng(42);
  Bytes garbage(4096);
  for (auto& b : garbage) b = static_cast<std::uint8_t>(rng());
  for (const MeshFormat format : kByteFormats) {
    const Result<LoadedMesh> r = load_mesh_bytes(garbage, format);
    EXPECT_EQ(r.error().code(), StatusCode::kParseError)
        << mesh_format_name(format) << ": " << r.error().to_string();
  }
}

TEST(MeshIo, TruncatedBinaryFilesAreAParseError) {
  const Mesh mesh = scrambled_octahedron();
  for (const MeshFormat format :
       {MeshFormat::kPly, MeshFormat::kStl, MeshFormat::kDrc, MeshFormat::kGlb}) {
    Bytes bytes = *save_mesh_bytes(mesh, mesh.positions, format);
    for (const std::size_t keep : {bytes.size() / 2, bytes.size() - 7}) {
      const Bytes cut(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(keep));
      const Result<LoadedMesh> r = load_mesh_bytes(cut, format);
      EXPECT_EQ(r.error().code(), StatusCode::kParseError)
          << mesh_format_name(format) << " cut to " << keep << ": " << r.error().to_string();
    }
  }
}

TEST(MeshIo, TruncatedTextFilesAreAParseError) {
  const std::string off = "OFF\n4 2 0\n0 0 0\n1 0 0\n0 1 0\n1 1 0\n3 0 1 2\n";  // one face short
  EXPECT_EQ(load_text(off, MeshFormat::kOff).error().code(), StatusCode::kParseError);
}

// The OFF header and elements are read as one token stream (off_check.cpp): the counts are the
// tokens after the keyword however much blank space comes between, as OpenMesh's >> reads them.
TEST(MeshIo, OffCountsAfterLongBlankSpaceAreRead) {
  const std::string tetra = "0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
  const Result<LoadedMesh> r =
      load_text("OFF" + std::string(300, ' ') + "\n\n4 4 0\n" + tetra, MeshFormat::kOff);
  ASSERT_TRUE(r.is_ok()) << r.error().to_string();
  EXPECT_EQ(r->mesh.num_vertices(), 4);
  EXPECT_EQ(r->mesh.num_faces(), 4);
}

// OpenMesh reads an ASCII OFF token by token; files whose lines say something else than what it
// would read are refused before it runs, with what is wrong.
TEST(MeshIo, OffLaidOutUnlikeItsReaderWouldReadItIsRefused) {
  const std::string tetra = "0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
  ASSERT_TRUE(load_text("OFF\n4 4 0\n" + tetra, MeshFormat::kOff));
  const auto message = [](const std::string& off) {
    const Result<LoadedMesh> r = load_text(off, MeshFormat::kOff);
    EXPECT_EQ(r.error().code(), StatusCode::kParseError) << r.error().to_string();
    return r.error().message();
  };
  EXPECT_NE(message("OFF 4 4 0\n" + tetra).find("own line"), std::string::npos);
  EXPECT_NE(message("OFF\n4 4\n" + tetra).find("three counts"), std::string::npos);
  // OpenMesh discards exactly the first line and knows no comments.
  EXPECT_NE(message("\nOFF\n4 4 0\n" + tetra).find("first line"), std::string::npos);
  EXPECT_NE(message("OFF\n# by hand\n4 4 0\n" + tetra).find("counts"), std::string::npos);
  EXPECT_NE(message("OFF\n4 4 0\n0 0 x\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n"
                    "3 1 2 3\n")
                .find("vertex 0"),
            std::string::npos);
  // A colour after the corners: OpenMesh would read 255 as the next face's corner count.
  const std::string coloured =
      "0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1 255 0 0\n3 0 1 3 255 0 0\n"
      "3 0 3 2 255 0 0\n3 1 2 3 255 0 0\n";
  EXPECT_NE(message("COFF\n4 4 0\n" + coloured).find("face colours"), std::string::npos);
}

// OpenMesh reads PLY data value by value: a record that does not match the header (here a
// coordinate glued to the next line's list count) would shift every later record.
TEST(MeshIo, PlyRecordsThatDoNotMatchTheHeaderAreRefused) {
  const std::string header =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
  ASSERT_TRUE(load_text(header + "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", MeshFormat::kPly));
  for (const std::string body : {"0 0 0\n1 0 0\n0 1 0-3 0 1 2\n", "0 0 0\n1 0 0\n0 1 0\n3 0 1\n",
                                 "0 0 0\n1 0 0 7\n0 1 0\n3 0 1 2\n", "0 0 0\n1 0 0\n0 1 0\n"}) {
    const Result<LoadedMesh> r = load_text(header + body, MeshFormat::kPly);
    EXPECT_EQ(r.error().code(), StatusCode::kParseError) << body << r.error().to_string();
  }
}

TEST(MeshIo, PlyHeaderEndsOnlyAtAnEndHeaderLine) {
  const std::string body = "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  const std::string header =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list uchar int ";
  ASSERT_TRUE(load_text(header + "vertex_indices\nend_header\n" + body, MeshFormat::kPly));
  const Result<LoadedMesh> r =
      load_text(header + "vertex_inend_header\nend_header\n" + body, MeshFormat::kPly);
  EXPECT_EQ(r.error().code(), StatusCode::kParseError) << r.error().to_string();
}

TEST(MeshIo, OutOfRangeIndexIsRefusedWithTheFace) {
  const std::string off = "OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 0 2 7\n";
  const Result<LoadedMesh> r = load_text(off, MeshFormat::kOff);
  EXPECT_EQ(r.error().code(), StatusCode::kInvalidArgument) << r.error().to_string();
  EXPECT_NE(r.error().message().find("vertex 7"), std::string::npos) << r.error().message();
  const std::string obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n";
  EXPECT_EQ(load_text(obj, MeshFormat::kObj).error().code(), StatusCode::kInvalidArgument);
}

TEST(MeshIo, NonFiniteCoordinateIsRefusedWithTheVertex) {
  const std::string obj = "v 0 0 0\nv 1 nan 0\nv 0 1 0\nf 1 2 3\n";
  const Result<LoadedMesh> r = load_text(obj, MeshFormat::kObj);
  EXPECT_EQ(r.error().code(), StatusCode::kInvalidArgument) << r.error().to_string();
  EXPECT_NE(r.error().message().find("vertex 1"), std::string::npos) << r.error().message();
  const std::string off = "OFF\n3 1 0\n0 0 0\n1 0 inf\n0 1 0\n3 0 1 2\n";
  EXPECT_EQ(load_text(off, MeshFormat::kOff).error().code(), StatusCode::kInvalidArgument);
}

TEST(MeshIo, MeshWithoutFacesIsRefused) {
  const Result<LoadedMesh> r = load_text("v 0 0 0\nv 1 0 0\nv 0 1 0\n", MeshFormat::kObj);
  EXPECT_EQ(r.error().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(r.error().message().find("no faces"), std::string::npos);
  EXPECT_EQ(load_text("OFF\n0 0 0\n", MeshFormat::kOff).error().code(), StatusCode::kParseError);
}

TEST(MeshIo, MoreFacesThanTheLimitIsLimitExceeded) {
  const Mesh mesh = scrambled_octahedron();
  LoadOptions options;
  options.max_faces = 7;
  for (const MeshFormat format : {MeshFormat::kOff, MeshFormat::kDrc}) {
    const Result<LoadedMesh> r =
        load_mesh_bytes(*save_mesh_bytes(mesh, mesh.positions, format), format, options);
    EXPECT_EQ(r.error().code(), StatusCode::kLimitExceeded) << r.error().to_string();
  }
  options.max_faces = 8;
  EXPECT_TRUE(load_mesh_bytes(*save_mesh_bytes(mesh, mesh.positions, MeshFormat::kOff),
                              MeshFormat::kOff, options));
}

TEST(MeshIo, PolygonsAreFanTriangulatedAndCounted) {
  // A quad and a pentagon sharing the edge (1, 2).
  const std::string obj =
      "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\nv 3 0.5 0\nv 2 1.5 0\n"
      "f 1 2 3 4\nf 2 5 6 7 3\n";
  const Result<LoadedMesh> r = load_text(obj, MeshFormat::kObj);
  ASSERT_TRUE(r) << r.error().to_string();
  EXPECT_EQ(r->report.triangulated_polygons, 2);
  EXPECT_EQ(r->report.input_faces, 5);
  EXPECT_EQ(r->mesh.num_faces(), 5);
  EXPECT_EQ(r->mesh.faces.row(0), Eigen::RowVector3i(0, 1, 2));
  EXPECT_EQ(r->mesh.faces.row(1), Eigen::RowVector3i(0, 2, 3));
  EXPECT_EQ(r->report.boundary_edges, 7);
  EXPECT_FALSE(r->report.notes.empty());
}

TEST(MeshIo, DegenerateAndDuplicateFacesAreRemovedAndCounted) {
  const std::string off =
      "OFF\n5 6 0\n0 0 0\n1 0 0\n0 1 0\n2 0 0\n1 1 1\n"
      "3 0 1 2\n"   // kept
      "3 0 1 1\n"   // repeated corner
      "3 0 1 3\n"   // zero area: 0, 1, 3 are collinear
      "3 1 2 0\n"   // duplicate of face 0 (rotated)
      "3 2 1 0\n"   // duplicate of face 0 (flipped)
      "3 1 4 2\n";  // kept
  const Result<LoadedMesh> r = load_text(off, MeshFormat::kOff);
  ASSERT_TRUE(r) << r.error().to_string();
  EXPECT_EQ(r->report.degenerate_faces_removed, 2);
  EXPECT_EQ(r->report.duplicate_faces_removed, 2);
  EXPECT_EQ(r->mesh.num_faces(), 2);
  EXPECT_EQ(r->report.unreferenced_vertices, 1);  // vertex 3 only appeared in a removed face
  EXPECT_EQ(r->mesh.num_vertices(), 5);
}

// Two tetrahedra sharing only vertex 0: vertex 0 has two fans of faces.
TEST(MeshIo, NonManifoldVertexIsSplitWithTheCopyAppended) {
  const std::string off =
      "OFF\n7 8 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n-1 0 0\n0 -1 0\n0 0 -1\n"
      "3 0 2 1\n3 0 1 3\n3 1 2 3\n3 0 3 2\n"
      "3 0 4 5\n3 0 6 4\n3 4 6 5\n3 0 5 6\n";
  const Result<LoadedMesh> r = load_text(off, MeshFormat::kOff);
  ASSERT_TRUE(r) << r.error().to_string();
  EXPECT_EQ(r->report.nonmanifold_vertices_split, 1);
  ASSERT_EQ(r->mesh.num_vertices(), 8);
  EXPECT_EQ(r->mesh.positions.row(7), r->mesh.positions.row(0));
  EXPECT_EQ(r->mesh.faces(0, 0), 0);  // the first fan keeps the input vertex
  EXPECT_EQ(r->mesh.faces(4, 0), 7);  // the second gets the copy
  EXPECT_EQ(r->report.components, 2);
  EXPECT_EQ(r->report.boundary_edges, 0);
}

// Three triangles on the edge (0, 1): the edge is cut, giving three separate flaps.
TEST(MeshIo, NonManifoldEdgeIsCutOpen) {
  const std::string off =
      "OFF\n5 3 0\n0 0 0\n1 0 0\n0.5 1 0\n0.5 -1 0\n0.5 0 1\n"
      "3 0 1 2\n3 1 0 3\n3 0 1 4\n";
  const Result<LoadedMesh> r = load_text(off, MeshFormat::kOff);
  ASSERT_TRUE(r) << r.error().to_string();
  EXPECT_EQ(r->report.nonmanifold_vertices_split, 4);  // 0 and 1 get two copies each
  EXPECT_EQ(r->mesh.num_vertices(), 9);
  EXPECT_EQ(r->report.components, 3);
  EXPECT_EQ(r->report.boundary_edges, 9);
  const MeshTopology topo = build_topology(r->mesh);
  for (std::size_t v = 0; v < 5; ++v) EXPECT_GE(topo.component[v], 0);
}

TEST(MeshIo, GlbWithExternalFileIsRefused) {
  const std::string json =
      R"({"asset":{"version":"2.0"},"buffers":[{"byteLength":12,"u\u0072i":"../../etc/passwd"}]})";
  std::string padded = json;
  while (padded.size() % 4 != 0) padded.push_back(' ');
  Bytes glb;
  const auto put_u32 = [&glb](std::uint32_t x) {
    for (int i = 0; i < 4; ++i) glb.push_back(static_cast<std::uint8_t>(x >> (8 * i)));
  };
  glb.insert(glb.end(), {'g', 'l', 'T', 'F'});
  put_u32(2);
  put_u32(static_cast<std::uint32_t>(20 + padded.size()));
  put_u32(static_cast<std::uint32_t>(padded.size()));
  put_u32(0x4E4F534A);
  glb.insert(glb.end(), padded.begin(), padded.end());
  const Result<LoadedMesh> r = load_mesh_bytes(glb, MeshFormat::kGlb);
  EXPECT_EQ(r.error().code(), StatusCode::kUnsupported) << r.error().to_string();
}

TEST(MeshIo, SharedMeshesKeepTheirVertexOrderThroughEveryOrderedFormat) {
  const std::filesystem::path path =
      std::filesystem::path(TENSEPOSE_SHARED_MESHES) / "hand_surface.obj";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no shared mesh " << path;
  const Result<LoadedMesh> original = load_mesh_file(path.string());
  ASSERT_TRUE(original) << original.error().to_string();
  const Mesh& mesh = original->mesh;
  for (const MeshFormat format : {MeshFormat::kObj, MeshFormat::kOff, MeshFormat::kPly,
                                  MeshFormat::kDrc, MeshFormat::kGlb, MeshFormat::kGltf}) {
    const Result<LoadedMesh> loaded = round_trip(mesh, format);
    ASSERT_TRUE(loaded) << loaded.error().to_string();
    ASSERT_EQ(loaded->mesh.num_vertices(), mesh.num_vertices());
    EXPECT_EQ(loaded->mesh.faces, mesh.faces) << mesh_format_name(format);
    // PLY and DRC store float32: 1e-6 of the coordinate magnitude covers one float rounding.
    const double scale = mesh.positions.cwiseAbs().maxCoeff();
    EXPECT_LE((loaded->mesh.positions - mesh.positions).cwiseAbs().maxCoeff(), 1e-6 * scale)
        << mesh_format_name(format);
  }
}

}  // namespace
}  // namespace tp
