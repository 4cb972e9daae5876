// Two real tensepose-server replicas on one throwaway PostgreSQL (issue 16): a session is
// served by one replica at a time. A request at the other replica is answered 503
// session_moving (Retry-After: 1; HTTP and the WebSocket handshake) and asks for a handoff;
// once the holder has handed it over (its stream closed with 1001), the asker serves it with
// its skeleton and pose. A replica killed with -9: once its lease ran out, the other serves its
// session with the skeleton and the last pose older than the loss window. A replica paused
// (SIGSTOP) past its lease: the other takes the session over and edits it; resumed (SIGCONT),
// the paused one finds its lease lost (or its late write fenced), does not serve its stale
// copy, and the successor's pose stays. A replica stopped with SIGTERM releases its leases: the
// other serves at once. A killed replica's session left idle past --idle-timeout is deleted by
// the replica that lives on, never served again. Every response names its replica
// (X-Tensepose-Replica).
#include <signal.h>

#include <chrono>
#include <thread>

#include "http_api.h"
#include "postgres_server.h"
#include "server_process.h"
#include "tensepose/protocol/version.h"
#include "ws_client.h"

namespace tp::test {
namespace {

using namespace std::chrono_literals;

constexpr int kLeaseSeconds = 2;

class Replicas : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string why;
    postgres = PostgresServer::start(why);
    if (!postgres) GTEST_SKIP() << why;
    url = postgres->fresh_database();
    a = start("a");
    b = start("b");
  }
  std::unique_ptr<ServerProcess> start(const std::string& id, int lease = kLeaseSeconds,
                                       std::vector<std::string> extra = {}) {
    std::vector<std::string> flags = {
        "--store", url, "--replica-id", id, "--lease-seconds", std::to_string(lease)};
    flags.insert(flags.end(), extra.begin(), extra.end());
    return std::make_unique<ServerProcess>(flags);
  }
  // GET of the session's path at `api` until it answers 200, within the lease and 5 s.
  static bool served_by(Api& api, const Created& s, const std::string& path = "") {
    return eventually(
        [&] {
          auto res = api.call("GET", "/api/v1/sessions/" + s.id + path, s.token);
          return res && res->status == 200;
        },
        std::chrono::seconds(kLeaseSeconds + 5));
  }
  static json pose_of(Api& api, const Created& s) {
    return json::parse(
        api.call("GET", "/api/v1/sessions/" + s.id + "/pose", s.token)->body)["pose"];
  }

  std::unique_ptr<PostgresServer> postgres;
  std::string url;
  std::unique_ptr<ServerProcess> a, b;
};

TEST_F(Replicas, ARequestElsewhereIsSessionMovingThenTheHolderHandsTheSessionOver) {
  Api at_a(a->port()), at_b(b->port());
  const Created s = at_a.create_sample("bar");
  const auto ids = joint_ids(at_a, s);
  auto put =
      at_a.call("PUT", "/api/v1/sessions/" + s.id + "/pose", s.token, pose_for(ids, 0.7).dump());
  ASSERT_EQ(put->status, 200) << put->body;
  EXPECT_EQ(put->get_header_value("X-Tensepose-Replica"), "a");
  const json pose = pose_of(at_a, s);
  WsClient stream;
  ASSERT_EQ(stream.connect(a->ws_port(), stream_target(s)), 101);
  stream.send_text(json{{"type", "hello"}, {"protocol", protocol::kProtocolVersion}}.dump());
  ASSERT_TRUE(stream.read_until([](const WsMessage& m) { return !m.binary; }));  // welcome

  // Each refusal below asks the holder for a handoff, which follows within a quarter second:
  // one refusal per holder.
  auto moving = at_b.call("GET", "/api/v1/sessions/" + s.id, s.token);
  expect_error(moving, 503, "session_moving");
  EXPECT_EQ(moving->get_header_value("Retry-After"), "1");
  EXPECT_EQ(moving->get_header_value("X-Tensepose-Replica"), "b");

  ASSERT_TRUE(served_by(at_b, s, "/skeleton")) << "b never got the session";
  EXPECT_EQ(pose_of(at_b, s), pose);
  // Frames and texts until the close (a read timeout would end the stream too: 10 s).
  (void)stream.read_until([](const WsMessage&) { return false; }, 10s);
  ASSERT_TRUE(stream.closed());
  EXPECT_EQ(stream.close_code(), 1001);
  // And back: a's WebSocket handshake is refused while b holds it, then b hands over.
  WsClient refused;
  EXPECT_EQ(refused.connect(a->ws_port(), stream_target(s)), 503);
  EXPECT_NE(refused.refusal_body().find("session_moving"), std::string::npos)
      << refused.refusal_body();
  EXPECT_TRUE(served_by(at_a, s));
}

