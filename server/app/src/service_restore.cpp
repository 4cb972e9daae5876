// Service::restore: the persisted sessions back into memory at start. Sessions idle for longer
// than the timeout (by their persisted last activity) are deleted instead; the others keep
// that last activity, so expiry holds across restarts.
#include <ctime>

#include "activity_clock.h"
#include "log.h"
#include "service.h"

namespace tp::server {
namespace {

// A stored row as a session document (mesh, skeleton, weights flag, pose).
Expected<protocol::SessionDoc> document_of(StoredSession& stored) {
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

std::size_t Service::restore() {
  if (!store_) return 0;
  std::size_t restored = 0;
  const std::int64_t now = static_cast<std::int64_t>(std::time(nullptr));
  for (StoredSession& stored : store_->load_all()) {
    if (stored.last_active > 0 && now - stored.last_active > options_.idle_timeout.count()) {
      try {
        store_->remove(stored.id);
        log_event("info", "session_expired", {{"session", stored.id}, {"at", "restore"}});
      } catch (const std::exception& e) {
        store_error(stored.id, e);
      }
      continue;
    }
    const std::int64_t last_active = stored.last_active > 0 ? stored.last_active : now;
    auto doc = document_of(stored);
    MaybeError error;
    if (doc) {
      auto session = build(stored.id, stored.token_hash, doc.value().mesh_drc, MeshFormat::kDrc);
      if (session) {
        error = session.value()->load_document_state(doc.value());
        if (!error) {
          session.value()->touch_at(steady_of(last_active));
          insert(session.value());
          std::lock_guard lock(mutex_);
          saved_pose_version_[stored.id] = session.value()->pose_version();
          saved_activity_[stored.id] = last_active;
          ++restored;
          continue;
        }
      } else {
        error = session.error();
      }
    } else {
      error = doc.error();
    }
    metrics_.add(Metrics::Counter::kRestoreFailures);
    log_event("error", "restore_failed", {{"session", stored.id}, {"message", error->message}});
  }
  return restored;
}

}  // namespace tp::server
