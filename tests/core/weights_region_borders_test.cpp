// Where region borders fall between a joint with a large seed ball and one with a small one
// (paper 3.3.1, Eqns. 3.1-3.2; seed_regions.h, region_growth.h), on a generated tube:
//
//  - seed reach: no vertex is a seed of a joint more than 1.5 max(1, alpha_i) times as far from
//    it as its nearest joint, even when that joint's seed ball (alpha_i r_i) reaches past the
//    other joint; a user who raises alpha_i still extends the reach;
//  - growth from the joint: a large seed ball gives its joint no head start, so the border
//    between two regions lies near the midpoint of the joints, not midway between the seed
//    regions' borders.
//
// A large seed ball stands for the joint of a thick body next to a thin limb (issue 9: the
// creature's chest and pelvis would take the top of each leg): a fat tube beside a thin one, or
// a ball made large with alpha.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <limits>
#include <vector>

#include "tensepose/core/mesh_topology.h"
#include "tensepose/core/weights.h"
#include "test_shapes.h"

namespace tp {
namespace {

struct TwoJointTube {
  Mesh mesh;
  MeshTopology topology;
  std::vector<WeightJoint> joints;
  WeightResult result;

  // A tube of radius 0.5 along x (rings 0.1 apart), joints on its axis at x0 and x1; joint 0's
  // seed ball is made `ball` wide with alpha.
  TwoJointTube(double length, double x0, double x1, double ball)
      : mesh(test::make_tube(length, 0.5, static_cast<int>(length * 10) + 1, 32)),
        topology(build_topology(mesh)),
        joints(test::joints_along_x(mesh, 0.5, {x0, x1})) {
    WeightOptions o;
    o.gamma = 0.0;  // the regions themselves
    Result<WeightResult> r = compute_weights(mesh, topology, joints, x1 - x0, o);
    EXPECT_TRUE(r.is_ok()) << r.error().to_string();
    joints[0].alpha = ball / r->seed_radius[0];
    r = compute_weights(mesh, topology, joints, x1 - x0, o);
    EXPECT_TRUE(r.is_ok()) << r.error().to_string();
    result = std::move(r).value();
  }

  double distance(std::int32_t v, std::size_t joint) const {
    return (Eigen::Vector3d(mesh.positions.row(v)) - joints[joint].position).norm();
  }
};

// One tube, fat (radius 2) for x < 3 with its joint at x = 1.5 (r_0 about 2, its seed ball
// reaching x = 3.5), thin (radius 0.5) beyond with its joint at x = 4: the thick body and the thin
// limb. Where the thin part starts, the fat joint's potential is positive while the thin joint is
// about twice as near.
struct BodyAndLimb {
  Mesh mesh = test::make_tube(
      6.0, [](double x) { return x < 2.95 ? 2.0 : 0.5; }, 61, 48);
  MeshTopology topology = build_topology(mesh);
  std::vector<WeightJoint> joints;

  explicit BodyAndLimb(double body_alpha) {
    joints = test::joints_along_x(mesh, 2.0, {1.5});
    const std::vector<WeightJoint> limb = test::joints_along_x(mesh, 0.5, {4.0});
    joints.push_back(limb[0]);
    joints[0].alpha = body_alpha;
  }

  WeightResult regions() const {
    WeightOptions o;
    o.gamma = 0.0;  // the regions themselves
    Result<WeightResult> r = compute_weights(mesh, topology, joints, 2.5, o);
    EXPECT_TRUE(r.is_ok()) << r.error().to_string();
    return r.is_ok() ? std::move(r).value() : WeightResult{};
  }

  // Seed vertices of the body joint that are more than `ratio` times as far from it as from
  // the limb joint; and how many vertices its seed ball (alpha_0 r_0) reaches there at all.
  std::pair<std::int64_t, std::int64_t> body_seeds_past(const WeightResult& r, double ratio) const {
    std::int64_t seeds = 0, reached = 0;
    for (std::int32_t v = 0; v < mesh.num_vertices(); ++v) {
      const Eigen::Vector3d q = mesh.positions.row(v);
      const double d0 = (q - joints[0].position).norm(), d1 = (q - joints[1].position).norm();
      if (d0 <= ratio * d1) continue;
      if (d0 < joints[0].alpha * r.seed_radius[0]) ++reached;
      if (r.seed_region[v] == 0) ++seeds;
    }
    return {seeds, reached};
  }
};

TEST(WeightsRegionBorders, NoSeedVertexIsMoreThanOneAndAHalfTimesFartherThanItsNearestJoint) {
  const BodyAndLimb shape(1.0);
  const WeightResult r = shape.regions();
  ASSERT_EQ(r.seed_radius.size(), 2u);
  const auto [seeds, reached] = shape.body_seeds_past(r, 1.5);
  EXPECT_GT(reached, 50) << "the body's seed ball must reach where the limb's joint is 1.5x nearer";
  EXPECT_EQ(seeds, 0) << "the body joint took seeds at the root of the limb";
}

TEST(WeightsRegionBorders, RaisingAlphaLetsAJointReachPastThatBound) {
  // alpha_0 = 3: the body joint's seeds may reach 4.5x as far as the nearest joint; the user who
  // raised it asked for that (the panel's "how far the seed region reaches from the joint").
  const BodyAndLimb shape(3.0);
  const WeightResult r = shape.regions();
  ASSERT_EQ(r.seed_radius.size(), 2u);
  EXPECT_GT(shape.body_seeds_past(r, 1.5).first, 50);
  EXPECT_EQ(shape.body_seeds_past(r, 4.5).first, 0);
}

TEST(WeightsRegionBorders, ALargeSeedBallGivesItsJointNoHeadStartInTheGrowth) {
  // Joints 6 apart; joint 0's seed ball (radius 2) ends near x = 2.9, joint 1's (its r_1, about
  // the tube's radius) within a ring of x = 7. Midway between the seed regions' borders is
  // about 4.9; the joints' midpoint is 4.
  const TwoJointTube tube(8.0, 1.0, 7.0, 2.0);
  const WeightResult& r = tube.result;
  double last0 = -std::numeric_limits<double>::infinity();
  double first1 = std::numeric_limits<double>::infinity();
  for (std::int32_t v = 0; v < tube.mesh.num_vertices(); ++v) {
    const double x = tube.mesh.positions(v, 0);
    if (r.region[v] == 0) last0 = std::max(last0, x);
    if (r.region[v] == 1) first1 = std::min(first1, x);
  }
  std::printf("[ border   ] region 0 ends at x = %.2f, region 1 starts at x = %.2f\n", last0,
              first1);
  // Growth measures t_i along the surface from seed vertices a tube radius (0.5) or more from
  // their joint's axis point, so the border may miss the midpoint by that radius.
  EXPECT_NEAR(last0, 4.0, 0.5);
  EXPECT_NEAR(first1, 4.0, 0.5);
}

}  // namespace
}  // namespace tp
