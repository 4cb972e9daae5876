// Persistence: sessions in one SQLite database (`--data DIR`/sessions.db), so they survive a
// restart. Each write is one transaction (atomic: a crash leaves the old or the new row, never a
// mix); WAL journal. Structural writes (a new session, skeleton, weights, document, delete) are
// synchronous=FULL: acknowledged means on disk, also across a power loss. Poses and last
// activity are saved apart (small, frequent) with synchronous=NORMAL: a power loss (not a
// kill -9) can roll back the last ones. Rows carry a version; a save never replaces a newer
// row. Tokens are stored as their hash (token_hash.h). Every failure throws
// std::runtime_error. Schema version 1 (PRAGMA user_version; version 0 databases, with tokens
// in clear and no version or activity columns, are migrated on open).
#pragma once

#include <cstdint>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

struct sqlite3;

namespace tp::server {

struct StoredSession {
  std::string id;
  std::string token_hash;
  std::vector<std::uint8_t> mesh_drc;   // Draco mesh, float32 positions (mesh_codec.h)
  std::optional<std::string> skeleton;  // skeleton document JSON
  bool weights = false;
  std::string pose;              // pose document JSON
  std::uint64_t version = 0;     // the service's write counter: larger is newer
  std::int64_t last_active = 0;  // Unix seconds of the last client activity
};

// What the service needs to know of a stored session before loading it (no mesh, no weights).
struct StoredEntry {
  std::string id;
  std::string token_hash;
  std::int64_t last_active = 0;
};

class SessionStore {
 public:
  // Opens (creating) DIR/sessions.db; throws std::runtime_error when it cannot.
  explicit SessionStore(const std::string& directory);
  ~SessionStore();
  SessionStore(const SessionStore&) = delete;
  SessionStore& operator=(const SessionStore&) = delete;

  // Inserts the row, or replaces it unless the stored one has a larger version.
  void save(const StoredSession& session);
  // Updates an existing row only (never brings a deleted session back).
  void save_pose(const std::string& id, const std::string& pose);
  void save_activity(const std::string& id, std::int64_t last_active);
  void remove(const std::string& id);
  // Every stored session, most recently active first: cheap (no blobs), for the index at start.
  std::vector<StoredEntry> index();
  // One stored session in full; nullopt when there is no such row.
  std::optional<StoredSession> load(const std::string& id);
  // The largest version stored (the service continues its counter from it).
  std::uint64_t max_version();
  // Whether a write could start now (takes and releases the write lock).
  bool writable();

 private:
  void exec(const char* sql);
  void migrate();
  void synchronous(bool full);

  std::mutex mutex_;
  sqlite3* db_ = nullptr;
  bool full_ = false;
};

}  // namespace tp::server
