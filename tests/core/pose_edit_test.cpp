// Deformer::apply / Deformer::edited_pose: a pose edit changes the listed joints only, and a
// joint fixed without a position or rotation stays where it is (its target when fixed already,
// else its current state), so pinning a joint never makes it jump.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <stdexcept>

#include "tensepose/core/deformer.h"
#include "tensepose/core/shapes.h"

namespace tp {
namespace {

Skeleton three_joints() {
  Skeleton s;
  for (const char* name : {"a", "b", "c"}) {
    Joint j;
    j.name = name;
    j.rest_position = Eigen::Vector3d(static_cast<double>(s.joints.size()), 0, 0);
    s.joints.push_back(j);
  }
  s.segments = {{0, 1}, {1, 2}};
  return s;
}

Deformer bar_deformer(const GeneratedShape& bar) {
  auto mesh = std::make_shared<const Mesh>(bar.mesh);
  auto topology = std::make_shared<const MeshTopology>(build_topology(*mesh));
  auto created = Deformer::create(mesh, topology, bar.skeleton);
  if (!created.is_ok()) throw std::runtime_error(created.error().message());
  return std::move(created).value();
}

JointEdit pin(std::int32_t joint) { return JointEdit{joint, true, std::nullopt, std::nullopt}; }

TEST(PoseEdit, PartialEditKeepsUnlistedJoints) {
  const Skeleton s = three_joints();
  Pose base = Pose::all_free(s);
  base.targets[0] = JointTarget{Eigen::Vector3d(5, 0, 0), Eigen::Quaterniond::Identity()};
  JointEdit moved = pin(2);
  moved.position = Eigen::Vector3d(2, 1, 0);
  auto pose = Deformer::edited_pose(base, PoseEdit{false, {moved}}, s, {});
  ASSERT_TRUE(pose.is_ok()) << pose.error().message();
  ASSERT_TRUE(pose->targets[0].has_value());
  EXPECT_EQ(pose->targets[0]->position, Eigen::Vector3d(5, 0, 0));
  EXPECT_FALSE(pose->targets[1].has_value());
  EXPECT_EQ(pose->targets[2]->position, Eigen::Vector3d(2, 1, 0));
}

TEST(PoseEdit, ReplaceFreesUnlistedJointsAndPinsAtRestWithoutStates) {
  const Skeleton s = three_joints();
  auto pose = Deformer::edited_pose(Pose::all_fixed_at_rest(s), PoseEdit{true, {pin(1)}}, s, {});
  ASSERT_TRUE(pose.is_ok());
  EXPECT_FALSE(pose->targets[0].has_value());
  ASSERT_TRUE(pose->targets[1].has_value());
  EXPECT_EQ(pose->targets[1]->position, s.joints[1].rest_position);
  EXPECT_FALSE(pose->targets[2].has_value());
}

TEST(PoseEdit, FixedWithoutPositionStaysAtItsCurrentState) {
  const Skeleton s = three_joints();
  std::vector<JointState> current(3);
  current[1].position = Eigen::Vector3d(1, 2, 3);
  current[1].rotation = Eigen::Quaterniond(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()));
  JointEdit spun = pin(1);
  spun.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()));
  auto pose = Deformer::edited_pose(Pose::all_free(s), PoseEdit{false, {spun}}, s, current);
  ASSERT_TRUE(pose.is_ok());
  EXPECT_EQ(pose->targets[1]->position, Eigen::Vector3d(1, 2, 3));
  EXPECT_NEAR(pose->targets[1]->rotation.z(), std::sin(0.25), 1e-12);  // the given rotation
}

TEST(PoseEdit, AlreadyFixedJointKeepsItsTargetNotItsState) {
  const Skeleton s = three_joints();
  Pose base = Pose::all_free(s);
  base.targets[0] = JointTarget{Eigen::Vector3d(7, 0, 0), Eigen::Quaterniond::Identity()};
  std::vector<JointState> current(3);  // the solve has not reached the target yet
  auto pose = Deformer::edited_pose(base, PoseEdit{false, {pin(0)}}, s, current);
  ASSERT_TRUE(pose.is_ok());
  EXPECT_EQ(pose->targets[0]->position, Eigen::Vector3d(7, 0, 0));
}

TEST(PoseEdit, BadEditIsRefusedAndChangesNothing) {
  const GeneratedShape bar = make_bar();
  Deformer d = bar_deformer(bar);
  const Pose before = d.pose();
  JointEdit outside = pin(static_cast<std::int32_t>(bar.skeleton.joints.size()));
  EXPECT_EQ(d.apply(PoseEdit{false, {outside}}).code(), StatusCode::kInvalidArgument);
  JointEdit not_finite = pin(0);
  not_finite.position = Eigen::Vector3d(std::nan(""), 0, 0);
  EXPECT_EQ(d.apply(PoseEdit{false, {not_finite}}).code(), StatusCode::kInvalidArgument);
  ASSERT_EQ(d.pose().targets.size(), before.targets.size());
  for (const auto& target : d.pose().targets) EXPECT_FALSE(target.has_value());
}

// The rule on a solved deformer: pinning a joint the solve moved keeps it where the solve put
// it, so solving again moves nothing (tolerance: the solver's convergence, far below 1e-6 of
// the bar's length).
TEST(PoseEdit, PinningAMovedJointKeepsItWhereTheSolvePutIt) {
  const GeneratedShape bar = make_bar();
  Deformer d = bar_deformer(bar);
  const auto last = static_cast<std::int32_t>(bar.skeleton.joints.size() - 1);
  JointEdit lifted = pin(last);
  lifted.position = bar.skeleton.joints.back().rest_position + Eigen::Vector3d(0, 0.3, 0);
  ASSERT_TRUE(d.apply(PoseEdit{false, {pin(0), lifted}}).is_ok());
  d.solve();
  const std::int32_t middle = last / 2;
  const JointState moved = d.joint_state(middle);
  ASSERT_GT(
      (moved.position - bar.skeleton.joints[static_cast<std::size_t>(middle)].rest_position).norm(),
      1e-3);  // the free middle joint followed the lift
  ASSERT_TRUE(d.apply(PoseEdit{false, {pin(middle)}}).is_ok());
  ASSERT_TRUE(d.pose().targets[static_cast<std::size_t>(middle)].has_value());
  EXPECT_LT((d.pose().targets[static_cast<std::size_t>(middle)]->position - moved.position).norm(),
            1e-12);
  d.solve();
  EXPECT_LT((d.joint_state(middle).position - moved.position).norm(), 1e-6);
}

}  // namespace
}  // namespace tp
