// PostgreSQL session store: libpq, text results (bytea unescaped), the mesh sent as binary.
#include "postgres_store.h"

#include <libpq-fe.h>

#include <stdexcept>

namespace tp::server {

class PostgresStore::Result {
 public:
  explicit Result(PGresult* result) : result_(result) {}
  ~Result() { PQclear(result_); }
  Result(Result&& other) noexcept : result_(other.result_) { other.result_ = nullptr; }
  Result(const Result&) = delete;
  Result& operator=(const Result&) = delete;
  Result& operator=(Result&&) = delete;

  bool ok() const {
    const ExecStatusType status = PQresultStatus(result_);
    return status == PGRES_COMMAND_OK || status == PGRES_TUPLES_OK;
  }
  int rows() const { return PQntuples(result_); }
  bool changed() const {
    const char* n = PQcmdTuples(result_);
    return n != nullptr && n[0] != '\0' && std::string(n) != "0";
  }
  bool null(int row, int column) const { return PQgetisnull(result_, row, column) != 0; }
  std::string text(int row, int column) const {
    return std::string(PQgetvalue(result_, row, column),
                       static_cast<std::size_t>(PQgetlength(result_, row, column)));
  }
  std::int64_t integer(int row, int column) const { return std::stoll(text(row, column)); }
  std::vector<std::uint8_t> bytes(int row, int column) const {
    std::size_t length = 0;
    unsigned char* raw = PQunescapeBytea(
        reinterpret_cast<const unsigned char*>(PQgetvalue(result_, row, column)), &length);
    if (raw == nullptr) throw std::runtime_error("postgresql: cannot decode a bytea value");
    std::vector<std::uint8_t> out(raw, raw + length);
    PQfreemem(raw);
    return out;
  }

