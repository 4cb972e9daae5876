// Skeleton, pose and session documents: valid documents round-trip, bad ones are refused with
// the JSON pointer of the first bad field.
#include <gtest/gtest.h>

#include <cmath>

#include "tensepose/common/base64.h"
#include "tensepose/protocol/pose_doc.h"
#include "tensepose/protocol/session_doc.h"
#include "tensepose/protocol/skeleton_doc.h"

namespace tp::protocol {
namespace {

using nlohmann::json;

json valid_skeleton() {
  return json::parse(R"({
    "joints": [
      {"id": "hip", "position": [0, 1, 0], "alpha": 1.5, "beta": 0.5},
      {"id": "knee", "ray": {"origin": [0, 0.5, 5], "direction": [0, 0, -1]}},
      {"id": "foot", "position": [0, 0.05, 0.1], "seed_faces": [812, -1]}
    ],
    "segments": [["hip", "knee"], ["knee", "foot"]],
    "stiffness": 2.0, "gamma": 1.25})");
}

Error skeleton_error(json doc) {
  auto parsed = skeleton_from_json(doc);
  EXPECT_FALSE(parsed.is_ok());
  return parsed.is_ok() ? Error{} : parsed.error();
}

TEST(SkeletonDoc, ValidDocumentRoundTrips) {
  auto parsed = skeleton_from_json(valid_skeleton());
  ASSERT_TRUE(parsed.is_ok()) << parsed.error().message;
  const SkeletonDoc& doc = parsed.value();
  ASSERT_EQ(doc.joints.size(), 3u);
  EXPECT_EQ(doc.joints[0].alpha, 1.5);
  EXPECT_TRUE(doc.joints[1].ray.has_value());
  EXPECT_FALSE(doc.joints[1].position.has_value());
  EXPECT_EQ((*doc.joints[2].seed_faces)[1], -1);
  EXPECT_EQ(doc.segments[1].second, "foot");
  EXPECT_EQ(doc.gamma, 1.25);
  auto again = skeleton_from_json(to_json(doc));
  ASSERT_TRUE(again.is_ok());
  EXPECT_EQ(to_json(again.value()), to_json(doc));
}

TEST(SkeletonDoc, DefaultsApplyWhenParametersAreOmitted) {
  auto parsed = skeleton_from_json(
      json::parse(R"({"joints":[{"id":"a","position":[0,0,0]}],"segments":[]})"));
  ASSERT_TRUE(parsed.is_ok());
  EXPECT_EQ(parsed->stiffness, 1.0);
  EXPECT_EQ(parsed->gamma, 1.5);
  EXPECT_EQ(parsed->joints[0].beta, 1.0);
}

TEST(SkeletonDoc, NonFiniteNumberIsRefusedAtItsPath) {
  // JSON text cannot carry NaN (parse_json refuses NaN and 1e999), but a document built in
  // code can: it must not reach the engine either.
  auto doc = valid_skeleton();
  doc["joints"][0]["position"][1] = std::nan("");
  Error e = skeleton_error(doc);
  EXPECT_EQ(e.code, ErrorCode::kInvalidField);
  EXPECT_EQ(e.path, "/joints/0/position/1");
  EXPECT_EQ(parse_json(R"({"joints":[{"id":"a","position":[0,1e999,0]}]})").error().code,
            ErrorCode::kParseError);
}

TEST(SkeletonDoc, WrongTypesNameTheirField) {
  auto doc = valid_skeleton();
  doc["joints"][2]["alpha"] = "big";
  EXPECT_EQ(skeleton_error(doc).path, "/joints/2/alpha");
  doc = valid_skeleton();
  doc["segments"][1] = "knee-foot";
  EXPECT_EQ(skeleton_error(doc).path, "/segments/1");
  doc = valid_skeleton();
  doc["joints"][1]["ray"]["direction"] = json::array({0, 0});
  EXPECT_EQ(skeleton_error(doc).path, "/joints/1/ray/direction");
  doc = valid_skeleton();
  doc["joints"][0]["seed_faces"] = json::array({1.5, 2});
  EXPECT_EQ(skeleton_error(doc).path, "/joints/0/seed_faces/0");
}

TEST(SkeletonDoc, OutOfRangeParametersAreRefused) {
  auto doc = valid_skeleton();
  doc["joints"][0]["beta"] = 0;
  EXPECT_EQ(skeleton_error(doc).path, "/joints/0/beta");
  doc = valid_skeleton();
  doc["gamma"] = -1;
  EXPECT_EQ(skeleton_error(doc).path, "/gamma");
  doc = valid_skeleton();
  doc["joints"][1]["ray"]["direction"] = json::array({0, 0, 0});
  EXPECT_EQ(skeleton_error(doc).path, "/joints/1/ray/direction");
}

TEST(SkeletonDoc, PositionAndRayAreExclusive) {
  auto doc = valid_skeleton();
  doc["joints"][1]["position"] = json::array({0, 0, 0});
  EXPECT_EQ(skeleton_error(doc).path, "/joints/1/ray");
  doc = valid_skeleton();
  doc["joints"][1].erase("ray");
  EXPECT_EQ(skeleton_error(doc).path, "/joints/1");
}

TEST(SkeletonDoc, UnknownMembersAreRefusedAsTypos) {
  auto doc = valid_skeleton();
  doc["joints"][0]["alpah"] = 1;
  Error e = skeleton_error(doc);
  EXPECT_EQ(e.code, ErrorCode::kInvalidField);
  EXPECT_EQ(e.path, "/joints/0/alpah");
}

TEST(SkeletonDoc, KeysAreEscapedInPaths) {
  auto doc = valid_skeleton();
  doc["a/b~c"] = 1;
  EXPECT_EQ(skeleton_error(doc).path, "/a~1b~0c");
}

TEST(SkeletonDoc, DuplicateAndUnknownIdsAreRefused) {
  auto doc = valid_skeleton();
  doc["joints"][2]["id"] = "hip";
  Error dup = skeleton_error(doc);
  EXPECT_EQ(dup.code, ErrorCode::kInvalidArgument);
  EXPECT_EQ(dup.path, "/joints/2/id");
  doc = valid_skeleton();
  doc["segments"][1][1] = "toe";
  Error unknown = skeleton_error(doc);
  EXPECT_EQ(unknown.code, ErrorCode::kUnknownId);
  EXPECT_EQ(unknown.path, "/segments/1/1");
  doc = valid_skeleton();
  doc["segments"][0] = json::array({"hip", "hip"});
  EXPECT_EQ(skeleton_error(doc).code, ErrorCode::kInvalidArgument);
}

TEST(SkeletonDoc, EmptyOrOverlongIdsAreRefused) {
  auto doc = valid_skeleton();
  doc["joints"][0]["id"] = "";
  EXPECT_EQ(skeleton_error(doc).path, "/joints/0/id");
  doc["joints"][0]["id"] = std::string(kMaxIdBytes + 1, 'x');
  EXPECT_EQ(skeleton_error(doc).path, "/joints/0/id");
}

TEST(PoseDoc, PartialDocumentKeepsWhatIsLeftOut) {
  auto parsed = pose_from_json(json::parse(R"({"joints":[
      {"id":"hip"},
      {"id":"knee","position":[0.1,0.5,0],"rotation":[0,0,0.3826834,0.9238795]},
      {"id":"foot","fixed":false}]})"));
  ASSERT_TRUE(parsed.is_ok()) << parsed.error().message;
  EXPECT_TRUE(parsed->joints[0].fixed);
  EXPECT_FALSE(parsed->joints[0].position.has_value());
  EXPECT_FALSE(parsed->joints[0].rotation.has_value());
  EXPECT_TRUE(parsed->joints[1].rotation.has_value());
  EXPECT_FALSE(parsed->joints[2].fixed);
  EXPECT_FALSE(parsed->replace);
  auto again = pose_from_json(to_json(parsed.value()));
  ASSERT_TRUE(again.is_ok());
  EXPECT_EQ(to_json(again.value()), to_json(parsed.value()));
}