TEST_F(Replicas, AKilledReplicasSessionIsServedByAnotherOnceItsLeaseRanOut) {
  Api at_a(a->port()), at_b(b->port());
  const Created s = at_a.create_sample("bar");
  const auto ids = joint_ids(at_a, s);
  ASSERT_EQ(
      at_a.call("PUT", "/api/v1/sessions/" + s.id + "/pose", s.token, pose_for(ids, 0.9).dump())
          ->status,
      200);
  const json pose = pose_of(at_a, s);
  std::this_thread::sleep_for(1s);  // past the 0.5 s pose loss window (README)
  a->kill9();
  ASSERT_TRUE(served_by(at_b, s, "/skeleton")) << "b never took the session over";
  EXPECT_EQ(pose_of(at_b, s), pose);
}

TEST_F(Replicas, ASigtermReleasesTheLeasesSoAnotherReplicaServesAtOnce) {
  // A lease far longer than the wait below: only the release lets b serve in time.
  a = start("long-a", 3600);
  Api at_a(a->port()), at_b(b->port());
  const Created s = at_a.create_sample("bar");
  ASSERT_EQ(a->stop(), 0);
  EXPECT_TRUE(served_by(at_b, s, "/skeleton")) << "the stopped replica kept its lease";
}

TEST_F(Replicas, APausedReplicaFindsItsLeaseLostAndDoesNotServeItsStaleCopy) {
  Api at_a(a->port()), at_b(b->port());
  const Created s = at_a.create_sample("bar");
  const auto ids = joint_ids(at_a, s);
  a->signal(SIGSTOP);
  ASSERT_TRUE(served_by(at_b, s)) << "b never took the paused replica's session over";
  ASSERT_EQ(
      at_b.call("PUT", "/api/v1/sessions/" + s.id + "/pose", s.token, pose_for(ids, 1.1).dump())
          ->status,
      200);
  const json successor = pose_of(at_b, s);
  a->signal(SIGCONT);
  auto stale =
      at_a.call("PUT", "/api/v1/sessions/" + s.id + "/pose", s.token, pose_for(ids, -1.1).dump());
  expect_error(stale, 503, "session_moving");
  // Dropped by whichever came first after SIGCONT: its renewal (lease lost) or one of its own
  // late writes (activity, pose) that the store refused (fenced; both may count).
  EXPECT_GE(metric(at_a, "tensepose_leases_lost_total") +
                metric(at_a, "tensepose_store_fenced_writes_total"),
            1.0);
  EXPECT_EQ(pose_of(at_b, s), successor);
}

// No replica has the session in memory once its holder is dead, so no replica's own expiry sees
// it: the store's sweep of idle sessions nobody holds deletes it (before, the survivor claimed
// and served it on the next request, however long idle). The expiry pass runs every 5 s.
TEST_F(Replicas, AKilledReplicasIdleSessionIsDeletedNotServedAgain) {
  a = start("idle-a", kLeaseSeconds, {"--idle-timeout", "2"});
  b = start("idle-b", kLeaseSeconds, {"--idle-timeout", "2"});
  Api at_a(a->port()), at_b(b->port());
  const Created s = at_a.create_sample("bar");
  a->kill9();
  ASSERT_TRUE(eventually([&] { return metric(at_b, "tensepose_sessions_expired_total") >= 1.0; },
                         std::chrono::seconds(20)))
      << "the survivor never expired the dead replica's idle session";
  expect_error(at_b.call("GET", "/api/v1/sessions/" + s.id, s.token), 404, "not_found");
}

}  // namespace
}  // namespace tp::test
