// The store interfaces (session_store.h, leases.h) against both backends: one typed suite that
// SQLite and PostgreSQL pass alike (rows round-trip, inserts never overwrite, updates never create
// or go back in version, light saves touch existing rows only, the index is most recent first), and
// the ownership rules only a shared store has (issue 16): a held lease is not claimable and the
// claimant is recorded for a handoff; a released or expired lease is claimable with a larger
// epoch; a write under a stale epoch is refused (fenced) and leaves the successor's row as it
// was; the idle sessions nobody holds are deleted, and only those. The PostgreSQL runs start their
// own throwaway server (postgres_server.h) and skip, saying why, only when PostgreSQL is not
// installed.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <memory>
#include <random>
#include <thread>

#include "postgres_server.h"
#include "sqlite_store.h"
#ifdef TENSEPOSE_HAVE_POSTGRES
#include "postgres_store.h"
#endif

namespace tp::server {
namespace {

using namespace std::chrono_literals;

struct SqliteBackend {
  std::filesystem::path dir;
  SqliteBackend() {
    std::mt19937_64 rng(std::random_device{}());
    dir = std::filesystem::temp_directory_path() / ("tensepose-sqlite-" + std::to_string(rng()));
  }
  ~SqliteBackend() { std::filesystem::remove_all(dir); }
  std::unique_ptr<SessionStore> open(std::string&) { return std::make_unique<SqliteStore>(dir); }
  Lease lease{"a", 0};  // the service's sole-owner lease (leases.h); SQLite ignores it
};

#ifdef TENSEPOSE_HAVE_POSTGRES
// One PostgreSQL server for the whole test program, started on first use.
tp::test::PostgresServer* postgres(std::string& why) {
  static std::string reason;
  static std::unique_ptr<tp::test::PostgresServer> server = tp::test::PostgresServer::start(reason);
  why = reason;
  return server.get();
}

struct PostgresBackend {
  std::string url;
  Lease lease{"a", 1};  // a new row's first lease
  std::unique_ptr<PostgresStore> open(std::string& why, std::chrono::seconds lease_time = 10s) {
    auto* server = postgres(why);
    if (server == nullptr) return nullptr;
    if (url.empty()) url = server->fresh_database();
    return std::make_unique<PostgresStore>(url, lease_time);
  }
};
using Backends = ::testing::Types<SqliteBackend, PostgresBackend>;
#else
using Backends = ::testing::Types<SqliteBackend>;
#endif

StoredSession row(const std::string& id, std::uint64_t version, std::int64_t active) {
  StoredSession s;
  s.id = id;
  s.token_hash = "hash-" + id;
  s.mesh_drc = {0x00, 0xff, 0x5c, 0x27, 0x00, 0x01};  // NUL, backslash and quote bytes too
  s.skeleton = R"({"joints":[]})";
  s.weights = true;
  s.pose = R"({"joints":[]})";
  s.version = version;
  s.last_active = active;
  return s;
}

template <typename Backend>
class StoreSuite : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string why;
    store = backend.open(why);
    if (!store) GTEST_SKIP() << why;
    lease = backend.lease;
  }
  Backend backend;
  std::unique_ptr<SessionStore> store;
  Lease lease;
};
TYPED_TEST_SUITE(StoreSuite, Backends);

TYPED_TEST(StoreSuite, ARowRoundTripsWithEveryFieldAndBinaryMeshBytes) {
  StoredSession s = row("s1", 7, 1700000000);
  ASSERT_TRUE(this->store->write(InsertRow{s}, this->lease));
  StoredSession bare = row("s2", 8, 1700000001);
  bare.skeleton.reset();
  bare.weights = false;
  ASSERT_TRUE(this->store->write(InsertRow{bare}, this->lease));
  auto loaded = this->store->load("s1");
  ASSERT_TRUE(loaded.has_value());
  EXPECT_EQ(loaded->token_hash, s.token_hash);
  EXPECT_EQ(loaded->mesh_drc, s.mesh_drc);
  EXPECT_EQ(loaded->skeleton, s.skeleton);
  EXPECT_TRUE(loaded->weights);
  EXPECT_EQ(loaded->pose, s.pose);
  EXPECT_EQ(loaded->version, 7u);
  EXPECT_EQ(loaded->last_active, 1700000000);
  auto loaded_bare = this->store->load("s2");
  ASSERT_TRUE(loaded_bare.has_value());
  EXPECT_FALSE(loaded_bare->skeleton.has_value());
  EXPECT_FALSE(loaded_bare->weights);
  EXPECT_FALSE(this->store->load("nothing").has_value());
  EXPECT_EQ(this->store->max_version(), 8u);
}

