// The PostgreSQL session store, shared by the replicas of a cluster (`--store
// postgresql://user@host:port/db`, a libpq connection URI): the rows of session_store.h (the same
// as SQLite's, the mesh as bytea) and the leases of leases.h in the same rows (`owner`,
// `lease_epoch`, `lease_until`, `handoff_to`), so a write and its fencing condition are one
// statement.
// Lease times are the database server's clock (now()), so replicas need no clock agreement.
// One connection, one statement at a time (a mutex), parameterised queries only; a broken
// connection is reset before the next statement. Each statement is its own transaction.
#pragma once

#include <chrono>
#include <mutex>

#include "session_store.h"

struct pg_conn;

namespace tp::server {

class PostgresStore final : public SessionStore, public Leases {
 public:
  // Connects and creates the table if needed; throws std::runtime_error when it cannot.
  PostgresStore(const std::string& url, std::chrono::seconds lease);
  ~PostgresStore() override;
  PostgresStore(const PostgresStore&) = delete;
  PostgresStore& operator=(const PostgresStore&) = delete;

  bool write(const StoreWrite& op, const Lease& lease) override;
  std::vector<StoredEntry> index() override;
  std::optional<StoredEntry> entry(const std::string& id) override;
  std::optional<StoredSession> load(const std::string& id) override;
  std::uint64_t max_version() override;
  bool writable() override;

  bool shared() const override { return true; }
  std::optional<Lease> claim(const std::string& id, const std::string& replica) override;
  std::vector<RenewedLease> renew(const std::string& replica,
                                  const std::vector<std::pair<std::string, Lease>>& held) override;
  std::vector<std::string> handoff_requests(const std::string& replica) override;
  void request_handoff(const std::string& id, const std::string& replica) override;
  void release(const std::string& id, const Lease& lease) override;
  std::vector<std::string> remove_unheld_idle(std::int64_t active_before) override;

 private:
  class Result;
  struct Param {
    std::string value;
    bool null = false;
    bool binary = false;
  };
  // Runs one statement (connection reset first if it broke); throws on failure.
  Result run(const char* sql, const std::vector<Param>& params);
  bool change(const char* sql, const std::vector<Param>& params);
  static std::vector<Param> contents(const StoredSession& s);
  static std::vector<Param> with(std::vector<Param> first, const std::vector<Param>& second,
                                 const std::vector<Param>& third);

  std::mutex mutex_;
  pg_conn* conn_ = nullptr;
  const std::string lease_seconds_;
};

}  // namespace tp::server
