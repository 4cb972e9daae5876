// GeodesicSearch: bounded multi-source Dijkstra on the edge graph (geodesic.h).
#include "tensepose/core/geodesic.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <span>
#include <vector>

#include "tensepose/core/mesh_topology.h"
#include "test_shapes.h"

namespace tp {
namespace {

// A path graph 0 - 1 - ... - (n-1) with edge k of length k + 1, built by hand.
MeshTopology path_graph(int n) {
  MeshTopology t;
  t.offsets.push_back(0);
  for (int v = 0; v < n; ++v) {
    if (v > 0) {
      t.neighbors.push_back(v - 1);
      t.edge_length.push_back(v);
    }
    if (v + 1 < n) {
      t.neighbors.push_back(v + 1);
      t.edge_length.push_back(v + 1);
    }
    t.offsets.push_back(static_cast<std::int32_t>(t.neighbors.size()));
  }
  t.vertex_area.assign(n, 1.0);
  t.component.assign(n, 0);
  t.num_components = 1;
  return t;
}

TEST(Geodesic, DistancesAreSumsOfEdgeLengthsAlongTheGraph) {
  const MeshTopology t = path_graph(6);
  GeodesicSearch search(t);
  const std::int32_t source = 0;
  EXPECT_EQ(search.run(std::span(&source, 1), GeodesicSearch::kUnreached), 6);
  for (int v = 0; v < 6; ++v) {
    EXPECT_EQ(search.distance(v), v * (v + 1) / 2.0);  // exact: sums of small integers
  }
}

TEST(Geodesic, BoundedSearchSettlesOnlyVerticesWithinTheRadius) {
  const MeshTopology t = path_graph(6);
  GeodesicSearch search(t);
  const std::int32_t source = 0;
  std::vector<std::int32_t> order;
  const std::int64_t settled = search.run(std::span(&source, 1), 6.0, [&](std::int32_t v, double) {
    order.push_back(v);
    return true;
  });
  EXPECT_EQ(settled, 4);  // distances 0, 1, 3, 6 (radius inclusive); the next is 10
  EXPECT_EQ(order, (std::vector<std::int32_t>{0, 1, 2, 3}));
  EXPECT_EQ(search.distance(4), GeodesicSearch::kUnreached);  // pruned, never pushed
}

TEST(Geodesic, MultiSourceDistanceIsTheMinimumOverSources) {
  const MeshTopology t = path_graph(6);
  GeodesicSearch search(t);
  const std::vector<std::int32_t> sources = {0, 5};
  search.run(sources, GeodesicSearch::kUnreached);
  EXPECT_EQ(search.distance(4), 5.0);  // from 5: edge 4-5 has length 5; from 0 it is 10
  EXPECT_EQ(search.distance(3), 6.0);  // from 0: 1 + 2 + 3 = 6; from 5: 4 + 5 = 9
  EXPECT_EQ(search.distance(5), 0.0);
}

TEST(Geodesic, ScratchIsResetBetweenSearches) {
  const MeshTopology t = path_graph(6);
  GeodesicSearch reused(t);
  const std::int32_t a = 0, b = 5;
  reused.run(std::span(&a, 1), GeodesicSearch::kUnreached);
  reused.run(std::span(&b, 1), 9.0);
  GeodesicSearch fresh(t);
  fresh.run(std::span(&b, 1), 9.0);
  for (int v = 0; v < 6; ++v) {
    EXPECT_EQ(reused.distance(v), fresh.distance(v)) << v;
    EXPECT_EQ(reused.predecessor(v), fresh.predecessor(v)) << v;
  }
}

TEST(Geodesic, VisitorCanStopTheSearchAndPathFollowsPredecessors) {
  const MeshTopology t = path_graph(6);
  GeodesicSearch search(t);
  const std::int32_t source = 1;
  std::int32_t last = -1;
  search.run(std::span(&source, 1), GeodesicSearch::kUnreached, [&](std::int32_t v, double) {
    last = v;
    return v != 4;
  });
  EXPECT_EQ(last, 4);
  EXPECT_EQ(search.path_to(4), (std::vector<std::int32_t>{4, 3, 2, 1}));
  EXPECT_EQ(search.path_to(1), (std::vector<std::int32_t>{1}));  // a source is its own path
}

TEST(Geodesic, SmallSearchOnALargeMeshTouchesOnlyItsBall) {
  // 200 x 100 tube (20,000 vertices), ring spacing ~0.05: a radius-0.12 ball holds a few
  // dozen vertices, and a search must settle only those (cost independent of V).
  const Mesh tube = test::make_tube(10.0, 0.8, 200, 100);
  const MeshTopology t = build_topology(tube);
  GeodesicSearch search(t);
  const std::int32_t source = 10050;
  const std::int64_t settled = search.run(std::span(&source, 1), 0.12);
  EXPECT_GT(settled, 5);
  EXPECT_LT(settled, 60);
}

TEST(Geodesic, GridDistanceApproximatesTheSurfaceDistance) {
  // Along a tube's ring line the edge graph is exact; around the ring it follows the chords.
  const Mesh tube = test::make_tube(4.0, 1.0, 41, 64);
  const MeshTopology t = build_topology(tube);
  GeodesicSearch search(t);
  const std::int32_t source = 0;
  search.run(std::span(&source, 1), GeodesicSearch::kUnreached);
  EXPECT_NEAR(search.distance(40 * 64), 4.0, 1e-12);  // straight ring line, sum of 40 steps
  const double chord = 2.0 * std::sin(std::numbers::pi / 64);
  EXPECT_NEAR(search.distance(32), 32 * chord, 1e-12);  // half way round: 32 chords
}

}  // namespace
}  // namespace tp