TEST(PoseDoc, NonUnitRotationIsAnInvalidArgumentAtItsPath) {
  auto parsed = pose_from_json(json::parse(R"({"joints":[{"id":"knee","rotation":[0,0,0,2]}]})"));
  ASSERT_FALSE(parsed.is_ok());
  EXPECT_EQ(parsed.error().code, ErrorCode::kInvalidArgument);
  EXPECT_EQ(parsed.error().path, "/joints/0/rotation");
}

TEST(PoseDoc, JointListedTwiceIsRefused) {
  auto parsed = pose_from_json(json::parse(R"({"joints":[{"id":"a"},{"id":"a"}]})"));
  ASSERT_FALSE(parsed.is_ok());
  EXPECT_EQ(parsed.error().path, "/joints/1/id");
}

TEST(PoseDoc, WrongTypesNameTheirField) {
  auto parsed = pose_from_json(json::parse(R"({"joints":[{"id":"a","fixed":"yes"}]})"));
  ASSERT_FALSE(parsed.is_ok());
  EXPECT_EQ(parsed.error().path, "/joints/0/fixed");
  parsed = pose_from_json(json::parse(R"([1,2])"));
  ASSERT_FALSE(parsed.is_ok());
  EXPECT_EQ(parsed.error().path, "");
}