TYPED_TEST(StoreSuite, AnInsertNeverOverwritesAndAnUpdateNeverCreatesOrGoesBack) {
  ASSERT_TRUE(this->store->write(InsertRow{row("s1", 5, 1)}, this->lease));
  StoredSession other = row("s1", 9, 2);
  other.pose = "other";
  EXPECT_FALSE(this->store->write(InsertRow{other}, this->lease));
  EXPECT_EQ(this->store->load("s1")->pose, row("s1", 5, 1).pose);
  EXPECT_FALSE(this->store->write(UpdateRow{row("missing", 9, 2)}, this->lease));
  EXPECT_FALSE(this->store->load("missing").has_value());
  StoredSession older = row("s1", 4, 3);
  older.pose = "older";
  EXPECT_FALSE(this->store->write(UpdateRow{older}, this->lease));
  EXPECT_EQ(this->store->load("s1")->version, 5u);
  EXPECT_TRUE(this->store->write(UpdateRow{other}, this->lease));
  EXPECT_EQ(this->store->load("s1")->pose, "other");
}

TYPED_TEST(StoreSuite, PoseActivityAndRemovalTouchExistingRowsOnly) {
  ASSERT_TRUE(this->store->write(InsertRow{row("s1", 1, 10)}, this->lease));
  EXPECT_TRUE(this->store->write(SavePose{"s1", "posed"}, this->lease));
  EXPECT_TRUE(this->store->write(SaveActivity{"s1", 20}, this->lease));
  EXPECT_FALSE(this->store->write(SavePose{"gone", "posed"}, this->lease));
  EXPECT_FALSE(this->store->write(SaveActivity{"gone", 20}, this->lease));
  auto loaded = this->store->load("s1");
  EXPECT_EQ(loaded->pose, "posed");
  EXPECT_EQ(loaded->last_active, 20);
  EXPECT_TRUE(this->store->write(RemoveRow{"s1"}, this->lease));
  EXPECT_FALSE(this->store->load("s1").has_value());
  EXPECT_FALSE(this->store->write(RemoveRow{"s1"}, this->lease));
}

TYPED_TEST(StoreSuite, TheIndexIsMostRecentlyActiveFirstAndEntriesCarryTheTokenHash) {
  ASSERT_TRUE(this->store->write(InsertRow{row("old", 1, 100)}, this->lease));
  ASSERT_TRUE(this->store->write(InsertRow{row("new", 2, 300)}, this->lease));
  ASSERT_TRUE(this->store->write(InsertRow{row("mid", 3, 200)}, this->lease));
  auto index = this->store->index();
  ASSERT_EQ(index.size(), 3u);
  EXPECT_EQ(index[0].id, "new");
  EXPECT_EQ(index[1].id, "mid");
  EXPECT_EQ(index[2].id, "old");
  auto entry = this->store->entry("mid");
  ASSERT_TRUE(entry.has_value());
  EXPECT_EQ(entry->token_hash, "hash-mid");
  EXPECT_EQ(entry->last_active, 200);
  EXPECT_FALSE(this->store->entry("none").has_value());
}

// The leases of a store with one replica (leases.h): every claim succeeds at epoch 0, every
// held lease renews, and no handoff is ever asked for, so the service never drops a session.
TEST(SoleOwner, OwnsEverySessionForEver) {
  SoleOwner owner;
  EXPECT_FALSE(owner.shared());
  auto claimed = owner.claim("s1", "local");
  ASSERT_TRUE(claimed.has_value());
  EXPECT_EQ(claimed->owner, "local");
  EXPECT_EQ(claimed->epoch, 0);
  owner.request_handoff("s1", "other");
  EXPECT_TRUE(owner.handoff_requests("local").empty());
  const auto renewed = owner.renew("local", {{"s1", *claimed}, {"s2", *claimed}});
  ASSERT_EQ(renewed.size(), 2u);
  EXPECT_EQ(renewed[0].id, "s1");
  EXPECT_EQ(renewed[1].id, "s2");
  EXPECT_FALSE(renewed[0].handoff_requested || renewed[1].handoff_requested);
  owner.release("s1", *claimed);
  EXPECT_TRUE(owner.claim("s1", "local").has_value());
}

TEST(SoleOwner, RemovesNothingItself) {
  SoleOwner owner;
  EXPECT_TRUE(owner.remove_unheld_idle(std::int64_t{1} << 40).empty());
}

#ifdef TENSEPOSE_HAVE_POSTGRES
// Two replicas, "a" and "b", each with its own connection to one database.
class SharedStore : public ::testing::Test {
 protected:
  void open(std::chrono::seconds lease) {
    std::string why;
    a = backend.open(why, lease);
    if (!a) GTEST_SKIP() << why;
    b = backend.open(why, lease);
  }
  PostgresBackend backend;
  std::unique_ptr<PostgresStore> a, b;
};

