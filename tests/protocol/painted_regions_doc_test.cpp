// The region brush on the wire (README 3.1 `regions`, section 4 PUT /regions): a skeleton's
// painted regions round-trip and are omitted when empty, a paint of an unknown joint or a bad
// vertex is refused with its JSON pointer, and the three forms of the PUT /regions body parse.
#include <gtest/gtest.h>

#include "tensepose/protocol/messages.h"
#include "tensepose/protocol/skeleton_doc.h"

namespace tp::protocol {
namespace {

using nlohmann::json;

json skeleton_with(json regions) {
  json doc = json::parse(R"({"joints": [{"id": "a", "position": [0, 0, 0]},
                                        {"id": "b", "position": [1, 0, 0]}],
                             "segments": [["a", "b"]]})");
  if (!regions.is_null()) doc["regions"] = std::move(regions);
  return doc;
}

TEST(PaintedRegionsDoc, RegionsRoundTripAndAreOmittedWhenEmpty) {
  auto parsed = skeleton_from_json(skeleton_with({{{"joint", "b"}, {"vertices", {4, 2}}}}));
  ASSERT_TRUE(parsed.is_ok()) << parsed.error().message;
  ASSERT_EQ(parsed->regions.size(), 1u);
  EXPECT_EQ(parsed->regions[0].joint, "b");
  EXPECT_EQ(parsed->regions[0].vertices, (std::vector<std::int32_t>{4, 2}));
  EXPECT_EQ(to_json(parsed.value())["regions"], json::parse(R"([{"joint":"b","vertices":[4,2]}])"));
  auto bare = skeleton_from_json(skeleton_with(nullptr));
  ASSERT_TRUE(bare.is_ok());
  EXPECT_FALSE(to_json(bare.value()).contains("regions"));
}

TEST(PaintedRegionsDoc, BadRegionsAreRefusedWithTheirPath) {
  auto unknown = skeleton_from_json(skeleton_with({{{"joint", "zz"}, {"vertices", {1}}}}));
  ASSERT_FALSE(unknown.is_ok());
  EXPECT_EQ(unknown.error().code, ErrorCode::kUnknownId);
  EXPECT_EQ(unknown.error().path, "/regions/0/joint");
  auto twice = skeleton_from_json(
      skeleton_with({{{"joint", "a"}, {"vertices", {1}}}, {{"joint", "a"}, {"vertices", {2}}}}));
  ASSERT_FALSE(twice.is_ok());
  EXPECT_EQ(twice.error().path, "/regions/1/joint");
  auto negative = skeleton_from_json(skeleton_with({{{"joint", "a"}, {"vertices", {3, -1}}}}));
  ASSERT_FALSE(negative.is_ok());
  EXPECT_EQ(negative.error().code, ErrorCode::kInvalidField);
  EXPECT_EQ(negative.error().path, "/regions/0/vertices/1");
  auto typo = skeleton_from_json(skeleton_with({{{"joint", "a"}, {"vertex", {3}}}}));
  ASSERT_FALSE(typo.is_ok());
  EXPECT_EQ(typo.error().code, ErrorCode::kInvalidField);
}

TEST(PaintedRegionsDoc, RegionsRequestHasThreeForms) {
  auto paint = regions_request_from_json(json::parse(R"({"joint":"a","vertices":[1,2]})"));
  ASSERT_TRUE(paint.is_ok());
  EXPECT_EQ(paint->joint, "a");
  EXPECT_EQ(paint->vertices, (std::vector<std::int32_t>{1, 2}));
  EXPECT_FALSE(paint->replace.has_value());
  auto erase = regions_request_from_json(json::parse(R"({"joint":null,"vertices":[3]})"));
  ASSERT_TRUE(erase.is_ok());
  EXPECT_FALSE(erase->joint.has_value());
  auto replace = regions_request_from_json(json::parse(R"({"regions":[]})"));
  ASSERT_TRUE(replace.is_ok());
  ASSERT_TRUE(replace->replace.has_value());
  EXPECT_TRUE(replace->replace->empty());
  auto both = regions_request_from_json(json::parse(R"({"regions":[],"joint":"a"})"));
  ASSERT_FALSE(both.is_ok());
  EXPECT_EQ(both.error().path, "/regions");
  auto nothing = regions_request_from_json(json::parse(R"({"vertices":[1]})"));
  ASSERT_FALSE(nothing.is_ok());
  EXPECT_EQ(nothing.error().path, "/joint");
}

}  // namespace
}  // namespace tp::protocol
