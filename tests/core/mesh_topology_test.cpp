// Tests of build_topology and bounding_box on small meshes whose answers are known by hand.
#include "tensepose/core/mesh_topology.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>

namespace tp {
namespace {

// Unit square split along its diagonal (0,2), plus an unreferenced vertex 4 far away.
Mesh square_with_stray_vertex() {
  Mesh m;
  m.positions.resize(5, 3);
  m.positions << 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 100, 100, 100;
  m.faces.resize(2, 3);
  m.faces << 0, 1, 2, 0, 2, 3;
  return m;
}

// Regular tetrahedron-like closed surface (4 faces, 6 edges, no boundary).
Mesh tetrahedron() {
  Mesh m;
  m.positions.resize(4, 3);
  m.positions << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1;
  m.faces.resize(4, 3);
  m.faces << 0, 2, 1, 0, 1, 3, 1, 2, 3, 0, 3, 2;
  return m;
}

// An n by n grid of unit quads, two triangles each.
Mesh grid(int n) {
  Mesh m;
  m.positions.resize((n + 1) * (n + 1), 3);
  for (int j = 0; j <= n; ++j) {
    for (int i = 0; i <= n; ++i) m.positions.row(j * (n + 1) + i) << i, j, 0;
  }
  m.faces.resize(2 * n * n, 3);
  int f = 0;
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      const int v = j * (n + 1) + i;
      m.faces.row(f++) << v, v + 1, v + n + 2;
      m.faces.row(f++) << v, v + n + 2, v + n + 1;
    }
  }
  return m;
}

TEST(MeshTopology, CsrNeighboursAreSortedWithEuclideanLengths) {
  const MeshTopology t = build_topology(square_with_stray_vertex());
  ASSERT_EQ(t.offsets.size(), 6u);
  EXPECT_EQ(t.degree(0), 3);  // 1, 2, 3
  EXPECT_EQ(t.degree(1), 2);
  EXPECT_EQ(t.degree(4), 0);
  EXPECT_EQ(t.neighbors.size(), 10u);  // 5 undirected edges
  const std::vector<std::int32_t> n0(t.neighbors.begin() + t.offsets[0],
                                     t.neighbors.begin() + t.offsets[1]);
  EXPECT_EQ(n0, (std::vector<std::int32_t>{1, 2, 3}));
  // Exact: sqrt(2) is computed the same way on both sides.
  EXPECT_DOUBLE_EQ(t.edge_length[static_cast<std::size_t>(t.offsets[0]) + 1], std::sqrt(2.0));
  EXPECT_DOUBLE_EQ(t.mean_edge_length, (4.0 + std::sqrt(2.0)) / 5.0);
}

TEST(MeshTopology, AreasComponentsAndBoundaryOfAnOpenSquare) {
  const MeshTopology t = build_topology(square_with_stray_vertex());
  EXPECT_DOUBLE_EQ(t.total_area, 1.0);
  EXPECT_DOUBLE_EQ(t.vertex_area[0], 1.0);  // both triangles
  EXPECT_DOUBLE_EQ(t.vertex_area[1], 0.5);
  EXPECT_DOUBLE_EQ(t.vertex_area[4], 0.0);
  EXPECT_EQ(t.num_components, 1);
  EXPECT_EQ(t.component, (std::vector<std::int32_t>{0, 0, 0, 0, -1}));
  EXPECT_EQ(t.boundary_edges, 4);
}

TEST(MeshTopology, ClosedSurfaceHasNoBoundaryAndSeparatePiecesAreNumberedInVertexOrder) {
  Mesh two = tetrahedron();
  // Second copy shifted by 5, with its vertices listed first so labels follow vertex order.
  Mesh m;
  m.positions.resize(8, 3);
  m.positions.topRows(4) = two.positions.rowwise() + Eigen::RowVector3d(5, 0, 0);
  m.positions.bottomRows(4) = two.positions;
  m.faces.resize(8, 3);
  m.faces.topRows(4) = two.faces.array() + 4;
  m.faces.bottomRows(4) = two.faces;
  const MeshTopology t = build_topology(m);
  EXPECT_EQ(t.boundary_edges, 0);
  EXPECT_EQ(t.num_components, 2);
  EXPECT_EQ(t.component[0], 0);
  EXPECT_EQ(t.component[4], 1);
  EXPECT_EQ(t.neighbors.size(), 24u);  // 2 x 6 edges, both directions
}

TEST(MeshTopology, GridCountsMatchEulerFormula) {
  const int n = 40;
  const MeshTopology t = build_topology(grid(n));
  // Edges of an n x n triangulated grid: 2n(n+1) axis edges + n^2 diagonals.
  EXPECT_EQ(t.neighbors.size(), static_cast<std::size_t>(2 * (2 * n * (n + 1) + n * n)));
  EXPECT_EQ(t.boundary_edges, 4 * n);
  EXPECT_NEAR(t.total_area, n * n, 1e-9);  // sum of 3200 exact halves; 1e-9 covers rounding
}

TEST(MeshTopology, HandlesTwoMillionFacesQuickly) {
  const int n = 1000;  // 2M faces
  const Mesh m = grid(n);
  const auto start = std::chrono::steady_clock::now();
  const MeshTopology t = build_topology(m);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(t.num_components, 1);
  EXPECT_EQ(t.boundary_edges, 4 * n);
  // Not a timing assertion (benchmarks measure speed): logged so a quadratic blow-up is visible.
  RecordProperty("build_topology_2M_faces_seconds", std::to_string(seconds));
}

TEST(BoundingBox, IgnoresUnreferencedVertices) {
  const BoundingBox box = bounding_box(square_with_stray_vertex());
  EXPECT_EQ(box.min, Eigen::Vector3d(0, 0, 0));
  EXPECT_EQ(box.max, Eigen::Vector3d(1, 1, 0));
  EXPECT_DOUBLE_EQ(box.diagonal(), std::sqrt(2.0));
}

TEST(BoundingBox, UsesAllVerticesWhenThereAreNoFaces) {
  Mesh m = square_with_stray_vertex();
  m.faces.resize(0, 3);
  EXPECT_EQ(bounding_box(m).max, Eigen::Vector3d(100, 100, 100));
  EXPECT_EQ(bounding_box(Mesh{}).diagonal(), 0.0);
}

}  // namespace
}  // namespace tp