 private:
  PGresult* result_;
};

namespace {

// "{"a","b"}": a PostgreSQL array literal of the strings.
std::string array_literal(const std::vector<std::string>& items) {
  std::string out = "{";
  for (const std::string& item : items) {
    if (out.size() > 1) out += ',';
    out += '"';
    for (char c : item) {
      if (c == '"' || c == '\\') out += '\\';
      out += c;
    }
    out += '"';
  }
  return out + "}";
}

std::string bytes_of(const std::vector<std::uint8_t>& v) { return std::string(v.begin(), v.end()); }

const char* const kSchema[] = {
    "SELECT pg_advisory_lock(16)",  // replicas starting together create the table once
    "CREATE TABLE IF NOT EXISTS sessions ("
    " id text PRIMARY KEY, token text NOT NULL, mesh bytea NOT NULL, skeleton text,"
    " weights boolean NOT NULL, pose text NOT NULL, version bigint NOT NULL,"
    " last_active bigint NOT NULL, owner text, lease_epoch bigint NOT NULL DEFAULT 0,"
    " lease_until timestamptz, handoff_to text)",
    "CREATE INDEX IF NOT EXISTS sessions_owner ON sessions (owner)",
    "CREATE INDEX IF NOT EXISTS sessions_last_active ON sessions (last_active)",
    "SELECT pg_advisory_unlock(16)",
};

}  // namespace

PostgresStore::PostgresStore(const std::string& url, std::chrono::seconds lease)
    : lease_seconds_(std::to_string(lease.count())) {
  conn_ = PQconnectdb(url.c_str());
  if (conn_ == nullptr || PQstatus(conn_) != CONNECTION_OK) {
    std::string message = conn_ ? PQerrorMessage(conn_) : "out of memory";
    PQfinish(conn_);
    throw std::runtime_error("cannot connect to the PostgreSQL store: " + message);
  }
  PQsetNoticeProcessor(
      conn_, [](void*, const char*) {}, nullptr);  // "already exists, skipping"
  for (const char* sql : kSchema) run(sql, {});
}

PostgresStore::~PostgresStore() { PQfinish(conn_); }

PostgresStore::Result PostgresStore::run(const char* sql, const std::vector<Param>& params) {
  if (PQstatus(conn_) != CONNECTION_OK) PQreset(conn_);
  std::vector<const char*> values;
  std::vector<int> lengths, formats;
  for (const Param& p : params) {
    values.push_back(p.null ? nullptr : p.value.data());
    lengths.push_back(static_cast<int>(p.value.size()));
    formats.push_back(p.binary ? 1 : 0);
  }
  Result result(PQexecParams(conn_, sql, static_cast<int>(params.size()), nullptr, values.data(),
                             lengths.data(), formats.data(), 0));
  if (!result.ok()) {
    throw std::runtime_error(std::string("postgresql: ") + PQerrorMessage(conn_));
  }
  return result;
}

bool PostgresStore::change(const char* sql, const std::vector<Param>& params) {
  std::lock_guard lock(mutex_);
  return run(sql, params).changed();
}

// $1..$8: a row's contents, in the column order of kSchema.
std::vector<PostgresStore::Param> PostgresStore::contents(const StoredSession& s) {
  return {{s.id},
          {s.token_hash},
          {bytes_of(s.mesh_drc), false, true},
          {s.skeleton.value_or(""), !s.skeleton.has_value()},
          {s.weights ? "true" : "false"},
          {s.pose},
          {std::to_string(s.version)},
          {std::to_string(s.last_active)}};
}

// `first`, then `second`, then `third`: the parameters $1.. of one statement.
std::vector<PostgresStore::Param> PostgresStore::with(std::vector<Param> first,
                                                      const std::vector<Param>& second,
                                                      const std::vector<Param>& third) {
  first.insert(first.end(), second.begin(), second.end());
  first.insert(first.end(), third.begin(), third.end());
  return first;
}

// Every write but the insert is conditional on the row being held by `lease` ($owner, $epoch).
bool PostgresStore::write(const StoreWrite& op, const Lease& lease) {
  const std::vector<Param> held{{lease.owner}, {std::to_string(lease.epoch)}};
  return std::visit(
      Overloaded{
          [&](const InsertRow& w) {
            return change(
                "INSERT INTO sessions (id, token, mesh, skeleton, weights, pose, version,"
                " last_active, owner, lease_epoch, lease_until) VALUES ($1, $2, $3, $4,"
                " $5::boolean, $6, $7::bigint, $8::bigint, $9, $10::bigint,"
                " now() + $11::bigint * interval '1 second') ON CONFLICT (id) DO NOTHING",
                with(contents(w.row), held, {{lease_seconds_}}));
          },
          [&](const UpdateRow& w) {
            return change(
                "UPDATE sessions SET token = $2, mesh = $3, skeleton = $4, weights = $5::boolean,"
                " pose = $6, version = $7::bigint, last_active = $8::bigint WHERE id = $1"
                " AND owner = $9 AND lease_epoch = $10::bigint AND version <= $7::bigint",
                with(contents(w.row), held, {}));
          },
          [&](const SavePose& w) {
            return change(
                "UPDATE sessions SET pose = $4 WHERE id = $3 AND owner = $1"
                " AND lease_epoch = $2::bigint",
                with(held, {{w.id}, {w.pose}}, {}));
          },
          [&](const SaveActivity& w) {
            return change(
                "UPDATE sessions SET last_active = $4::bigint WHERE id = $3 AND owner = $1"
                " AND lease_epoch = $2::bigint",
                with(held, {{w.id}, {std::to_string(w.last_active)}}, {}));
          },
          [&](const RemoveRow& w) {
            return change(
                "DELETE FROM sessions WHERE id = $3 AND owner = $1"
                " AND lease_epoch = $2::bigint",
                with(held, {{w.id}}, {}));
          },
      },
      op);
}

std::vector<StoredEntry> PostgresStore::index() {
  std::lock_guard lock(mutex_);
  Result r = run("SELECT id, token, last_active FROM sessions ORDER BY last_active DESC", {});
  std::vector<StoredEntry> out;
  for (int i = 0; i < r.rows(); ++i) out.push_back({r.text(i, 0), r.text(i, 1), r.integer(i, 2)});
  return out;
}

std::optional<StoredEntry> PostgresStore::entry(const std::string& id) {
  std::lock_guard lock(mutex_);
  Result r = run("SELECT id, token, last_active FROM sessions WHERE id = $1", {{id}});
  if (r.rows() == 0) return std::nullopt;
  return StoredEntry{r.text(0, 0), r.text(0, 1), r.integer(0, 2)};
}

std::optional<StoredSession> PostgresStore::load(const std::string& id) {
  std::lock_guard lock(mutex_);
  Result r =
      run("SELECT id, token, mesh, skeleton, weights, pose, version, last_active FROM sessions"
          " WHERE id = $1",
          {{id}});
  if (r.rows() == 0) return std::nullopt;
  StoredSession s;
  s.id = r.text(0, 0);
  s.token_hash = r.text(0, 1);
  s.mesh_drc = r.bytes(0, 2);
  if (!r.null(0, 3)) s.skeleton = r.text(0, 3);
  s.weights = r.text(0, 4) == "t";
  s.pose = r.text(0, 5);
  s.version = static_cast<std::uint64_t>(r.integer(0, 6));
  s.last_active = r.integer(0, 7);
  return s;
}

std::uint64_t PostgresStore::max_version() {
  std::lock_guard lock(mutex_);
  return static_cast<std::uint64_t>(
      run("SELECT COALESCE(MAX(version), 0) FROM sessions", {}).integer(0, 0));
}

bool PostgresStore::writable() {
  std::unique_lock lock(mutex_, std::try_to_lock);
  if (!lock.owns_lock()) return true;  // a statement in progress says itself whether it worked
  try {
    run("SELECT 1", {});
    return true;
  } catch (const std::exception&) {
    return false;
  }
}

std::optional<Lease> PostgresStore::claim(const std::string& id, const std::string& replica) {
  std::lock_guard lock(mutex_);
  Result r =
      run("UPDATE sessions SET owner = $2, lease_epoch = lease_epoch + 1,"
          " lease_until = now() + $3::bigint * interval '1 second', handoff_to = NULL"
          " WHERE id = $1 AND (owner IS NULL OR lease_until IS NULL OR lease_until < now())"
          " RETURNING lease_epoch",
          {{id}, {replica}, {lease_seconds_}});
  if (r.rows() == 0) return std::nullopt;
  return Lease{replica, r.integer(0, 0)};
}

std::vector<RenewedLease> PostgresStore::renew(
    const std::string& replica, const std::vector<std::pair<std::string, Lease>>& held) {
  if (held.empty()) return {};
  std::vector<std::string> ids, epochs;
  for (const auto& [id, lease] : held) {
    ids.push_back(id);
    epochs.push_back(std::to_string(lease.epoch));
  }
  std::lock_guard lock(mutex_);
  Result r =
      run("UPDATE sessions s SET lease_until = now() + $2::bigint * interval '1 second'"
          " FROM unnest($3::text[], $4::bigint[]) AS h(id, epoch)"
          " WHERE s.id = h.id AND s.lease_epoch = h.epoch AND s.owner = $1"
          " RETURNING s.id, s.handoff_to IS NOT NULL",
          {{replica}, {lease_seconds_}, {array_literal(ids)}, {array_literal(epochs)}});
  std::vector<RenewedLease> out;
  for (int i = 0; i < r.rows(); ++i) out.push_back({r.text(i, 0), r.text(i, 1) == "t"});
  return out;
}

std::vector<std::string> PostgresStore::handoff_requests(const std::string& replica) {
  std::lock_guard lock(mutex_);
  Result r =
      run("SELECT id FROM sessions WHERE owner = $1 AND handoff_to IS NOT NULL", {{replica}});
  std::vector<std::string> out;
  for (int i = 0; i < r.rows(); ++i) out.push_back(r.text(i, 0));
  return out;
}

void PostgresStore::request_handoff(const std::string& id, const std::string& replica) {
  change("UPDATE sessions SET handoff_to = $2 WHERE id = $1 AND owner IS DISTINCT FROM $2",
         {{id}, {replica}});
}

void PostgresStore::release(const std::string& id, const Lease& lease) {
  change(
      "UPDATE sessions SET owner = NULL, lease_until = NULL, handoff_to = NULL"
      " WHERE id = $1 AND owner = $2 AND lease_epoch = $3::bigint",
      {{id}, {lease.owner}, {std::to_string(lease.epoch)}});
}

// A claim of the same row waits for this statement or this one re-checks its lease after the
// claim committed (row locks), so a session is never deleted under a replica that just took it.
std::vector<std::string> PostgresStore::remove_unheld_idle(std::int64_t active_before) {
  std::lock_guard lock(mutex_);
  Result r =
      run("DELETE FROM sessions WHERE last_active > 0 AND last_active < $1::bigint"
          " AND (owner IS NULL OR lease_until IS NULL OR lease_until < now()) RETURNING id",
          {{std::to_string(active_before)}});
  std::vector<std::string> out;
  for (int i = 0; i < r.rows(); ++i) out.push_back(r.text(i, 0));
  return out;
}

}  // namespace tp::server
