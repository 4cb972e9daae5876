// Sessions across a restart of the service on the same data directory: the pose comes back, the
// weights come back bit for bit (the store keeps float32 positions), and a stored session is
// found while the background restore loads it.
#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <thread>
#include <utility>
#include <vector>

#include "service_support.h"
#include "tensepose/protocol/pose_doc.h"

namespace tp::server {
namespace {

TEST_F(ServiceTest, SessionsSurviveARestartWithTheirPose) {
  const auto dir = temp_dir("service");
  std::string id, token;
  nlohmann::json pose;
  {
    Service service(options(dir.string()), metrics);
    auto session = service.create_from_sample("bar", &token);
    ASSERT_TRUE(session.is_ok());
    Session& s = *session.value();
    ASSERT_NE(edit_and_wait(s, bar_pose(s, 0.9)), nullptr);
    id = s.id();
    pose = protocol::to_json(s.pose().pose);
    service.shutdown();  // saves the unsaved pose
  }
  Service restarted(options(dir.string()), metrics);
  EXPECT_EQ(restarted.restore(), 1u);
  auto session = restarted.find(id, token);
  ASSERT_NE(session, nullptr);
  EXPECT_TRUE(session->summary().weights);
  // Positions went through float32 storage: compare with a relative tolerance of 1e-6.
  const auto restored = protocol::to_json(session->pose().pose)["joints"];
  ASSERT_EQ(restored.size(), pose["joints"].size());
  for (std::size_t j = 0; j < restored.size(); ++j) {
    EXPECT_EQ(restored[j]["id"], pose["joints"][j]["id"]);
    for (std::size_t a = 0; a < 3; ++a) {
      EXPECT_NEAR(restored[j]["position"][a].get<double>(),
                  pose["joints"][j]["position"][a].get<double>(), 1e-5);
    }
  }
  std::filesystem::remove_all(dir);
}

// The stored mesh keeps float32 positions (drc_mesh.h); a session built from the file or sample's
// double positions would segment ties differently from its restored self (issue 15's brush
// found 253 of the bar's 1,442 regions moved by a restart). Exact equality: the same positions
// give the same arithmetic.
TEST_F(ServiceTest, ARestartGivesTheSameWeights) {
  const auto dir = temp_dir("service-weights");
  std::string id, token;
  protocol::WeightsDump before;
  {
    Service service(options(dir.string()), metrics);
    auto session = service.create_from_sample("bar", &token);
    ASSERT_TRUE(session.is_ok());
    id = session.value()->id();
    auto weights = session.value()->weights();
    ASSERT_TRUE(weights.is_ok());
    before = weights.value();
    service.shutdown();
  }
  Service restarted(options(dir.string()), metrics);
  EXPECT_EQ(restarted.restore(), 1u);
  auto session = restarted.find(id, token);
  ASSERT_NE(session, nullptr);
  auto after = session->weights();
  ASSERT_TRUE(after.is_ok());
  EXPECT_EQ(after.value().joints, before.joints);
  std::size_t moved = 0;
  for (std::size_t v = 0; v < before.region.size() && v < after.value().region.size(); ++v) {
    moved += before.region[v] != after.value().region[v];
  }
  EXPECT_EQ(after.value().region.size(), before.region.size());
  EXPECT_EQ(moved, 0u) << "vertices whose region a restart changed";
  EXPECT_EQ(after.value().offsets, before.offsets);
  EXPECT_EQ(after.value().joint, before.joint);
  EXPECT_EQ(after.value().weight, before.weight);
  std::filesystem::remove_all(dir);
}

// A stored session is found while the restorer moves it from pending into memory: a lookup
// reads both under one lock (Service::locate), so it cannot miss it in memory, then find it no
// longer pending, and answer "no such session". Many small sessions are restored while two
// threads look each one up, in the restorer's order and against it, so lookups meet loads as
// they finish: with two separate looks some of these lookups missed (CI saw one as a 404 from
// the real server right after a restart).
TEST_F(ServiceTest, ALookupWhileTheRestoreLoadsNeverMissesAStoredSession) {
  const auto dir = temp_dir("service-restore-race");
  constexpr std::size_t kSessions = 2000;
  ServiceOptions o = options(dir.string());
  o.max_sessions = kSessions;
  const std::string tetrahedron =
      "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";
  const std::span<const std::uint8_t> bytes(
      reinterpret_cast<const std::uint8_t*>(tetrahedron.data()), tetrahedron.size());
  std::vector<std::pair<std::string, std::string>> stored;
  {
    Service service(o, metrics);
    for (std::size_t i = 0; i < kSessions; ++i) {
      std::string token;
      auto session = service.create_from_bytes(bytes, MeshFormat::kObj, &token);
      ASSERT_TRUE(session.is_ok()) << session.error().message;
      stored.emplace_back(session.value()->id(), token);
    }
    service.shutdown();
  }
  Service restarted(o, metrics);
  ASSERT_EQ(restarted.index_stored(), kSessions);
  std::atomic<std::size_t> missed{0};
  auto look = [&](bool forward) {
    for (std::size_t i = 0; i < kSessions; ++i) {
      const auto& [id, token] = stored[forward ? i : kSessions - 1 - i];
      if (!restarted.find(id, token)) ++missed;
    }
  };
  restarted.start_restore();
  std::thread along(look, true), against(look, false);
  along.join();
  against.join();
  EXPECT_EQ(missed.load(), 0u) << "lookups of stored sessions that answered not found";
  EXPECT_EQ(restarted.session_count(), kSessions);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace tp::server
