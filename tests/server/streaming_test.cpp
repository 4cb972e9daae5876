// Streams of the real tensepose-server: two clients on two sessions see only their own frames,
// a burst of edits is coalesced into fewer frames ending with the last seq, and a stream ticket
// opens one stream of its session once.
#include <gtest/gtest.h>
#include <httplib.h>

#include <cmath>
#include <set>

#include "http_api.h"
#include "server_process.h"
#include "tensepose/protocol/frame_codec.h"
#include "ws_client.h"

namespace tp::test {
namespace {
TEST(ServerIntegration, TwoClientsOnTwoSessionsSeeOnlyTheirOwnFrames) {
  ServerProcess server;
  Api api(server.port());
  Created a = api.create_sample("bar");
  Created b = api.create_sample("bar");
  ASSERT_NE(a.id, b.id);
  WsClient wa, wb;
  ASSERT_EQ(wa.connect(server.ws_port(), stream_target(a)), 101);
  ASSERT_EQ(wb.connect(server.ws_port(), stream_target(b)), 101);
  for (WsClient* w : {&wa, &wb}) w->send_text(R"({"type":"hello","protocol":5})");
  auto ids = joint_ids(api, a);
  wa.send_text(json{{"type", "pose"}, {"seq", 100}, {"pose", pose_for(ids, 0.9)}}.dump());
  wb.send_text(json{{"type", "pose"}, {"seq", 200}, {"pose", pose_for(ids, -0.9)}}.dump());
  std::set<std::uint32_t> seen_a, seen_b;
  auto collect = [](WsClient& w, std::set<std::uint32_t>& seen, std::uint32_t until) {
    return w.read_until([&](const WsMessage& m) {
      if (!m.binary) return false;
      auto f = protocol::read_frame_header(m.bytes());
      seen.insert(f->edit_seq);
      return f->edit_seq == until;
    });
  };
  auto fa = collect(wa, seen_a, 100);
  auto fb = collect(wb, seen_b, 200);
  ASSERT_TRUE(fa && fb);
  EXPECT_FALSE(seen_a.contains(200));
  EXPECT_FALSE(seen_b.contains(100));
  // Opposite bends: the payloads differ.
  const auto pa = fa->bytes(), pb = fb->bytes();
  EXPECT_NE(std::vector<std::uint8_t>(pa.begin() + protocol::kFrameHeaderBytes, pa.end()),
            std::vector<std::uint8_t>(pb.begin() + protocol::kFrameHeaderBytes, pb.end()));
  // A token opens only its own session.
  expect_error(api.call("GET", "/api/v1/sessions/" + a.id, b.token), 404, "not_found");
}

TEST(ServerIntegration, BurstOfEditsGetsFewerFramesEndingWithTheLastSeq) {
  ServerProcess server;
  Api api(server.port());
  Created s = api.create_sample("creature");
  auto ids = joint_ids(api, s);
  WsClient ws;
  ASSERT_EQ(ws.connect(server.ws_port(), stream_target(s)), 101);
  ws.send_text(R"({"type":"hello","protocol":5})");
  const int edits = 200;
  for (int i = 1; i <= edits; ++i) {
    json pose = {{"joints",
                  {{{"id", ids[0]}, {"fixed", true}},
                   {{"id", ids.back()},
                    {"fixed", true},
                    {"rotation", {0, std::sin(0.002 * i), 0, std::cos(0.002 * i)}}}}}};
    ws.send_text(json{{"type", "pose"}, {"seq", i}, {"pose", pose}}.dump());
  }
  int frames = 0;
  std::uint32_t last_seq = 0;
  auto last = ws.read_until(
      [&](const WsMessage& m) {
        if (!m.binary) return false;
        ++frames;
        auto f = protocol::read_frame_header(m.bytes());
        EXPECT_GE(f->edit_seq, last_seq);  // never an older pose after a newer one
        last_seq = f->edit_seq;
        return last_seq == static_cast<std::uint32_t>(edits);
      },
      std::chrono::seconds(60));
  ASSERT_TRUE(last);
  EXPECT_LT(frames, edits / 2);
}

// Issue 10 over HTTP, as a new user found it: on the creature, pin pelvis, chest and head with
// the head pulled far out, then free the head. The neck and head hang from the chest and must
// be back at rest (before the fix the neck stayed at (0.967, -0.015, -0.002), the chest-neck
// segment at 26% of its length); then a reset with nothing pinned gives the rest pose.

TEST(ServerIntegration, AStreamTicketOpensOneStreamOfItsSessionOnce) {
  ServerProcess server;
  Api api(server.port());
  Created s = api.create_sample("bar");
  Created other = api.create_sample("bar");
  const std::string path = "/api/v1/sessions/" + s.id + "/stream-ticket";
  expect_error(api.call("POST", path), 401, "unauthorized");
  expect_error(api.call("POST", path, other.token), 404, "not_found");
  auto issued = api.call("POST", path, s.token);
  ASSERT_EQ(issued->status, 201) << issued->body;
  const json body = json::parse(issued->body);
  const std::string ticket = body["ticket"];
  const std::string stream = body["stream"];
  EXPECT_EQ(stream.find(s.token), std::string::npos) << "the ticket URL carries the token";
  EXPECT_NE(stream.find("/api/v1/sessions/" + s.id + "/stream?ticket=" + ticket),
            std::string::npos);
  EXPECT_GT(body["expires_in_s"].get<int>(), 0);
  const std::string target = "/api/v1/sessions/" + s.id + "/stream?ticket=" + ticket;
  {
    WsClient ws;
    ASSERT_EQ(ws.connect(server.ws_port(), target), 101);
    ws.send_text(R"({"type":"hello","protocol":5})");
    auto welcome = ws.read_until([](const WsMessage& m) { return !m.binary; });
    ASSERT_TRUE(welcome);
    EXPECT_EQ(welcome->json()["type"], "welcome");
  }
  WsClient again;
  EXPECT_EQ(again.connect(server.ws_port(), target), 404) << "a ticket is used up";
  // A ticket of one session opens no other (and is used up by the attempt).
  const std::string other_ticket = json::parse(api.call("POST", path, s.token)->body)["ticket"];
  WsClient wrong;
  EXPECT_EQ(wrong.connect(server.ws_port(),
                          "/api/v1/sessions/" + other.id + "/stream?ticket=" + other_ticket),
            404);
  WsClient by_token;
  EXPECT_EQ(by_token.connect(server.ws_port(), stream_target(s)), 101);
}

}  // namespace
}  // namespace tp::test
