// Durability of the real tensepose-server (issue 12): an acknowledged session survives kill -9
// of the very process (its own database, no copy), also when killed amid writes; a failed
// durable write is an error the client sees; a session deleted while its weights computed does
// not come back after a restart; idle expiry holds across restarts; tokens are not in the
// database in clear.
#include <gtest/gtest.h>
#include <httplib.h>
#include <sqlite3.h>

#include <atomic>
#include <fstream>
#include <iterator>
#include <mutex>
#include <optional>
#include <thread>

#include "http_api.h"
#include "server_process.h"

namespace tp::test {
namespace {

using namespace std::chrono_literals;

std::string file_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(Durability, AcknowledgedSessionsSurviveKillNineAmidWrites) {
  ServerProcess server;
  const auto dir = server.data_dir();
  std::mutex mutex;
  std::vector<Created> acknowledged;
  std::atomic<bool> stop{false};
  auto writer = [&] {
    Api api(server.port());
    while (!stop) {
      auto res = api.call("POST", "/api/v1/sessions?format=obj", "", cube_obj(),
                          "application/octet-stream");
      if (!res || res->status != 201) continue;
      json body = json::parse(res->body);
      std::lock_guard lock(mutex);
      acknowledged.push_back({body["id"], body["token"], "", body});
    }
  };
  std::thread a(writer), b(writer);
  std::this_thread::sleep_for(1500ms);
  server.kill9();  // while both writers are mid-request
  stop = true;
  a.join();
  b.join();
  ASSERT_GT(acknowledged.size(), 5u);
  ServerProcess restarted({"--max-sessions", "100000"}, dir);
  Api api(restarted.port());
  std::size_t lost = 0;
  for (const auto& s : acknowledged) {
    auto res = api.call("GET", "/api/v1/sessions/" + s.id, s.token);
    if (!res || res->status != 200) ++lost;
  }
  EXPECT_EQ(lost, 0u) << "of " << acknowledged.size();
}

TEST(Durability, TokensAreNotStoredInClear) {
  ServerProcess server;
  Api api(server.port());
  Created s = api.create_sample("bar");
  ASSERT_EQ(server.stop(), 0);
  for (const char* name : {"sessions.db", "sessions.db-wal"}) {
    EXPECT_EQ(file_bytes(server.data_dir() / name).find(s.token), std::string::npos) << name;
  }
  ServerProcess restarted({}, server.data_dir());
  Api again(restarted.port());
  EXPECT_EQ(again.call("GET", "/api/v1/sessions/" + s.id, s.token)->status, 200);
}

TEST(Durability, AFailedStoreWriteIs503StoreUnavailableAndIsRetried) {
  ServerProcess server;
  Api api(server.port());
  Created s = api.create_sample("bar");
  // Another process holds the database's write lock past the server's 5 s busy timeout: the
  // same failure as a full or read-only disk, reached without root's immunity to permissions.
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open((server.data_dir() / "sessions.db").c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db, "BEGIN EXCLUSIVE", nullptr, nullptr, nullptr), SQLITE_OK);
  expect_error(
      api.call("POST", "/api/v1/sessions?format=obj", "", cube_obj(), "application/octet-stream"),
      503, "store_unavailable");
  expect_error(api.call("PUT", "/api/v1/sessions/" + s.id + "/skeleton", s.token,
                        R"({"joints":[{"id":"a","position":[1,0,0]},{"id":"b","position":[5,0,0]}],
                           "segments":[["a","b"]]})"),
               503, "store_unavailable");
  EXPECT_GE(metric(api, "tensepose_store_errors_total"), 2.0);
  expect_error(api.call("DELETE", "/api/v1/sessions/" + s.id, s.token), 503, "store_unavailable");
  sqlite3_exec(db, "ROLLBACK", nullptr, nullptr, nullptr);
  sqlite3_close(db);
  // The refused creation left nothing; the skeleton change is saved by the retry (the
  // background pass runs every 0.5 s).
  EXPECT_EQ(metric(api, "tensepose_sessions"), 1.0);
  std::this_thread::sleep_for(2s);
  ASSERT_EQ(server.stop(), 0);
  ServerProcess restarted({}, server.data_dir());
  Api again(restarted.port());
  auto skeleton = again.call("GET", "/api/v1/sessions/" + s.id + "/skeleton", s.token);
  ASSERT_EQ(skeleton->status, 200) << skeleton->body;
  EXPECT_EQ(json::parse(skeleton->body)["joints"].size(), 2u);
  EXPECT_EQ(metric(again, "tensepose_sessions"), 1.0);
}

TEST(Durability, SessionDeletedWhileItsWeightsRunStaysDeletedAfterRestart) {
  ServerProcess server;
  Api api(server.port());
  Created s = api.create_sample("creature");  // weights take long enough to delete meanwhile
  const std::string base = "/api/v1/sessions/" + s.id;
  std::optional<httplib::Result> weights;
  std::thread compute([&] {
    Api own(server.port());
    weights.emplace(own.call("POST", base + "/weights", s.token, "{}"));
  });
  bool running = false;
  for (int i = 0; i < 400 && !running; ++i) {
    auto summary = api.call("GET", base, s.token);
    running = summary && summary->status == 200 &&
              json::parse(summary->body)["weights_running"].get<bool>();
    if (!running) std::this_thread::sleep_for(5ms);
  }
  ASSERT_TRUE(running) << "the weights finished before the test could delete the session";
  EXPECT_EQ(api.call("DELETE", base, s.token)->status, 204);
  compute.join();
  expect_error(*weights, 404, "not_found");
  ASSERT_EQ(server.stop(), 0);
  ServerProcess restarted({}, server.data_dir());
  Api again(restarted.port());
  expect_error(again.call("GET", base, s.token), 404, "not_found");
}

TEST(Durability, IdleExpiryHoldsAcrossRestarts) {
  ServerProcess server({"--idle-timeout", "2"});
  Api api(server.port());
  Created s = api.create_sample("bar");
  ASSERT_EQ(server.stop(), 0);
  std::this_thread::sleep_for(3500ms);  // idle for longer than the timeout, while stopped
  ServerProcess restarted({"--idle-timeout", "2"}, server.data_dir());
  Api again(restarted.port());
  expect_error(again.call("GET", "/api/v1/sessions/" + s.id, s.token), 404, "not_found");
}

}  // namespace
}  // namespace tp::test
