// The SQLite session store (session_store.h): sessions in one database (`--data DIR`/sessions.db),
// so they survive a restart of the one replica that uses it (it owns every session: leases are
// trivially its own and never fence). Each write is one transaction (atomic: a crash leaves the
// old or the new row, never a mix); WAL journal. Structural writes (a new session, skeleton,
// weights, document, delete) are synchronous=FULL: acknowledged means on disk, also across a
// power loss. Poses and last activity are saved apart (small, frequent) with
// synchronous=NORMAL: a power loss (not a kill -9) can roll back the last ones. Schema version 1
// (PRAGMA user_version; version 0 databases, with tokens in clear and no version or activity
// columns, are migrated on open).
#pragma once

#include <mutex>

#include "session_store.h"

struct sqlite3;

namespace tp::server {

class SqliteStore final : public SessionStore {
 public:
  // Opens (creating) DIR/sessions.db; throws std::runtime_error when it cannot.
  explicit SqliteStore(const std::string& directory);
  ~SqliteStore() override;
  SqliteStore(const SqliteStore&) = delete;
  SqliteStore& operator=(const SqliteStore&) = delete;

  bool shared() const override { return false; }
  bool insert(const StoredSession& session, const Lease& lease) override;
  bool update(const StoredSession& session, const Lease& lease) override;
  bool save_pose(const std::string& id, const std::string& pose, const Lease& lease) override;
  bool save_activity(const std::string& id, std::int64_t last_active, const Lease& lease) override;
  bool remove(const std::string& id, const Lease& lease) override;
  std::vector<StoredEntry> index() override;
  std::optional<StoredEntry> entry(const std::string& id) override;
  std::optional<StoredSession> load(const std::string& id) override;
  std::uint64_t max_version() override;
  bool writable() override;
  std::optional<Lease> claim(const std::string& id, const std::string& replica) override;
  std::vector<RenewedLease> renew(const std::string& replica,
                                  const std::vector<std::pair<std::string, Lease>>& held) override;
  std::vector<std::string> handoff_requests(const std::string&) override { return {}; }
  void request_handoff(const std::string&, const std::string&) override {}
  void release(const std::string&, const Lease&) override {}

 private:
  void exec(const char* sql);
  void migrate();
  void synchronous(bool full);
  // Whether the last statement changed a row.
  bool changed();
  // A pose or activity write (synchronous=NORMAL) of row `id` (?1); `bind` binds the rest.
  template <typename Bind>
  bool light_update(const char* sql, const std::string& id, Bind bind);

  std::mutex mutex_;
  sqlite3* db_ = nullptr;
  bool full_ = false;
};

}  // namespace tp::server
