// Painted regions (the region brush, weights.h (III)): vertices put into a joint's region by
// hand before the smoothing (Eqn. 3.3) change the weights only within the smoothing radius of
// the painted vertices, and erasing every override gives the automatic weights back.
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "tensepose/core/geodesic.h"
#include "tensepose/core/mesh_topology.h"
#include "tensepose/core/weights.h"
#include "test_shapes.h"

namespace tp {
namespace {

// Tube of length 6, radius 0.5 (1,952 vertices), 6 joints one unit apart (l_s = 1), gamma 0.4:
// the smoothing radius (at most gamma * l_s = 0.4) is small beside the tube, and the smoothing
// is exact per vertex.
struct PaintCase {
  Mesh mesh = test::make_tube(6.0, 0.5, 61, 32);
  MeshTopology topology = build_topology(mesh);
  std::vector<WeightJoint> joints = test::joints_along_x(mesh, 0.5, {0.5, 1.5, 2.5, 3.5, 4.5, 5.5});
  double segment_length = 1.0;
  double gamma = 0.4;

  Result<WeightResult> run(std::vector<std::int32_t> overrides) const {
    WeightOptions options;
    options.gamma = gamma;
    options.region_overrides = std::move(overrides);
    return compute_weights(mesh, topology, joints, segment_length, options);
  }

  // Overrides putting the vertices with x in [x0, x1] and y > 0 into `joint`.
  std::vector<std::int32_t> patch(double x0, double x1, std::int32_t joint) const {
    std::vector<std::int32_t> overrides(static_cast<std::size_t>(mesh.num_vertices()), -1);
    for (std::int32_t v = 0; v < mesh.num_vertices(); ++v) {
      const auto p = mesh.positions.row(v);
      if (p.x() >= x0 && p.x() <= x1 && p.y() > 0.0) overrides[static_cast<std::size_t>(v)] = joint;
    }
    return overrides;
  }
};

bool same_row(const SkinWeights& a, const SkinWeights& b, std::int32_t v) {
  const auto n = a.offsets[v + 1] - a.offsets[v];
  if (n != b.offsets[v + 1] - b.offsets[v]) return false;
  for (std::int32_t k = 0; k < n; ++k) {
    if (a.joint[a.offsets[v] + k] != b.joint[b.offsets[v] + k]) return false;
    if (a.weight[a.offsets[v] + k] != b.weight[b.offsets[v] + k]) return false;
  }
  return true;
}

TEST(PaintedRegions, WeightsChangeOnlyWithinTheSmoothingRadiusOfThePaintedVertices) {
  PaintCase c;
  const WeightResult automatic = c.run({}).value();
  const std::vector<std::int32_t> overrides = c.patch(2.3, 2.7, 4);  // in joint 2's region
  Result<WeightResult> painted = c.run(overrides);
  ASSERT_TRUE(painted.is_ok()) << painted.error().to_string();

  std::vector<std::int32_t> sources;
  for (std::size_t v = 0; v < overrides.size(); ++v) {
    if (overrides[v] < 0) continue;
    sources.push_back(static_cast<std::int32_t>(v));
    EXPECT_EQ(automatic.region[v], 2) << "vertex " << v << " was not in joint 2's region";
    EXPECT_EQ(painted->region[v], 4) << "vertex " << v << " was not painted";
  }
  ASSERT_GT(sources.size(), 20u);
  GeodesicSearch search(c.topology);
  const double radius = c.gamma * c.segment_length;  // no vertex's Gamma(q) is larger
  search.run(sources, radius);
  std::int64_t changed = 0, changed_unpainted = 0;
  for (std::int32_t v = 0; v < c.mesh.num_vertices(); ++v) {
    if (same_row(automatic.weights, painted->weights, v)) continue;
    ++changed;
    if (overrides[static_cast<std::size_t>(v)] < 0) ++changed_unpainted;
    // Exact: a vertex farther than its radius from every painted vertex averages the same
    // regions with the same radius, in the same order, so its row is bit-identical.
    EXPECT_LT(search.distance(v), radius) << "vertex " << v << " changed far from the paint";
    if (automatic.region[v] != painted->region[v]) {
      EXPECT_GE(overrides[static_cast<std::size_t>(v)], 0) << "vertex " << v;
    }
  }
  // The smoothing ran on the edited regions: the blend reaches past the painted vertices.
  EXPECT_GT(changed_unpainted, 0);
  EXPECT_GE(changed, static_cast<std::int64_t>(sources.size()));
}

TEST(PaintedRegions, NoOverrideGivesTheAutomaticWeights) {
  PaintCase c;
  const WeightResult automatic = c.run({}).value();
  const WeightResult erased =
      c.run(std::vector<std::int32_t>(static_cast<std::size_t>(c.mesh.num_vertices()), -1)).value();
  EXPECT_EQ(erased.region, automatic.region);
  for (std::int32_t v = 0; v < c.mesh.num_vertices(); ++v) {
    ASSERT_TRUE(same_row(automatic.weights, erased.weights, v)) << "vertex " << v;
  }
}

TEST(PaintedRegions, AJointPaintedOutOfEveryVertexIsReportedRegionless) {
  PaintCase c;
  const WeightResult automatic = c.run({}).value();
  std::vector<std::int32_t> overrides(automatic.region.size(), -1);
  for (std::size_t v = 0; v < overrides.size(); ++v) {
    if (automatic.region[v] == 5) overrides[v] = 4;
  }
  const WeightResult painted = c.run(overrides).value();
  EXPECT_EQ(painted.regionless_joints, std::vector<std::int32_t>{5});
}

TEST(PaintedRegions, BadOverridesAreRefused) {
  PaintCase c;
  Result<WeightResult> short_list = c.run(std::vector<std::int32_t>(10, -1));
  ASSERT_FALSE(short_list.is_ok());
  EXPECT_EQ(short_list.error().code(), StatusCode::kInvalidArgument);
  std::vector<std::int32_t> unknown(static_cast<std::size_t>(c.mesh.num_vertices()), -1);
  unknown[7] = 6;  // there are joints 0..5
  Result<WeightResult> bad_joint = c.run(unknown);
  ASSERT_FALSE(bad_joint.is_ok());
  EXPECT_EQ(bad_joint.error().code(), StatusCode::kInvalidArgument);
  unknown[7] = -2;
  EXPECT_FALSE(c.run(unknown).is_ok());
}

}  // namespace
}  // namespace tp
