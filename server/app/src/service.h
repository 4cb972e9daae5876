// Service: the registry of sessions and everything around them that is not a socket: creation
// from uploads, samples and documents, lookup by id + token, deletion, persistence (restore at
// start, full saves on structural changes, pose and activity saves every `save_interval`), idle
// expiry (on the last activity, which is persisted: it holds across restarts).
//
// Durability: a structural change is acknowledged only once written (else `store_unavailable`,
// kept in memory and retried by the background pass); a deletion is written before the session
// leaves memory. Writes of one session are ordered (one writer at a time, a version per row),
// and a session that was deleted or replaced is never written again: no write brings an old
// session back after a restart.
// Tests drive it directly; the transports (http_routes, ws_*) only translate.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <span>
#include <string>
#include <thread>

#include "metrics.h"
#include "samples.h"
#include "session.h"
#include "session_store.h"
#include "worker_pool.h"

namespace tp::server {

struct ServiceOptions {
  SessionLimits session;
  std::int64_t max_faces = 2'000'000;
  std::size_t max_sessions = 64;
  std::chrono::seconds idle_timeout{86400};
  std::chrono::milliseconds save_interval{500};
  int workers = 2;
  std::string data_dir;  // empty: no persistence
};

class Service {
 public:
  Service(ServiceOptions options, Metrics& metrics);
  ~Service();
  Service(const Service&) = delete;
  Service& operator=(const Service&) = delete;

  // Loads the persisted sessions; returns how many were restored (the others are logged).
  std::size_t restore();

  // `token`, when given, receives the new session's bearer token: the only time it is known in
  // clear (the service keeps its hash).
  Expected<std::shared_ptr<Session>> create_from_bytes(std::span<const std::uint8_t> bytes,
                                                       MeshFormat format,
                                                       std::string* token = nullptr);
  Expected<std::shared_ptr<Session>> create_from_sample(const std::string& name,
                                                        std::string* token = nullptr);
  // Replaces the session with one built from the document (same id and token); the old one's
  // listeners are closed. Nothing changes on error.
  Expected<std::shared_ptr<Session>> replace_with_document(const std::shared_ptr<Session>& session,
                                                           const protocol::SessionDoc& doc);

  // nullptr when the id is unknown or the token wrong (indistinguishable on purpose).
  std::shared_ptr<Session> find(const std::string& id, const std::string& token);
  // Deletes it from the store, then from memory. A store failure keeps it (store_unavailable).
  MaybeError remove(const std::shared_ptr<Session>& session);
  // Saves the whole session: store_unavailable when the write failed (retried in the
  // background), not_found when it was deleted or replaced meanwhile (nothing written).
  MaybeError persist(const Session& session);
  // For /ready: no store, or the store takes a write now and the last write succeeded.
  bool store_ready();

  std::size_t session_count() const;
  std::size_t worker_queue_depth() { return workers_.queued(); }
  std::size_t worker_failures() { return workers_.failed_jobs(); }
  nlohmann::json samples() { return samples_.list(); }
  // Deletes sessions idle for longer than the timeout (no clients, no calls); returns how many.
  std::size_t expire_idle(std::chrono::steady_clock::time_point now);
  // Saves poses that changed since their last save.
  void save_poses();
  // Stops the background thread and the workers, saves what is unsaved. Idempotent.
  void shutdown();

 private:
  Expected<std::shared_ptr<Session>> build(std::string id, std::string token,
                                           std::span<const std::uint8_t> bytes, MeshFormat format);
  MaybeError admit() const;
  void insert(const std::shared_ptr<Session>& session);
  void discard(const std::shared_ptr<Session>& session);
  bool is_current(const Session& session) const;
  MaybeError write_locked(const Session& session);  // persist_mutex_ held
  protocol::Error store_error(const std::string& id, const std::exception& e);
  void save_light(const std::shared_ptr<Session>& session);
  void background();

  ServiceOptions options_;
  Metrics& metrics_;
  WorkerPool workers_;
  SampleLibrary samples_;
  std::unique_ptr<SessionStore> store_;

  // Lock order: persist_mutex_, then mutex_.
  std::mutex persist_mutex_;         // one store writer: snapshot, current check and write together
  std::uint64_t write_version_ = 0;  // persist_mutex_: the version of the last row written
  std::atomic<bool> store_failed_{false};  // the last write failed

  mutable std::mutex mutex_;
  std::map<std::string, std::shared_ptr<Session>> sessions_;
  std::map<std::string, std::uint64_t> saved_pose_version_;
  std::map<std::string, std::int64_t> saved_activity_;  // Unix seconds
  std::set<std::string> unsaved_;  // structural save failed: retried by the background pass

  std::mutex background_mutex_;
  std::condition_variable background_wake_;
  bool stopping_ = false;
  std::thread background_;
};

}  // namespace tp::server
