// Persistence and containment inside the service (issue 12): stored sessions beyond
// --max-sessions stay stored and load when a slot frees, a replaced session's late write
// does not overwrite its replacement, a version 0 database (tokens in clear) is migrated and its
// tokens still open their sessions, a worker job that throws fails alone.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <future>
#include <iterator>
#include <random>
#include <thread>

#include "service.h"
#include "token_hash.h"

namespace tp::server {
namespace {

using namespace std::chrono_literals;

std::filesystem::path fresh_dir(const std::string& name) {
  std::mt19937_64 rng(std::random_device{}());
  auto dir = std::filesystem::temp_directory_path() /
             ("tensepose-store-" + name + "-" + std::to_string(rng()));
  std::filesystem::create_directories(dir);
  return dir;
}

ServiceOptions with_store(const std::filesystem::path& dir) {
  ServiceOptions o;
  o.data_dir = dir.string();
  o.workers = 2;
  return o;
}

TEST(Store, ALateWriteOfAReplacedSessionDoesNotOverwriteItsReplacement) {
  const auto dir = fresh_dir("replace");
  Metrics metrics;
  std::string id, token;
  {
    Service service(with_store(dir), metrics);
    auto created = service.create_from_sample("creature", &token);
    ASSERT_TRUE(created.is_ok());
    auto old = created.value();
    id = old->id();
    // A document replaces the session (in place of it, without weights) while a holder of the
    // old session object, e.g. a weights job that was running, still has its write to make.
    // The write comes after the replacement here by construction, not by a race of timings.
    protocol::SessionDoc doc = old->document();
    doc.weights = false;
    doc.pose.joints.push_back({doc.skeleton->joints.front().id, true, std::nullopt, std::nullopt});
    auto replaced = service.replace_with_document(old, doc);
    ASSERT_TRUE(replaced.is_ok()) << replaced.error().message;
    auto late = service.persist(*old);
    ASSERT_TRUE(late.has_value()) << "the old session's write went through";
    EXPECT_EQ(late->code, protocol::ErrorCode::kNotFound);
    service.shutdown();
  }
  Service restarted(with_store(dir), metrics);
  EXPECT_EQ(restarted.restore(), 1u);
  auto session = restarted.find(id, token);
  ASSERT_NE(session, nullptr);
  EXPECT_FALSE(session->summary().weights);  // the document's state, not the old
  EXPECT_EQ(protocol::to_json(session->pose().pose)["joints"].size(), 1u);
  std::filesystem::remove_all(dir);
}

TEST(Store, AVersionZeroDatabaseIsMigratedAndItsTokensStillWork) {
  const auto dir = fresh_dir("migrate");
  Metrics metrics;
  std::string id, token;
  {
    Service service(with_store(dir), metrics);
    auto created = service.create_from_sample("bar", &token);
    ASSERT_TRUE(created.is_ok());
    id = created.value()->id();
    service.shutdown();
  }
  // Make it a version 0 database: the token in clear, no version or activity columns.
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open((dir / "sessions.db").c_str(), &db), SQLITE_OK);
  const std::string sql =
      "CREATE TABLE old AS SELECT id, token, mesh, skeleton, weights, pose FROM sessions;"
      "DROP TABLE sessions;"
      "CREATE TABLE sessions (id TEXT PRIMARY KEY, token TEXT NOT NULL, mesh BLOB NOT NULL,"
      " skeleton TEXT, weights INTEGER NOT NULL, pose TEXT NOT NULL);"
      "INSERT INTO sessions SELECT id, '" +
      token + "', mesh, skeleton, weights, pose FROM old; DROP TABLE old; PRAGMA user_version=0;";
  ASSERT_EQ(sqlite3_exec(db, sql.c_str(), nullptr, nullptr, nullptr), SQLITE_OK)
      << sqlite3_errmsg(db);
  sqlite3_close(db);

