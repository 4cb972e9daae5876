// The SQLite session store (session_store.h): sessions in one database (`--data DIR`/sessions.db),
// so they survive a restart of the one replica that uses it (it owns every session: the service
// pairs it with SoleOwner, leases.h, and it ignores the lease of a write). Each write is one
// transaction (atomic: a crash leaves the old or the new row, never a mix); WAL journal. Structural
// writes (a new session, skeleton, weights, document, delete) are synchronous=FULL: acknowledged
// means on disk, also across a power loss. Poses and last activity are saved apart (small,
// frequent) with synchronous=NORMAL: a power loss (not a kill -9) can roll back the last ones.
// Schema version 1 (PRAGMA user_version; version 0 databases, with tokens in clear and no version
// or activity columns, are migrated on open).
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

  bool write(const StoreWrite& op, const Lease& lease) override;
  std::vector<StoredEntry> index() override;
  std::optional<StoredEntry> entry(const std::string& id) override;
  std::optional<StoredSession> load(const std::string& id) override;
  std::uint64_t max_version() override;
  bool writable() override;

 private:
  void exec(const char* sql);
  void migrate();
  void synchronous(bool full);
  // Runs one write statement (synchronous=FULL when `full`); `bind` binds its parameters.
  // Whether it changed a row.
  template <typename Bind>
  bool change(const char* sql, bool full, Bind bind);

  std::mutex mutex_;
  sqlite3* db_ = nullptr;
  bool full_ = false;
};

}  // namespace tp::server
