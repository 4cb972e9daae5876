// Bridge: pose documents merge into a base pose as documented; skeleton documents resolve ids
// and ray placement with the path of the joint at fault.
#include <gtest/gtest.h>

#include "tensepose/bridge/error_convert.h"
#include "tensepose/bridge/pose_convert.h"
#include "tensepose/bridge/skeleton_convert.h"
#include "tensepose/core/shapes.h"

namespace tp::bridge {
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

protocol::PoseDoc doc_of(std::vector<protocol::JointPoseDoc> joints, bool replace = false) {
  protocol::PoseDoc doc;
  doc.joints = std::move(joints);
  doc.replace = replace;
  return doc;
}

TEST(PoseConvert, PartialUpdateKeepsUnlistedJoints) {
  Skeleton s = three_joints();
  Pose base = Pose::all_free(s);
  base.targets[0] = JointTarget{Eigen::Vector3d(5, 0, 0), Eigen::Quaterniond::Identity()};
  auto pose = to_core(doc_of({{"c", true, protocol::Vec3{2, 1, 0}, std::nullopt}}), s, base);
  ASSERT_TRUE(pose.is_ok());
  ASSERT_TRUE(pose->targets[0].has_value());
  EXPECT_EQ(pose->targets[0]->position.x(), 5.0);  // unchanged
  EXPECT_FALSE(pose->targets[1].has_value());
  EXPECT_EQ(pose->targets[2]->position.y(), 1.0);
}

TEST(PoseConvert, ReplaceFreesUnlistedJoints) {
  Skeleton s = three_joints();
  Pose base = Pose::all_fixed_at_rest(s);
  auto pose = to_core(doc_of({{"b", true, std::nullopt, std::nullopt}}, true), s, base);
  ASSERT_TRUE(pose.is_ok());
  EXPECT_FALSE(pose->targets[0].has_value());
  ASSERT_TRUE(pose->targets[1].has_value());
  EXPECT_EQ(pose->targets[1]->position.x(), 1.0);  // rest, since `current` is empty
  EXPECT_FALSE(pose->targets[2].has_value());
}

TEST(PoseConvert, MissingPositionMeansWhereTheJointIsNow) {
  Skeleton s = three_joints();
  std::vector<JointState> current(3);
  current[1].position = Eigen::Vector3d(1, 2, 3);
  current[1].rotation = Eigen::Quaterniond(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()));
  protocol::Quat spin = {0, 0, std::sin(0.25), std::cos(0.25)};
  auto pose = to_core(doc_of({{"b", true, std::nullopt, spin}}), s, Pose::all_free(s), current);
  ASSERT_TRUE(pose.is_ok());
  EXPECT_EQ(pose->targets[1]->position, Eigen::Vector3d(1, 2, 3));
  EXPECT_NEAR(pose->targets[1]->rotation.z(), std::sin(0.25), 1e-12);
}

TEST(PoseConvert, FixedFalseFreesAndUnknownIdNamesItsPath) {
  Skeleton s = three_joints();
  auto freed =
      to_core(doc_of({{"a", false, std::nullopt, std::nullopt}}), s, Pose::all_fixed_at_rest(s));
  ASSERT_TRUE(freed.is_ok());
  EXPECT_FALSE(freed->targets[0].has_value());
  auto unknown = to_core(
      doc_of({{"a", true, std::nullopt, std::nullopt}, {"zz", true, std::nullopt, std::nullopt}}),
      s, Pose::all_free(s));
  ASSERT_FALSE(unknown.is_ok());
  EXPECT_EQ(unknown.error().code, protocol::ErrorCode::kUnknownId);
  EXPECT_EQ(unknown.error().path, "/joints/1/id");
}

TEST(PoseConvert, QuaternionsUseXyzwOrder) {
  Eigen::Quaterniond q(Eigen::AngleAxisd(1.0, Eigen::Vector3d::UnitY()));
  protocol::Quat wire = to_wire(q);
  EXPECT_DOUBLE_EQ(wire[1], q.y());
  EXPECT_DOUBLE_EQ(wire[3], q.w());
  EXPECT_TRUE(to_core(wire).isApprox(q));
}

TEST(SkeletonConvert, RayJointIsPlacedBetweenTheTwoFacesItCrosses) {
  GeneratedShape bar = make_bar();
  protocol::SkeletonDoc doc;
  protocol::JointDoc joint;
  joint.id = "mid";
  joint.ray = protocol::Ray{{3.0, 0.0, 5.0}, {0.0, 0.0, -1.0}};
  doc.joints.push_back(joint);
  auto skeleton = to_core(doc, bar.mesh);
  ASSERT_TRUE(skeleton.is_ok()) << skeleton.error().message;
  // The bar is a cylinder of radius 0.5 around the x axis: midway is the axis (tolerance: the
  // facets of a 24-sided polygon are within 1% of the radius).
  EXPECT_NEAR(skeleton->joints[0].rest_position.z(), 0.0, 0.01);
  EXPECT_GE(skeleton->joints[0].seed_faces[0], 0);
  EXPECT_GE(skeleton->joints[0].seed_faces[1], 0);
}

TEST(SkeletonConvert, RayMissIsReportedAtTheJoint) {
  GeneratedShape bar = make_bar();
  protocol::SkeletonDoc doc;
  protocol::JointDoc joint;
  joint.id = "nowhere";
  joint.ray = protocol::Ray{{3.0, 10.0, 5.0}, {0.0, 0.0, -1.0}};
  doc.joints.push_back(joint);
  auto skeleton = to_core(doc, bar.mesh);
  ASSERT_FALSE(skeleton.is_ok());
  EXPECT_EQ(skeleton.error().code, protocol::ErrorCode::kRayMiss);
  EXPECT_EQ(skeleton.error().path, "/joints/0/ray");
}

TEST(SkeletonConvert, BoundDocumentRoundTrips) {
  GeneratedShape bar = make_bar();
  protocol::SkeletonDoc doc = to_doc(bar.skeleton, 2.0, 1.0);
  auto back = to_core(doc, bar.mesh);
  ASSERT_TRUE(back.is_ok()) << back.error().message;
  EXPECT_EQ(back->joints.size(), bar.skeleton.joints.size());
  EXPECT_EQ(back->segments.size(), bar.skeleton.segments.size());
  EXPECT_EQ(protocol::to_json(to_doc(back.value(), 2.0, 1.0)), protocol::to_json(doc));
}

TEST(ErrorConvert, CoreCodesMapOneToOne) {
  EXPECT_EQ(to_error_code(StatusCode::kNotFound), protocol::ErrorCode::kUnknownId);
  EXPECT_EQ(to_error_code(StatusCode::kParseError), protocol::ErrorCode::kParseError);
  EXPECT_EQ(to_error_code(StatusCode::kLimitExceeded), protocol::ErrorCode::kLimitExceeded);
  // The wire has no code for a cancelled computation: it goes out as invalid_argument.
  EXPECT_EQ(to_error_code(StatusCode::kCancelled), protocol::ErrorCode::kInvalidArgument);
  EXPECT_EQ(to_error(invalid_argument("x"), "/a").path, "/a");
}

}  // namespace
}  // namespace tp::bridge
