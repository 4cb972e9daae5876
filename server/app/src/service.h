// Service: the registry of sessions and everything around them that is not a socket: creation
// from uploads, samples and documents, lookup by id + token, deletion, persistence (restore at
// start, full saves on structural changes, pose saves every `save_interval`), idle expiry.
// Tests drive it directly; the transports (http_routes, ws_*) only translate.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <map>
#include <memory>
#include <mutex>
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

  Expected<std::shared_ptr<Session>> create_from_bytes(std::span<const std::uint8_t> bytes,
                                                       MeshFormat format);
  Expected<std::shared_ptr<Session>> create_from_sample(const std::string& name);
  // Replaces the session with one built from the document (same id and token); the old one's
  // listeners are closed. Nothing changes on error.
  Expected<std::shared_ptr<Session>> replace_with_document(const std::shared_ptr<Session>& session,
                                                           const protocol::SessionDoc& doc);

  // nullptr when the id is unknown or the token wrong (indistinguishable on purpose).
  std::shared_ptr<Session> find(const std::string& id, const std::string& token);
  void remove(const std::shared_ptr<Session>& session);
  void persist(const Session& session);

  std::size_t session_count() const;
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
  void background();

  ServiceOptions options_;
  Metrics& metrics_;
  WorkerPool workers_;
  SampleLibrary samples_;
  std::unique_ptr<SessionStore> store_;

  mutable std::mutex mutex_;
  std::map<std::string, std::shared_ptr<Session>> sessions_;
  std::map<std::string, std::uint64_t> saved_pose_version_;

  std::mutex background_mutex_;
  std::condition_variable background_wake_;
  bool stopping_ = false;
  std::thread background_;
};

}  // namespace tp::server
