// SQLite session store.
#include "sqlite_store.h"

#include <sqlite3.h>
#include <sys/stat.h>

#include <filesystem>
#include <stdexcept>
#include <utility>

#include "token_hash.h"

namespace tp::server {
namespace {

class Statement {
 public:
  Statement(sqlite3* db, const char* sql) : db_(db) {
    if (sqlite3_prepare_v2(db, sql, -1, &stmt_, nullptr) != SQLITE_OK) {
      throw std::runtime_error(std::string("sqlite prepare: ") + sqlite3_errmsg(db));
    }
  }
  ~Statement() { sqlite3_finalize(stmt_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  void text(int i, const std::string& v) {
    sqlite3_bind_text(stmt_, i, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT);
  }
  void blob(int i, const std::vector<std::uint8_t>& v) {
    sqlite3_bind_blob(stmt_, i, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT);
  }
  void integer(int i, std::int64_t v) { sqlite3_bind_int64(stmt_, i, v); }
  void null(int i) { sqlite3_bind_null(stmt_, i); }
  bool step() {
    int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    throw std::runtime_error(std::string("sqlite step: ") + sqlite3_errmsg(db_));
  }
  std::string column_text(int i) {
    const auto* p = reinterpret_cast<const char*>(sqlite3_column_text(stmt_, i));
    return p ? std::string(p, static_cast<std::size_t>(sqlite3_column_bytes(stmt_, i)))
             : std::string();
  }
  bool column_null(int i) { return sqlite3_column_type(stmt_, i) == SQLITE_NULL; }
  std::vector<std::uint8_t> column_blob(int i) {
    const auto* p = static_cast<const std::uint8_t*>(sqlite3_column_blob(stmt_, i));
    return p ? std::vector<std::uint8_t>(p, p + sqlite3_column_bytes(stmt_, i))
             : std::vector<std::uint8_t>();
  }
  std::int64_t column_int(int i) { return sqlite3_column_int64(stmt_, i); }

 private:
  sqlite3* db_;
  sqlite3_stmt* stmt_ = nullptr;
};

}  // namespace

SqliteStore::SqliteStore(const std::string& directory) {
  std::filesystem::create_directories(directory);
  const std::string path = (std::filesystem::path(directory) / "sessions.db").string();
  if (sqlite3_open(path.c_str(), &db_) != SQLITE_OK) {
    std::string message = db_ ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    throw std::runtime_error("cannot open " + path + ": " + message);
  }
  ::chmod(path.c_str(), 0600);
  sqlite3_busy_timeout(db_, 5000);
  exec("PRAGMA journal_mode=WAL");
  synchronous(true);
  exec(
      "CREATE TABLE IF NOT EXISTS sessions ("
      " id TEXT PRIMARY KEY, token TEXT NOT NULL, mesh BLOB NOT NULL,"
      " skeleton TEXT, weights INTEGER NOT NULL, pose TEXT NOT NULL)");
  migrate();
}

SqliteStore::~SqliteStore() { sqlite3_close(db_); }

void SqliteStore::exec(const char* sql) {
  char* error = nullptr;
  if (sqlite3_exec(db_, sql, nullptr, nullptr, &error) != SQLITE_OK) {
    std::string message = error ? error : "unknown error";
    sqlite3_free(error);
    throw std::runtime_error("sqlite: " + message);
  }
}

void SqliteStore::synchronous(bool full) {
  if (full == full_) return;
  exec(full ? "PRAGMA synchronous=FULL" : "PRAGMA synchronous=NORMAL");
  full_ = full;
}

// Version 0 -> 1: tokens hashed, `version` and `last_active` columns (0: unknown; restore
// counts an unknown activity as now).
void SqliteStore::migrate() {
  Statement get(db_, "PRAGMA user_version");
  get.step();
  if (get.column_int(0) >= 1) return;
  exec("BEGIN IMMEDIATE");
  try {
    exec("ALTER TABLE sessions ADD COLUMN version INTEGER NOT NULL DEFAULT 0");
    exec("ALTER TABLE sessions ADD COLUMN last_active INTEGER NOT NULL DEFAULT 0");
    std::vector<std::pair<std::string, std::string>> tokens;
    {
      Statement st(db_, "SELECT id, token FROM sessions");
      while (st.step()) tokens.emplace_back(st.column_text(0), st.column_text(1));
    }
    for (const auto& [id, token] : tokens) {
      Statement up(db_, "UPDATE sessions SET token = ?2 WHERE id = ?1");
      up.text(1, id);
      up.text(2, token_hash(token));
      up.step();
    }
    exec("PRAGMA user_version=1");
    exec("COMMIT");
  } catch (...) {
    sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
}

namespace {

void bind_contents(Statement& st, const StoredSession& s) {
  st.text(1, s.id);
  st.text(2, s.token_hash);
  st.blob(3, s.mesh_drc);
  if (s.skeleton) {
    st.text(4, *s.skeleton);
  } else {
    st.null(4);
  }
  st.integer(5, s.weights ? 1 : 0);
  st.text(6, s.pose);
  st.integer(7, static_cast<std::int64_t>(s.version));
  st.integer(8, s.last_active);
}

}  // namespace

template <typename Bind>
bool SqliteStore::change(const char* sql, bool full, Bind bind) {
  std::lock_guard lock(mutex_);
  synchronous(full);
  Statement st(db_, sql);
  bind(st);
  st.step();
  return sqlite3_changes(db_) > 0;
}

// Structural writes (rows, deletion) are synchronous=FULL; poses and activity NORMAL.
bool SqliteStore::write(const StoreWrite& op, const Lease&) {
  return std::visit(
      Overloaded{
          [&](const InsertRow& w) {
            return change(
                "INSERT INTO sessions (id, token, mesh, skeleton, weights, pose, version,"
                " last_active) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8) ON CONFLICT(id) DO NOTHING",
                true, [&](Statement& st) { bind_contents(st, w.row); });
          },
          [&](const UpdateRow& w) {
            return change(
                "UPDATE sessions SET token = ?2, mesh = ?3, skeleton = ?4, weights = ?5,"
                " pose = ?6, version = ?7, last_active = ?8 WHERE id = ?1 AND version <= ?7",
                true, [&](Statement& st) { bind_contents(st, w.row); });
          },
          [&](const SavePose& w) {
            return change("UPDATE sessions SET pose = ?2 WHERE id = ?1", false, [&](Statement& st) {
              st.text(1, w.id);
              st.text(2, w.pose);
            });
          },
          [&](const SaveActivity& w) {
            return change("UPDATE sessions SET last_active = ?2 WHERE id = ?1", false,
                          [&](Statement& st) {
                            st.text(1, w.id);
                            st.integer(2, w.last_active);
                          });
          },
          [&](const RemoveRow& w) {
            return change("DELETE FROM sessions WHERE id = ?1", true,
                          [&](Statement& st) { st.text(1, w.id); });
          },
      },
      op);
}

std::vector<StoredEntry> SqliteStore::index() {
  std::lock_guard lock(mutex_);
  Statement st(db_, "SELECT id, token, last_active FROM sessions ORDER BY last_active DESC");
  std::vector<StoredEntry> out;
  while (st.step()) out.push_back({st.column_text(0), st.column_text(1), st.column_int(2)});
  return out;
}

std::optional<StoredEntry> SqliteStore::entry(const std::string& id) {
  std::lock_guard lock(mutex_);
  Statement st(db_, "SELECT id, token, last_active FROM sessions WHERE id = ?1");
  st.text(1, id);
  if (!st.step()) return std::nullopt;
  return StoredEntry{st.column_text(0), st.column_text(1), st.column_int(2)};
}

std::optional<StoredSession> SqliteStore::load(const std::string& id) {
  std::lock_guard lock(mutex_);
  Statement st(db_,
               "SELECT id, token, mesh, skeleton, weights, pose, version, last_active"
               " FROM sessions WHERE id = ?1");
  st.text(1, id);
  if (!st.step()) return std::nullopt;
  StoredSession s;
  s.id = st.column_text(0);
  s.token_hash = st.column_text(1);
  s.mesh_drc = st.column_blob(2);
  if (!st.column_null(3)) s.skeleton = st.column_text(3);
  s.weights = st.column_int(4) != 0;
  s.pose = st.column_text(5);
  s.version = static_cast<std::uint64_t>(st.column_int(6));
  s.last_active = st.column_int(7);
  return s;
}

std::uint64_t SqliteStore::max_version() {
  std::lock_guard lock(mutex_);
  Statement st(db_, "SELECT COALESCE(MAX(version), 0) FROM sessions");
  st.step();
  return static_cast<std::uint64_t>(st.column_int(0));
}

bool SqliteStore::writable() {
  // A write in progress holds the mutex, and says itself whether it worked.
  std::unique_lock lock(mutex_, std::try_to_lock);
  if (!lock.owns_lock()) return true;
  sqlite3_busy_timeout(db_, 0);
  const bool ok = sqlite3_exec(db_, "BEGIN IMMEDIATE", nullptr, nullptr, nullptr) == SQLITE_OK;
  if (ok) sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
  sqlite3_busy_timeout(db_, 5000);
  return ok;
}

}  // namespace tp::server
