// Request bodies and WebSocket messages: typed reading with paths, error bodies.
#include <gtest/gtest.h>

#include "tensepose/protocol/error.h"
#include "tensepose/protocol/messages.h"

namespace tp::protocol {
namespace {

using nlohmann::json;

TEST(Messages, HelloAndPoseAreRecognised) {
  auto hello = client_message_from_json(json::parse(R"({"type":"hello","protocol":1})"));
  ASSERT_TRUE(hello.is_ok());
  EXPECT_EQ(std::get<HelloMessage>(hello.value()).protocol, 1);
  auto pose = client_message_from_json(
      json::parse(R"({"type":"pose","seq":7,"pose":{"joints":[{"id":"a","fixed":false}]}})"));
  ASSERT_TRUE(pose.is_ok()) << pose.error().message;
  EXPECT_EQ(std::get<PoseMessage>(pose.value()).seq, 7u);
  EXPECT_FALSE(std::get<PoseMessage>(pose.value()).pose.joints[0].fixed);
}

TEST(Messages, PoseErrorsPointIntoTheWholeMessage) {
  auto bad =
      json::parse(R"({"type":"pose","seq":3,"pose":{"joints":[{"id":"a","position":[0,"y",0]}]}})");
  auto parsed = client_message_from_json(bad);
  ASSERT_FALSE(parsed.is_ok());
  EXPECT_EQ(parsed.error().path, "/pose/joints/0/position/1");
  EXPECT_EQ(message_seq(bad), 3u);
}

TEST(Messages, SeqMustBeAPositive32BitInteger) {
  for (const char* seq : {"0", "-1", "4294967296", "1.5", "\"1\""}) {
    auto parsed = client_message_from_json(
        json::parse(std::string(R"({"type":"pose","pose":{"joints":[]},"seq":)") + seq + "}"));
    ASSERT_FALSE(parsed.is_ok()) << seq;
    EXPECT_EQ(parsed.error().path, "/seq") << seq;
  }
}

TEST(Messages, UnknownTypeIsAnInvalidField) {
  auto parsed = client_message_from_json(json::parse(R"({"type":"dance"})"));
  ASSERT_FALSE(parsed.is_ok());
  EXPECT_EQ(parsed.error().code, ErrorCode::kInvalidField);
  EXPECT_EQ(parsed.error().path, "/type");
}

TEST(Messages, PickRequestNeedsANonZeroDirection) {
  EXPECT_TRUE(
      pick_request_from_json(json::parse(R"({"origin":[0,0,5],"direction":[0,0,-2]})")).is_ok());
  auto zero = pick_request_from_json(json::parse(R"({"origin":[0,0,5],"direction":[0,0,0]})"));
  ASSERT_FALSE(zero.is_ok());
  EXPECT_EQ(zero.error().path, "/direction");
  auto missing = pick_request_from_json(json::parse(R"({"origin":[0,0,5]})"));
  ASSERT_FALSE(missing.is_ok());
  EXPECT_EQ(missing.error().path, "/direction");
}

TEST(Messages, WeightsRequestReadsOverrides) {
  auto parsed = weights_request_from_json(
      json::parse(R"({"gamma":2,"joints":[{"id":"knee","alpha":1.2},{"id":"hip","beta":0.5}]})"));
  ASSERT_TRUE(parsed.is_ok());
  EXPECT_EQ(*parsed->gamma, 2.0);
  EXPECT_EQ(*parsed->joints[0].alpha, 1.2);
  EXPECT_FALSE(parsed->joints[0].beta.has_value());
  auto bad = weights_request_from_json(json::parse(R"({"joints":[{"id":"knee","alpha":-1}]})"));
  ASSERT_FALSE(bad.is_ok());
  EXPECT_EQ(bad.error().path, "/joints/0/alpha");
}

TEST(Errors, BodyRoundTripsAndCodesHaveStableNames) {
  Error e{ErrorCode::kUnknownId, "no joint 'x'", "/joints/0/id"};
  json body = to_json(e);
  EXPECT_EQ(body["error"]["code"], "unknown_id");
  auto back = error_from_json(body);
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(back->code, e.code);
  EXPECT_EQ(back->path, e.path);
  EXPECT_EQ(std::string(to_string(ErrorCode::kPayloadTooLarge)), "payload_too_large");
  EXPECT_EQ(error_code_from_string("ray_miss"), ErrorCode::kRayMiss);
}

TEST(Errors, MalformedJsonAndInvalidUtf8AreParseErrors) {
  EXPECT_EQ(parse_json("{\"joints\": [").error().code, ErrorCode::kParseError);
  EXPECT_EQ(parse_json("\"\xff\xfe\"").error().code, ErrorCode::kParseError);
  EXPECT_EQ(parse_json("NaN").error().code, ErrorCode::kParseError);
  EXPECT_TRUE(parse_json(R"({"a":[1,2]})").is_ok());
}

TEST(Errors, ErrorMessageEchoesTheSeq) {
  json m = error_message(Error{ErrorCode::kConflict, "say hello first", ""}, 9u);
  EXPECT_EQ(m["type"], "error");
  EXPECT_EQ(m["seq"], 9);
  EXPECT_EQ(m["error"]["code"], "conflict");
}

}  // namespace
}  // namespace tp::protocol
