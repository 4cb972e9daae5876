// Persistence: sessions in one SQLite database (`--data DIR`/sessions.db), so they survive a
// restart. Each write is one transaction (atomic: a crash leaves the old or the new row, never a
// mix); WAL journal, synchronous=NORMAL. Poses are saved apart from the rest (small, frequent).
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
  std::string token;
  std::vector<std::uint8_t> mesh_drc;   // Draco mesh, float32 positions (mesh_codec.h)
  std::optional<std::string> skeleton;  // skeleton document JSON
  bool weights = false;
  std::string pose;  // pose document JSON
};

class SessionStore {
 public:
  // Opens (creating) DIR/sessions.db; throws std::runtime_error when it cannot.
  explicit SessionStore(const std::string& directory);
  ~SessionStore();
  SessionStore(const SessionStore&) = delete;
  SessionStore& operator=(const SessionStore&) = delete;

  void save(const StoredSession& session);  // insert or replace the whole row
  void save_pose(const std::string& id, const std::string& pose);
  void remove(const std::string& id);
  std::vector<StoredSession> load_all();

 private:
  void exec(const char* sql);

  std::mutex mutex_;
  sqlite3* db_ = nullptr;
};

}  // namespace tp::server
