// Where region borders fall between a joint with a large seed ball and one with a small one
// (paper 3.3.1, Eqns. 3.1-3.2; seed_regions.h, region_growth.h), on a generated tube:
//
//  - seed reach: no vertex is a seed of a joint more than 1.5x as far from it as its nearest
//    joint, even when that joint's seed ball (alpha_i r_i) reaches past the other joint;
//  - growth from the joint: a large seed ball gives its joint no head start, so the border
//    between two regions lies near the midpoint of the joints, not midway between the seed
//    regions' borders.
//
// A large seed ball stands for the joint of a thick body next to a thin limb (issue 9: the
// creature's chest and pelvis would take the top of each leg); here it is made with alpha.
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
    EXPECT_TRUE(r.is_ok()) << r.status().to_string();
    joints[0].alpha = ball / r->seed_radius[0];
    r = compute_weights(mesh, topology, joints, x1 - x0, o);
    EXPECT_TRUE(r.is_ok()) << r.status().to_string();
    result = std::move(r).value();
  }

  double distance(std::int32_t v, std::size_t joint) const {
    return (Eigen::Vector3d(mesh.positions.row(v)) - joints[joint].position).norm();
  }
};

TEST(WeightsRegionBorders, NoSeedVertexIsMoreThanOneAndAHalfTimesFartherThanItsNearestJoint) {
  // Joint 0's seed ball (radius 3) reaches 1.5 past joint 1.
  const TwoJointTube tube(6.0, 1.0, 2.5, 3.0);
  const WeightResult& r = tube.result;
  std::int64_t reached_past = 0;
  for (std::int32_t v = 0; v < tube.mesh.num_vertices(); ++v) {
    const double d0 = tube.distance(v, 0), d1 = tube.distance(v, 1);
    if (d0 < 3.0 && d0 > 1.5 * d1) ++reached_past;
    if (r.seed_region[v] == 0) {
      EXPECT_LE(d0, 1.5 * d1) << "vertex " << v;
    }
    if (r.seed_region[v] == 1) {
      EXPECT_LE(d1, 1.5 * d0) << "vertex " << v;
    }
  }
  EXPECT_GT(reached_past, 100) << "the seed ball must reach where joint 1 is 1.5x nearer";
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
