// Bridge: pose documents resolve their joint ids into pose edits; skeleton documents resolve ids
// and ray placement with the path of the joint at fault.
#include <gtest/gtest.h>

#include "tensepose/bridge/error_convert.h"
#include "tensepose/bridge/pose_convert.h"
#include "tensepose/bridge/skeleton_convert.h"
#include "tensepose/core/shapes.h"

namespace tp::bridge {
namespace {

// Only the names matter to resolving a pose document.
Skeleton named(std::initializer_list<const char*> names) {
  Skeleton s;
  for (const char* name : names) {
    Joint j;
    j.name = name;
    s.joints.push_back(std::move(j));
  }
  return s;
}

protocol::PoseDoc doc_of(std::vector<protocol::JointPoseDoc> joints, bool replace = false) {
  protocol::PoseDoc doc;
  doc.joints = std::move(joints);
  doc.replace = replace;
  return doc;
}

// The bridge only resolves ids; what an edit does to a pose is core's (tests/core/pose_edit_test).
TEST(PoseConvert, IdsResolveToJointIndicesWithTheGivenFieldsOnly) {
  Skeleton s = named({"a", "b", "c"});
  protocol::Quat spin = {0, 0, std::sin(0.25), std::cos(0.25)};
  auto edit = to_core(doc_of({{"c", true, protocol::Vec3{2, 1, 0}, std::nullopt},
                              {"b", true, std::nullopt, spin},
                              {"a", false, std::nullopt, std::nullopt}},
                             true),
                      s);
  ASSERT_TRUE(edit.is_ok());
  EXPECT_TRUE(edit->replace);
  ASSERT_EQ(edit->joints.size(), 3u);
  EXPECT_EQ(edit->joints[0].joint, 2);
  EXPECT_EQ(*edit->joints[0].position, Eigen::Vector3d(2, 1, 0));
  EXPECT_FALSE(edit->joints[0].rotation.has_value());
  EXPECT_EQ(edit->joints[1].joint, 1);
  EXPECT_FALSE(edit->joints[1].position.has_value());  // "where it is now": the deformer decides
  EXPECT_NEAR(edit->joints[1].rotation->z(), std::sin(0.25), 1e-12);
  EXPECT_EQ(edit->joints[2].joint, 0);
  EXPECT_FALSE(edit->joints[2].fixed);
}

TEST(PoseConvert, UnknownIdNamesItsPath) {
  Skeleton s = named({"a", "b", "c"});
  auto unknown = to_core(
      doc_of({{"a", true, std::nullopt, std::nullopt}, {"zz", true, std::nullopt, std::nullopt}}),
      s);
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