TEST_F(SharedStore, AHeldLeaseIsNotClaimableAndItsHolderIsAskedForAHandoff) {
  open(10s);
  const Lease first{"a", 1};
  ASSERT_TRUE(a->write(InsertRow{row("s1", 1, 1)}, first));
  EXPECT_FALSE(b->claim("s1", "b").has_value());
  EXPECT_TRUE(a->handoff_requests("a").empty());
  b->request_handoff("s1", "b");
  EXPECT_EQ(a->handoff_requests("a"), std::vector<std::string>{"s1"});
  auto renewed = a->renew("a", {{"s1", first}});
  ASSERT_EQ(renewed.size(), 1u);
  EXPECT_TRUE(renewed[0].handoff_requested);
  a->release("s1", first);
  auto claimed = b->claim("s1", "b");
  ASSERT_TRUE(claimed.has_value());
  EXPECT_EQ(claimed->owner, "b");
  EXPECT_EQ(claimed->epoch, 2);
  EXPECT_TRUE(b->handoff_requests("b").empty());  // the claim cleared the request
  EXPECT_FALSE(a->claim("s1", "a").has_value());
}

TEST_F(SharedStore, AStaleEpochWriteIsRefusedAndTheSuccessorsRowIsUnchanged) {
  open(1s);
  const Lease stale{"a", 1};
  ASSERT_TRUE(a->write(InsertRow{row("s1", 1, 1)}, stale));
  // a stops renewing (paused, partitioned): its lease runs out by itself, then b claims.
  std::optional<Lease> successor;
  const auto deadline = std::chrono::steady_clock::now() + 6s;
  while (!successor && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(100ms);
    successor = b->claim("s1", "b");
  }
  ASSERT_TRUE(successor.has_value()) << "the expired lease never became claimable";
  EXPECT_EQ(successor->epoch, 2);
  StoredSession by_b = row("s1", 2, 2);
  by_b.pose = "b's pose";
  ASSERT_TRUE(b->write(UpdateRow{by_b}, *successor));
  StoredSession by_a = row("s1", 3, 3);
  by_a.pose = "a's late pose";
  EXPECT_FALSE(a->write(UpdateRow{by_a}, stale));
  EXPECT_FALSE(a->write(SavePose{"s1", "a's late pose"}, stale));
  EXPECT_FALSE(a->write(SaveActivity{"s1", 99}, stale));
  EXPECT_FALSE(a->write(RemoveRow{"s1"}, stale));
  a->release("s1", stale);
  EXPECT_TRUE(a->renew("a", {{"s1", stale}}).empty()) << "a still renews a lease it lost";
  auto stored = b->load("s1");
  ASSERT_TRUE(stored.has_value());
  EXPECT_EQ(stored->pose, "b's pose");
  EXPECT_EQ(stored->version, 2u);
  EXPECT_EQ(stored->last_active, 2);
  EXPECT_FALSE(a->claim("s1", "a").has_value()) << "a's release freed b's lease";
}

// Rows last active at 100 (idle) or 1000 (recent), cut at 500: only idle rows nobody holds go.
// A held idle row stays until its holder's lease runs out (the holder died): then it goes too.
TEST_F(SharedStore, OnlyIdleSessionsThatNoReplicaHoldsAreRemoved) {
  open(1s);
  const Lease held{"a", 1};
  for (const char* id : {"idle-held", "idle-released", "recent-released", "unknown-released"}) {
    const std::string name = id;
    const std::int64_t active = name.starts_with("idle")     ? 100
                                : name.starts_with("recent") ? 1000
                                                             : 0;
    ASSERT_TRUE(a->write(InsertRow{row(name, 1, active)}, held));
    if (name.ends_with("released")) a->release(name, held);
  }
  EXPECT_EQ(b->remove_unheld_idle(500), std::vector<std::string>{"idle-released"});
  EXPECT_FALSE(b->load("idle-released").has_value());
  for (const char* id : {"idle-held", "recent-released", "unknown-released"}) {
    EXPECT_TRUE(b->load(id).has_value()) << id;
  }
  EXPECT_EQ(a->renew("a", {{"idle-held", held}}).size(), 1u) << "the sweep took a held lease";
  std::vector<std::string> swept;
  const auto deadline = std::chrono::steady_clock::now() + 6s;
  while (swept.empty() && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(100ms);  // a stops renewing: its 1 s lease runs out
    swept = b->remove_unheld_idle(500);
  }
  EXPECT_EQ(swept, std::vector<std::string>{"idle-held"});
  EXPECT_FALSE(a->write(SavePose{"idle-held", "late"}, held)) << "a wrote a removed row";
}
#endif

}  // namespace
}  // namespace tp::server