TEST(SessionDoc, RoundTripsMeshBytesSkeletonAndPose) {
  SessionDoc doc;
  doc.mesh_drc = {0, 1, 2, 250, 251, 252, 253};
  doc.skeleton = skeleton_from_json(valid_skeleton()).value();
  doc.pose.joints.push_back({"hip", true, Vec3{1, 2, 3}, kIdentityRotation});
  doc.weights = true;
  auto parsed = session_from_json(to_json(doc));
  ASSERT_TRUE(parsed.is_ok()) << parsed.error().message;
  EXPECT_EQ(parsed->mesh_drc, doc.mesh_drc);
  EXPECT_EQ(to_json(*parsed->skeleton), to_json(*doc.skeleton));
  EXPECT_EQ(to_json(parsed->pose), to_json(doc.pose));
  EXPECT_TRUE(parsed->weights);
}

TEST(SessionDoc, NestedErrorsCarryTheFullPath) {
  SessionDoc doc;
  doc.mesh_drc = {1, 2, 3};
  json j = to_json(doc);
  j["skeleton"] = valid_skeleton();
  j["skeleton"]["joints"][0]["position"][2] = "z";
  auto parsed = session_from_json(j);
  ASSERT_FALSE(parsed.is_ok());
  EXPECT_EQ(parsed.error().path, "/skeleton/joints/0/position/2");
  j = to_json(doc);
  j["mesh"]["data"] = "not*base64";
  parsed = session_from_json(j);
  ASSERT_FALSE(parsed.is_ok());
  EXPECT_EQ(parsed.error().path, "/mesh/data");
  j = to_json(doc);
  j["version"] = 2;
  EXPECT_EQ(session_from_json(j).error().path, "/version");
}

TEST(Base64, RoundTripsEveryLengthAndRefusesGarbage) {
  std::vector<std::uint8_t> bytes;
  for (int n = 0; n < 10; ++n) {
    auto decoded = common::base64_decode(common::base64_encode(bytes));
    ASSERT_TRUE(decoded.has_value());
    EXPECT_EQ(*decoded, bytes);
    bytes.push_back(static_cast<std::uint8_t>(n * 37 + 200));
  }
  EXPECT_EQ(common::base64_encode(std::vector<std::uint8_t>{'M', 'a'}), "TWE=");
  EXPECT_FALSE(common::base64_decode("TWE").has_value());
  EXPECT_FALSE(common::base64_decode("T=WE").has_value());
  EXPECT_FALSE(common::base64_decode("TW!=").has_value());
}

}  // namespace
}  // namespace tp::protocol
