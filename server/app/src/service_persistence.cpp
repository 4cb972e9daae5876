// Service's writes to the store: a session's row (new or updated, conditional on its lease),
// the light saves of pose and last activity every flush, and what a failed write means for the
// client (store_unavailable, retried at the next flush) or for this replica (fenced: the
// session moved).
#include <algorithm>

#include "activity_clock.h"
#include "log.h"
#include "service.h"

namespace tp::server {

using protocol::Error;
using protocol::ErrorCode;
using SteadyClock = std::chrono::steady_clock;

Error Service::store_error(const std::string& id, const std::exception& e) {
  log_event("error", "store_failed", {{"session", id}, {"message", e.what()}});
  metrics_.add(Metrics::Counter::kStoreErrors);
  store_failed_ = true;
  return Error{ErrorCode::kStoreUnavailable,
               "the session store could not save this change: it holds in memory for now and "
               "is saved when the store works again",
               ""};
}

MaybeError Service::persist(const Session& session) {
  if (!store_) return std::nullopt;
  std::lock_guard order(persist_mutex_);
  if (!is_current(session)) {
    if (shared() && !in_memory(session.id())) {
      return Error{ErrorCode::kSessionMoving,
                   "the session moved to another replica meanwhile: retry there", ""};
    }
    return Error{ErrorCode::kNotFound, "the session was deleted or replaced meanwhile", ""};
  }
  return write_locked(session);
}

MaybeError Service::persist_new(const Session& session) {
  if (!store_) return std::nullopt;
  std::lock_guard order(persist_mutex_);
  return write_locked(session, true);
}

MaybeError Service::write_locked(const Session& session, bool fresh) {
  const std::uint64_t pose_version = session.pose_version();  // before the snapshot
  protocol::SessionDoc doc = session.document();
  const std::uint64_t version = write_version_ + 1;
  const std::int64_t last_active = wall_seconds(session.last_active());
  StoredSession stored;
  stored.id = session.id();
  stored.token_hash = session.token_hash();
  stored.mesh_drc = std::move(doc.mesh_drc);
  if (doc.skeleton) stored.skeleton = protocol::to_json(*doc.skeleton).dump();
  stored.weights = doc.weights;
  stored.pose = protocol::to_json(doc.pose).dump();
  stored.version = version;
  stored.last_active = last_active;
  // A new row is held from its first write: epoch 1 (claims bump it), renewed from then on.
  const Lease lease = fresh ? Lease{options_.replica_id, shared() ? 1 : 0} : lease_of(session.id());
  const auto start = SteadyClock::now();
  bool written = false;
  try {
    written = store_->write(
        fresh ? StoreWrite{InsertRow{std::move(stored)}} : StoreWrite{UpdateRow{std::move(stored)}},
        lease);
  } catch (const std::exception& e) {
    std::lock_guard lock(mutex_);
    unsaved_.insert(session.id());
    return store_error(session.id(), e);
  }
  if (!written && shared()) return fenced(session);
  write_version_ = version;
  store_failed_ = false;
  std::lock_guard lock(mutex_);
  if (fresh) leases_[session.id()] = Held{lease, start + options_.lease};
  saved_pose_version_[session.id()] = pose_version;
  saved_activity_[session.id()] = last_active;
  unsaved_.erase(session.id());
  return std::nullopt;
}

bool Service::store_ready() {
  if (!store_) return true;
  return !store_failed_.load() && store_->writable();
}

// The pose and the last activity of one session, if they changed since saved.
void Service::save_light(const std::shared_ptr<Session>& session) {
  // Activity is saved in steps: a restart may expire a session up to one step early.
  const std::int64_t step = std::clamp<std::int64_t>(options_.idle_timeout.count() / 10, 1, 60);
  std::lock_guard order(persist_mutex_);
  if (!is_current(*session)) return;
  const std::uint64_t version = session->pose_version();
  const std::int64_t active = wall_seconds(session->last_active());
  std::uint64_t saved_version;
  std::int64_t saved_active;
  {
    std::lock_guard lock(mutex_);
    saved_version = saved_pose_version_[session->id()];
    saved_active = saved_activity_[session->id()];
  }
  try {
    const Lease lease = lease_of(session->id());
    if (saved_version != version) {
      const SavePose save{session->id(), protocol::to_json(session->pose().pose).dump()};
      if (!store_->write(save, lease) && shared()) {
        fenced(*session);
        return;
      }
      std::lock_guard lock(mutex_);
      saved_pose_version_[session->id()] = version;
    }
    if (active - saved_active >= step) {
      if (!store_->write(SaveActivity{session->id(), active}, lease) && shared()) {
        fenced(*session);
        return;
      }
      std::lock_guard lock(mutex_);
      saved_activity_[session->id()] = active;
    }
  } catch (const std::exception& e) {
    store_error(session->id(), e);
  }
}

void Service::save_poses() {
  if (!store_) return;
  std::vector<std::shared_ptr<Session>> all, unsaved;
  {
    std::lock_guard lock(mutex_);
    for (const auto& [id, session] : sessions_) {
      (unsaved_.contains(id) ? unsaved : all).push_back(session);
    }
  }
  for (const auto& session : unsaved) persist(*session);
  for (const auto& session : all) save_light(session);
}

}  // namespace tp::server
