// STGM solver properties on skeletons alone (STGM.md section 6, properties 2-7 at the
// skeleton level): rest equilibrium, rigid invariance, stability under large edits, the
// paper's bending / twisting / pulling examples (Figs. 11-13).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "tensepose/core/stgm_solver.h"

namespace tp {
namespace {

constexpr double kPi = std::numbers::pi;

Skeleton chain(int segments, double spacing = 1.0) {
  Skeleton s;
  for (int i = 0; i <= segments; ++i) {
    Joint j;
    j.name = "j";
    j.name += std::to_string(i);
    j.rest_position = {spacing * i, 0, 0};
    s.joints.push_back(j);
  }
  for (int i = 0; i < segments; ++i) s.segments.push_back({i, i + 1});
  return s;
}

struct Rig {
  std::shared_ptr<const StgmStructure> structure;
  StgmSolver solver;
  StgmState state;
  Pose pose;

  explicit Rig(const Skeleton& s, StgmSolverOptions options = {})
      : structure(std::make_shared<const StgmStructure>(build_stgm(s, 1.0).value())),
        solver(structure, options),
        state(StgmState::rest(*structure)),
        pose(Pose::all_free(s)) {}

  void fix(int joint, const Eigen::Vector3d& p,
           const Eigen::Quaterniond& q = Eigen::Quaterniond::Identity()) {
    pose.targets[static_cast<std::size_t>(joint)] = JointTarget{p, q};
  }
  StgmSolveReport solve() { return solver.solve(state, pose); }
};

// Signed rotation angle of a hub about +x.
double twist_about_x(const Eigen::Quaterniond& q) {
  const Eigen::Vector3d y = q * Eigen::Vector3d::UnitY();
  return std::atan2(y.z(), y.y());
}

TEST(StgmSolver, RestIsAnExactEquilibrium) {
  const Skeleton s = chain(5);
  Rig rig(s);
  rig.fix(0, s.joints[0].rest_position);
  const StgmSolveReport report = rig.solve();
  EXPECT_TRUE(report.converged);
  EXPECT_LT(report.residual, 1e-14);  // nothing moved: rest lengths hold to rounding
  for (std::size_t j = 0; j < s.joints.size(); ++j) {
    EXPECT_LT((rig.state.hub_position[j] - s.joints[j].rest_position).norm(), 1e-14);
  }
}

TEST(StgmSolver, RigidMotionOfTwoFixedJointsMovesTheWholeSkeletonRigidly) {
  Skeleton s = chain(6);
  // A side branch hanging off joint 3, all free.
  s.joints.push_back({"b1", {3.0, 1.0, 0.2}});
  s.joints.push_back({"b2", {3.1, 2.0, 0.5}});
  s.segments.push_back({3, 7});
  s.segments.push_back({7, 8});
  Rig rig(s);
  const Eigen::Quaterniond q(Eigen::AngleAxisd(2.5, Eigen::Vector3d(0.3, -0.5, 0.8).normalized()));
  const Eigen::Vector3d t(7.0, -3.0, 4.0);  // about the skeleton's size in every axis
  for (int j : {1, 5}) rig.fix(j, q * s.joints[static_cast<std::size_t>(j)].rest_position + t, q);
  const StgmSolveReport report = rig.solve();
  EXPECT_TRUE(report.converged);
  for (std::size_t j = 0; j < s.joints.size(); ++j) {
    const Eigen::Vector3d expected = q * s.joints[j].rest_position + t;
    // Zero-energy state: the solver reaches it to near machine precision (1e-9 of l_s).
    EXPECT_LT((rig.state.hub_position[j] - expected).norm(), 1e-9) << "joint " << j;
    EXPECT_LT(rig.state.hub_rotation[j].angularDistance(q), 1e-9) << "joint " << j;
  }
}

TEST(StgmSolver, LargeEditsStayFiniteAndConverge) {
  const Skeleton s = chain(6);
  Rig rig(s);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double size = 6.0;
  for (int trial = 0; trial < 20; ++trial) {
    for (int j : {0, 6}) {
      const Eigen::Vector3d axis = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
      const Eigen::Quaterniond q(Eigen::AngleAxisd(kPi * u(rng), axis));  // up to 180 degrees
      const Eigen::Vector3d move =
          2.0 * size * Eigen::Vector3d(u(rng), u(rng), u(rng)) / std::sqrt(3.0);
      rig.fix(j, s.joints[static_cast<std::size_t>(j)].rest_position + move, q);
    }
    const StgmSolveReport report = rig.solve();
    EXPECT_TRUE(report.converged) << "trial " << trial;
    EXPECT_LE(report.iterations, report.substeps * StgmSolverOptions{}.max_iterations);
    for (const auto& p : rig.state.hub_position) EXPECT_TRUE(p.allFinite());
    for (const auto& p : rig.state.interior) EXPECT_TRUE(p.allFinite());
  }
}

TEST(StgmSolver, ASolveCutShortReportsThatItDidNotConverge) {
  const Skeleton s = chain(6);
  StgmSolverOptions options;
  options.max_iterations = 1;  // one Newton step cannot settle a 90-degree bend
  Rig rig(s, options);
  rig.fix(0, s.joints[0].rest_position);
  rig.fix(6, {3.0, 3.0, 0.0},
          Eigen::Quaterniond(Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitZ())));
  const StgmSolveReport report = rig.solve();
  EXPECT_FALSE(report.converged);
  for (const auto& p : rig.state.hub_position) EXPECT_TRUE(p.allFinite());
}

TEST(StgmSolver, BendingPutsFreeJointsOnASmoothMonotoneCurve) {
  const int n = 6;
  const Skeleton s = chain(n);
  Rig rig(s);
  rig.fix(0, s.joints[0].rest_position);
  rig.fix(n, s.joints[n].rest_position + Eigen::Vector3d(0, 2.0, 0));  // sideways by 1/3 length
  ASSERT_TRUE(rig.solve().converged);
  double previous_x = -1e9, previous_y = -1e9;
  for (int j = 0; j <= n; ++j) {
    const Eigen::Vector3d p = rig.state.hub_position[static_cast<std::size_t>(j)];
    EXPECT_GT(p.x(), previous_x) << "joint " << j;         // still ordered along the bar
    EXPECT_GE(p.y(), previous_y - 1e-9) << "joint " << j;  // deflection grows monotonically
    // Nearly in the bending plane: the tensegrity unit is chiral, so bending couples with a
    // slight twist; it stays below 2% of the deflection.
    EXPECT_NEAR(p.z(), 0.0, 0.02 * 2.0);
    previous_x = p.x();
    previous_y = p.y();
  }
  // Smooth: second differences of the deflection change sign at most once (an S-curve between
  // two clamped ends) and stay bounded.
  for (int j = 1; j < n; ++j) {
    const double d2 = rig.state.hub_position[static_cast<std::size_t>(j + 1)].y() -
                      2 * rig.state.hub_position[static_cast<std::size_t>(j)].y() +
                      rig.state.hub_position[static_cast<std::size_t>(j - 1)].y();
    EXPECT_LT(std::abs(d2), 1.0) << "kink at joint " << j;
  }
}

// A twist of the 6-segment bar: the first joint fixed, the last fixed and turned about the axis
// by the parameter (degrees). 90 degrees is the paper's Fig. 12; at 150 and 180 the bar buckles
// off its axis unless units resist the turn of one hub against the other (stgm_solver.h).
class StgmTwist : public ::testing::TestWithParam<double> {};

TEST_P(StgmTwist, GrowsLinearlyAlongTheBarWhichKeepsItsLengthsAndAxis) {
  const int n = 6;
  const Skeleton s = chain(n);
  Rig rig(s);
  const double total = GetParam() * kPi / 180;
  rig.fix(0, s.joints[0].rest_position);
  rig.fix(n, s.joints[n].rest_position,
          Eigen::Quaterniond(Eigen::AngleAxisd(total, Eigen::Vector3d::UnitX())));
  ASSERT_TRUE(rig.solve().converged);
  for (int j = 1; j <= n; ++j) {
    const auto h = static_cast<std::size_t>(j);
    const Eigen::Vector3d p = rig.state.hub_position[h];
    // STGM.md property 7: every unit keeps its length within 5% (a buckled bar has one unit
    // at 60% and others stretched by 8-17%).
    EXPECT_NEAR((p - rig.state.hub_position[h - 1]).norm(), 1.0, 0.05) << "unit " << j;
    if (j == n) break;
    // On the axis: 1% of l_s is far below a buckled bar's 0.1-0.7 l_s off the axis and far
    // above the solver's tolerance.
    EXPECT_LT(std::hypot(p.y(), p.z()), 0.01) << "joint " << j;
    const double angle = twist_about_x(rig.state.hub_rotation[h]);
    const double linear = total * j / n;
    // STGM.md property 6: within +-10% of the linear profile (of the total twist).
    EXPECT_NEAR(angle, linear, 0.1 * total) << "joint " << j << ": " << angle * 180 / kPi << " deg";
  }
}

INSTANTIATE_TEST_SUITE_P(Degrees, StgmTwist, ::testing::Values(90.0, 150.0, 180.0));

TEST(StgmSolver, PullingStretchesTheSpanAndKeepsAFreeBranchShape) {
  Skeleton s = chain(4);
  s.joints.push_back({"b1", {2.0, 1.0, 0.0}});
  s.joints.push_back({"b2", {2.0, 2.0, 0.3}});
  s.segments.push_back({2, 5});
  s.segments.push_back({5, 6});
  Rig rig(s);
  rig.fix(0, s.joints[0].rest_position - Eigen::Vector3d(0.5, 0, 0));
  rig.fix(4, s.joints[4].rest_position + Eigen::Vector3d(0.5, 0, 0));
  ASSERT_TRUE(rig.solve().converged);
  auto length = [&](int a, int b) {
    return (rig.state.hub_position[static_cast<std::size_t>(a)] -
            rig.state.hub_position[static_cast<std::size_t>(b)])
        .norm();
  };
  double span = 0;
  for (int j = 0; j < 4; ++j) span += length(j, j + 1);
  EXPECT_GT(span, 4.0 + 0.5) << "the segments between the fixed joints stretch";
  EXPECT_NEAR(length(2, 5), 1.0, 0.05);  // property 7: branch segment lengths within 5%
  EXPECT_NEAR(length(5, 6), std::hypot(1.0, 0.3), 0.05 * std::hypot(1.0, 0.3));
}

TEST(StgmSolver, AHangingLoopIsPlacedRigidlyWithTheJointItHangsFrom) {
  // A bar fixed at both ends with a triangle of segments (a loop) hanging from joint 2. The loop
  // is pulled far out by one of its joints and released: it carries no load, so it must return
  // to its rest shape moved rigidly with joint 2, exactly (solved, it only approaches a shape).
  Skeleton s = chain(4);
  s.joints.push_back({"l5", {2.0, 1.0, 0.0}});
  s.joints.push_back({"l6", {1.5, 2.0, 0.0}});
  s.joints.push_back({"l7", {2.5, 2.0, 0.3}});
  s.segments.push_back({2, 5});
  s.segments.push_back({5, 6});
  s.segments.push_back({6, 7});
  s.segments.push_back({7, 5});
  Rig rig(s);
  const Eigen::Quaterniond q(Eigen::AngleAxisd(kPi / 3, Eigen::Vector3d::UnitX()));
  rig.fix(0, s.joints[0].rest_position - Eigen::Vector3d(0.3, 0, 0));
  rig.fix(4, s.joints[4].rest_position + Eigen::Vector3d(0.3, 0, 0), q);
  rig.fix(6, {-1.0, 4.0, 2.0});
  ASSERT_TRUE(rig.solve().converged);
  rig.pose.targets[6].reset();
  ASSERT_TRUE(rig.solve().converged);
  const Eigen::Quaterniond r = rig.state.hub_rotation[2];
  const Eigen::Vector3d t = rig.state.hub_position[2] - r * s.joints[2].rest_position;
  for (std::size_t j : {5u, 6u, 7u}) {
    // Placed, not solved: exact up to rounding.
    EXPECT_LT((rig.state.hub_position[j] - (r * s.joints[j].rest_position + t)).norm(), 1e-12)
        << "joint " << j;
    EXPECT_LT(rig.state.hub_rotation[j].angularDistance(r), 1e-12) << "joint " << j;
  }
  for (const auto& p : rig.state.interior) EXPECT_TRUE(p.allFinite());
}

}  // namespace
}  // namespace tp
