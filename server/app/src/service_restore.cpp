// Service restore: the persisted sessions back into memory after the ports are bound, so a
// restart answers /health at once. At start only the index is read (ids, token hashes, last
// activity; no meshes): sessions idle for longer than the timeout are deleted, the others are
// pending. A pending session is loaded (mesh decoded, skeleton built, weights recomputed) on its
// first authenticated request, or by one background thread, most recently active first, while
// fewer than --max-sessions are loaded. Pending sessions hold their slot (new sessions are
// refused while loaded + pending reach the limit); those beyond the limit stay in the store and
// load on their first request once a slot is free (503 too_many_sessions until then, and
// memory_budget while the budget has no room for it). A restored session keeps its persisted
// last activity, so expiry holds across restarts.
#include <ctime>

#include "activity_clock.h"
#include "ids.h"
#include "log.h"
#include "service.h"

namespace tp::server {
namespace {

using protocol::Error;
using protocol::ErrorCode;

// A stored row as a session document (mesh, skeleton, weights flag, pose).
protocol::Result<protocol::SessionDoc> document_of(StoredSession& stored) {
  protocol::SessionDoc doc;
  doc.mesh_drc = std::move(stored.mesh_drc);
  doc.weights = stored.weights;
  if (stored.skeleton) {
    auto json = protocol::parse_json(*stored.skeleton);
    if (!json) return json.error();
    auto skeleton = protocol::skeleton_from_json(json.value());
    if (!skeleton) return skeleton.error();
    doc.skeleton = std::move(skeleton.value());
  }
  auto json = protocol::parse_json(stored.pose);
  if (!json) return json.error();
  auto pose = protocol::pose_from_json(json.value());
  if (!pose) return pose.error();
  doc.pose = std::move(pose.value());
  return doc;
}

}  // namespace

std::size_t Service::index_stored() {
  if (!store_ || shared()) return 0;  // a shared store's sessions load on demand
  const std::int64_t now = static_cast<std::int64_t>(std::time(nullptr));
  std::vector<StoredEntry> entries;
  try {
    entries = store_->index();
  } catch (const std::exception& e) {
    store_error("", e);
    return 0;
  }
  std::lock_guard lock(mutex_);
  for (StoredEntry& entry : entries) {
    if (entry.last_active > 0 && now - entry.last_active > options_.idle_timeout.count()) {
      try {
        store_->write(RemoveRow{entry.id},
                      Lease{options_.replica_id, 0});  // mutex_ held: not lease_of
        log_event("info", "session_expired", {{"session", entry.id}, {"at", "restore"}});
        metrics_.add(Metrics::Counter::kSessionsExpired);
      } catch (const std::exception& e) {
        store_error(entry.id, e);
      }
      continue;
    }
    if (entry.last_active <= 0) entry.last_active = now;
    pending_order_.push_back(entry.id);
    pending_.emplace(entry.id, std::move(entry));
  }
  return pending_.size();
}

void Service::start_restore() {
  restorer_ = std::thread([this] {
    std::vector<std::string> order;
    {
      std::lock_guard lock(mutex_);
      order = pending_order_;
    }
    for (const std::string& id : order) {
      {
        std::lock_guard lock(background_mutex_);
        if (stopping_) return;
      }
      {
        std::lock_guard lock(mutex_);
        if (sessions_.size() >= options_.max_sessions) return;
      }
      (void)load_pending(id);  // failures are logged and counted there
    }
  });
}

std::size_t Service::restore() {
  index_stored();
  start_restore();
  restorer_.join();
  std::lock_guard lock(mutex_);
  return sessions_.size();
}

std::size_t Service::restore_pending() const {
  std::lock_guard lock(mutex_);
  return pending_.size();
}

Service::Located Service::locate(const std::string& id) const {
  std::lock_guard lock(mutex_);
  if (auto it = sessions_.find(id); it != sessions_.end()) return {it->second, ""};
  auto it = pending_.find(id);
  return {nullptr, it != pending_.end() ? it->second.token_hash : ""};
}

std::size_t Service::expire_pending() {
  const std::int64_t now = static_cast<std::int64_t>(std::time(nullptr));
  std::vector<std::string> idle;
  {
    std::lock_guard lock(mutex_);
    for (const auto& [id, entry] : pending_) {
      if (now - entry.last_active > options_.idle_timeout.count()) idle.push_back(id);
    }
  }
  std::size_t removed = 0;
  for (const std::string& id : idle) {
    StoredEntry entry;
    {
      std::lock_guard lock(mutex_);
      auto it = pending_.find(id);
      // Loaded or being loaded meanwhile: it expires as a loaded session.
      if (it == pending_.end() || loading_.contains(id)) continue;
      entry = std::move(it->second);
      pending_.erase(it);
    }
    try {
      store_->write(RemoveRow{id}, lease_of(id));
    } catch (const std::exception& e) {
      store_error(id, e);
      std::lock_guard lock(mutex_);
      pending_.emplace(id, std::move(entry));  // tried again next pass
      continue;
    }
    log_event("info", "session_expired", {{"session", id}, {"at", "pending"}});
    ++removed;
  }
  return removed;
}

protocol::Result<std::shared_ptr<Session>> Service::load_pending(const std::string& id) {
  StoredEntry entry;
  {
    std::unique_lock lock(mutex_);
    loaded_.wait(lock, [&] { return !loading_.contains(id); });
    if (auto it = sessions_.find(id); it != sessions_.end()) return it->second;
    auto it = pending_.find(id);
    if (it == pending_.end()) return Error{ErrorCode::kNotFound, "no such session", ""};
    if (sessions_.size() >= options_.max_sessions) {
      return Error{ErrorCode::kTooManySessions,
                   "the server holds " + std::to_string(options_.max_sessions) +
                       " sessions already: this stored one loads when a slot is free",
                   ""};
    }
    entry = it->second;  // stays pending (its token still opens it) until loaded
    loading_.insert(id);
  }
  protocol::Result<std::shared_ptr<Session>> result =
      Error{ErrorCode::kNotFound, "the session was deleted meanwhile", ""};
  try {
    result = load_stored(entry);
  } catch (const std::exception& e) {
    result = store_error(id, e);
  }
  // A store failure or a spent memory budget leaves it pending (tried again on its next
  // request); any other failure is final.
  const bool final_failure = !result && result.error().code != ErrorCode::kStoreUnavailable &&
                             result.error().code != ErrorCode::kMemoryBudget;
  if (final_failure && result.error().code != ErrorCode::kNotFound) {
    metrics_.add(Metrics::Counter::kRestoreFailures);
    log_event("error", "restore_failed", {{"session", id}, {"message", result.error().message}});
  }
  {
    std::lock_guard lock(mutex_);
    if (final_failure) pending_.erase(id);
    loading_.erase(id);
  }
  loaded_.notify_all();
  return result;
}

protocol::Result<std::shared_ptr<Session>> Service::load_stored(const StoredEntry& entry,
                                                                const std::optional<Held>& held) {
  auto stored = store_->load(entry.id);
  if (!stored) return Error{ErrorCode::kNotFound, "the session was deleted meanwhile", ""};
  auto doc = document_of(*stored);
  if (!doc) return doc.error();
  auto session = build(stored->id, stored->token_hash, doc.value().mesh_drc, MeshFormat::kDrc);
  if (!session) return session.error();
  if (auto error = session.value()->load_document_state(doc.value())) return *error;
  session.value()->touch_at(steady_of(entry.last_active));
  {
    // Another replica may have counted further: this one's next write must not look older.
    std::lock_guard order(persist_mutex_);
    write_version_ = std::max(write_version_, stored->version);
  }
  std::lock_guard lock(mutex_);
  pending_.erase(entry.id);
  sessions_[entry.id] = session.value();
  leases_[entry.id] = held.value_or(
      Held{Lease{options_.replica_id, 0}, std::chrono::steady_clock::time_point::max()});
  saved_pose_version_[entry.id] = session.value()->pose_version();
  saved_activity_[entry.id] = entry.last_active;
  return session;
}

}  // namespace tp::server
