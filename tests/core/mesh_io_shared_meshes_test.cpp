// The shared real meshes (../shared/meshes, MANIFEST.md) load with the counts their manifest
// gives, and the repairs a real file needs are the ones expected. Skipped without the folder.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "tensepose/core/mesh_io.h"
#include "tensepose/core/mesh_topology.h"

namespace tp {
namespace {

struct SharedMesh {
  const char* file;
  std::int64_t vertices;
  std::int64_t faces;
  std::int32_t components;
  std::int64_t boundary_edges;
  std::int64_t unreferenced;
};

// Counts from /work/shared/meshes/MANIFEST.md.
constexpr SharedMesh kSharedMeshes[] = {
    {"fox.ply", 313, 622, 1, 0, 0},         {"decimated-knight.off", 502, 1000, 1, 0, 0},
    {"cow.off", 2762, 5520, 1, 0, 0},       {"spot.obj", 2930, 5856, 1, 0, 0},
    {"fertility.off", 4494, 9000, 1, 0, 0}, {"cylinder.off", 4802, 9600, 1, 0, 0},
    {"cactus.off", 5261, 10518, 1, 0, 0},   {"bar.off", 6084, 12106, 1, 60, 0},
    {"arm.obj", 8311, 16618, 1, 0, 0},      {"hand_surface.obj", 7234, 9556, 1, 0, 2454},
    {"horse.ply", 48485, 96966, 1, 0, 0},
};

TEST(MeshIo, LoadsEverySharedMeshWithTheExpectedCounts) {
  const std::filesystem::path dir = TENSEPOSE_SHARED_MESHES;
  if (!std::filesystem::is_directory(dir)) GTEST_SKIP() << "no shared meshes at " << dir;
  for (const SharedMesh& expected : kSharedMeshes) {
    const Result<LoadedMesh> r = load_mesh_file((dir / expected.file).string());
    ASSERT_TRUE(r) << expected.file << ": " << r.error().to_string();
    const LoadReport& report = r->report;
    EXPECT_EQ(report.input_vertices, expected.vertices) << expected.file;
    EXPECT_EQ(r->mesh.num_vertices(), expected.vertices) << expected.file;
    EXPECT_EQ(r->mesh.num_faces(), expected.faces) << expected.file;
    EXPECT_EQ(report.components, expected.components) << expected.file;
    EXPECT_EQ(report.boundary_edges, expected.boundary_edges) << expected.file;
    EXPECT_EQ(report.unreferenced_vertices, expected.unreferenced) << expected.file;
    EXPECT_EQ(report.nonmanifold_vertices_split, 0) << expected.file;
  }
}

TEST(MeshIo, FertilityIsOneClosedComponentOfGenusFour) {
  const std::filesystem::path path =
      std::filesystem::path(TENSEPOSE_SHARED_MESHES) / "fertility.off";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no shared mesh " << path;
  const Result<LoadedMesh> r = load_mesh_file(path.string());
  ASSERT_TRUE(r) << r.error().to_string();
  const MeshTopology topo = build_topology(r->mesh);
  const auto edges = static_cast<std::int64_t>(topo.neighbors.size() / 2);
  const std::int64_t euler = r->mesh.num_vertices() - edges + r->mesh.num_faces();
  EXPECT_EQ(euler, 2 - 2 * 4);
}

TEST(MeshIo, OgreLoadsRepairedWithItsNonManifoldVerticesSplit) {
  const std::filesystem::path path = std::filesystem::path(TENSEPOSE_SHARED_MESHES) / "ogre.obj";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no shared mesh " << path;
  const Result<LoadedMesh> r = load_mesh_file(path.string());
  ASSERT_TRUE(r) << r.error().to_string();
  const LoadReport& report = r->report;
  EXPECT_EQ(report.input_vertices, 62194);
  EXPECT_EQ(report.input_faces, 124008);
  EXPECT_EQ(report.nonmanifold_vertices_split, 3);
  EXPECT_EQ(r->mesh.num_vertices(), 62194 + 3);
  // The manifest's counts (44 components, 236 boundary edges) are of the raw file. Removing its
  // 4 zero-area or repeated-corner faces opens 3 boundary edges each, and splitting the
  // non-manifold vertices detaches one piece that touched the rest only there.
  EXPECT_EQ(report.degenerate_faces_removed, 4);
  EXPECT_EQ(r->mesh.num_faces(), 124008 - 4);
  EXPECT_EQ(report.boundary_edges, 236 + 3 * 4);
  EXPECT_EQ(report.components, 44 + 1);
}

}  // namespace
}  // namespace tp