  Service restarted(with_store(dir), metrics);
  EXPECT_EQ(restarted.restore(), 1u);
  EXPECT_NE(restarted.find(id, token), nullptr);
  restarted.shutdown();
  ASSERT_EQ(sqlite3_open((dir / "sessions.db").c_str(), &db), SQLITE_OK);
  sqlite3_stmt* st = nullptr;
  sqlite3_prepare_v2(db, "SELECT token FROM sessions", -1, &st, nullptr);
  ASSERT_EQ(sqlite3_step(st), SQLITE_ROW);
  EXPECT_EQ(std::string(reinterpret_cast<const char*>(sqlite3_column_text(st, 0))),
            token_hash(token));
  sqlite3_finalize(st);
  sqlite3_close(db);
  std::filesystem::remove_all(dir);
}

// A fresh store directory with two bar sessions written to it, and their ids and tokens.
struct TwoStoredBars {
  std::filesystem::path dir;
  std::vector<std::pair<std::string, std::string>> sessions;
};

TwoStoredBars two_stored_bars(const std::string& name, Metrics& metrics) {
  TwoStoredBars out{fresh_dir(name), {}};
  Service service(with_store(out.dir), metrics);
  for (int i = 0; i < 2; ++i) {
    std::string token;
    auto created = service.create_from_sample("bar", &token);
    EXPECT_TRUE(created.is_ok());
    if (created.is_ok()) out.sessions.emplace_back(created.value()->id(), token);
  }
  service.shutdown();
  return out;
}

TEST(Store, StoredSessionsBeyondMaxSessionsStayStoredAndLoadWhenASlotFrees) {
  Metrics metrics;
  const auto [dir, stored] = two_stored_bars("max", metrics);
  ASSERT_EQ(stored.size(), 2u);
  ServiceOptions one = with_store(dir);
  one.max_sessions = 1;
  Service restarted(one, metrics);
  EXPECT_EQ(restarted.restore(), 1u);
  EXPECT_EQ(restarted.restore_pending(), 1u);
  auto a = restarted.lookup(stored[0].first, stored[0].second);
  auto b = restarted.lookup(stored[1].first, stored[1].second);
  ASSERT_NE(a.is_ok(), b.is_ok()) << "exactly one fits in the limit";
  const auto& [waiting_id, waiting_token] = a.is_ok() ? stored[1] : stored[0];
  auto refused = a.is_ok() ? b : a;
  EXPECT_EQ(refused.error().code, protocol::ErrorCode::kTooManySessions);
  // The stored one holds its slot against new sessions; it loads once the loaded one goes.
  auto fresh = restarted.create_from_sample("bar");
  ASSERT_FALSE(fresh.is_ok());
  EXPECT_EQ(fresh.error().code, protocol::ErrorCode::kTooManySessions);
  EXPECT_FALSE(restarted.remove(a.is_ok() ? a.value() : b.value()).has_value());
  auto loaded = restarted.lookup(waiting_id, waiting_token);
  ASSERT_TRUE(loaded.is_ok()) << loaded.error().message;
  EXPECT_TRUE(loaded.value()->summary().weights);
  EXPECT_EQ(restarted.restore_pending(), 0u);
  restarted.shutdown();
  std::filesystem::remove_all(dir);
}

// A bar session is estimated at ~1 MB (1442 vertices, 2880 faces): a 1.5 MB budget restores
// one; the other stays pending (memory_budget) and loads once the first is gone.
TEST(Store, AStoredSessionPastTheMemoryBudgetStaysPendingAndLoadsWhenTheBudgetFrees) {
  Metrics metrics;
  const auto [dir, stored] = two_stored_bars("budget", metrics);
  ASSERT_EQ(stored.size(), 2u);
  ServiceOptions small = with_store(dir);
  small.memory_budget_bytes = 3u << 19;
  Service restarted(small, metrics);
  EXPECT_EQ(restarted.restore(), 1u);
  std::shared_ptr<Session> loaded;
  std::size_t waiting = 0;
  for (std::size_t i = 0; i < 2; ++i) {
    auto found = restarted.lookup(stored[i].first, stored[i].second);
    if (found.is_ok()) {
      loaded = found.value();
    } else {
      EXPECT_EQ(found.error().code, protocol::ErrorCode::kMemoryBudget);
      waiting = i;
    }
  }
  ASSERT_NE(loaded, nullptr);
  EXPECT_EQ(restarted.restore_pending(), 1u) << "the refused one is still pending";
  EXPECT_FALSE(restarted.remove(loaded).has_value());
  loaded.reset();  // its estimate goes back once the last holder (maybe a frame job) lets go
  auto later = restarted.lookup(stored[waiting].first, stored[waiting].second);
  for (int i = 0; i < 500 && !later.is_ok(); ++i) {
    std::this_thread::sleep_for(10ms);
    later = restarted.lookup(stored[waiting].first, stored[waiting].second);
  }
  ASSERT_TRUE(later.is_ok()) << later.error().message;
  EXPECT_EQ(restarted.restore_pending(), 0u);
  restarted.shutdown();
  std::filesystem::remove_all(dir);
}

TEST(Store, AWorkerJobThatThrowsFailsAloneAndTheWorkerGoesOn) {
  WorkerPool pool(1);
  pool.submit([] { throw std::bad_alloc(); });
  std::promise<void> ran;
  pool.submit([&ran] { ran.set_value(); });
  EXPECT_EQ(ran.get_future().wait_for(10s), std::future_status::ready);
  EXPECT_EQ(pool.failed_jobs(), 1u);
}

}  // namespace
}  // namespace tp::server
