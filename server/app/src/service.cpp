// Session registry, persistence and expiry.
#include "service.h"

#include "ids.h"
#include "log.h"
#include "tensepose/bridge/error_convert.h"

namespace tp::server {
namespace {

using protocol::Error;
using protocol::ErrorCode;

}  // namespace

Service::Service(ServiceOptions options, Metrics& metrics)
    : options_(std::move(options)), metrics_(metrics), workers_(options_.workers) {
  if (!options_.data_dir.empty()) store_ = std::make_unique<SessionStore>(options_.data_dir);
  background_ = std::thread([this] { background(); });
}

Service::~Service() { shutdown(); }

void Service::shutdown() {
  {
    std::lock_guard lock(background_mutex_);
    if (stopping_) return;
    stopping_ = true;
  }
  background_wake_.notify_all();
  if (background_.joinable()) background_.join();
  workers_.stop();
  save_poses();
}

void Service::background() {
  auto last_expiry = std::chrono::steady_clock::now();
  std::unique_lock lock(background_mutex_);
  while (!stopping_) {
    background_wake_.wait_for(lock, options_.save_interval);
    if (stopping_) break;
    lock.unlock();
    save_poses();
    auto now = std::chrono::steady_clock::now();
    if (now - last_expiry > std::chrono::seconds(5)) {
      expire_idle(now);
      last_expiry = now;
    }
    lock.lock();
  }
}

MaybeError Service::admit() const {
  std::lock_guard lock(mutex_);
  if (sessions_.size() >= options_.max_sessions) {
    return Error{ErrorCode::kTooManySessions,
                 "the server holds " + std::to_string(options_.max_sessions) + " sessions already",
                 ""};
  }
  return std::nullopt;
}

Expected<std::shared_ptr<Session>> Service::build(std::string id, std::string token,
                                                  std::span<const std::uint8_t> bytes,
                                                  MeshFormat format) {
  LoadOptions load;
  load.max_faces = options_.max_faces;
  auto loaded = load_mesh_bytes(bytes, format, load);
  if (!loaded.is_ok()) return bridge::to_error(loaded.status());
  if (loaded->mesh.num_faces() == 0) {
    return Error{ErrorCode::kInvalidArgument, "the mesh has no faces", ""};
  }
  auto session =
      std::make_shared<Session>(std::move(id), std::move(token), std::move(loaded.value()),
                                options_.session, workers_, metrics_);
  session->request_frame();
  return session;
}

void Service::insert(const std::shared_ptr<Session>& session) {
  std::lock_guard lock(mutex_);
  sessions_[session->id()] = session;
}

Expected<std::shared_ptr<Session>> Service::create_from_bytes(std::span<const std::uint8_t> bytes,
                                                              MeshFormat format) {
  if (auto error = admit()) return *error;
  auto session = build(new_session_id(), new_token(), bytes, format);
  if (!session) return session;
  insert(session.value());
  persist(*session.value());
  return session;
}

Expected<std::shared_ptr<Session>> Service::create_from_sample(const std::string& name) {
  auto sample = samples_.find(name);
  if (!sample) return Error{ErrorCode::kNotFound, "no sample '" + name + "'", "/sample"};
  if (auto error = admit()) return *error;
  if (sample->shape.mesh.num_faces() > options_.max_faces) {
    return Error{ErrorCode::kLimitExceeded,
                 "the sample has more than " + std::to_string(options_.max_faces) + " faces",
                 "/sample"};
  }
  LoadedMesh loaded;
  loaded.mesh = sample->shape.mesh;
  loaded.report.input_vertices = loaded.mesh.num_vertices();
  loaded.report.input_faces = loaded.mesh.num_faces();
  loaded.report.components = 1;
  auto session = std::make_shared<Session>(new_session_id(), new_token(), std::move(loaded),
                                           options_.session, workers_, metrics_);
  auto skeleton = session->set_skeleton(sample->skeleton);
  if (!skeleton) return skeleton.error();
  auto weights = session->compute_weights({});
  if (!weights) return weights.error();
  insert(session);
  persist(*session);
  return session;
}

Expected<std::shared_ptr<Session>> Service::replace_with_document(
    const std::shared_ptr<Session>& old, const protocol::SessionDoc& doc) {
  auto session = build(old->id(), old->token(), doc.mesh_drc, MeshFormat::kDrc);
  if (!session) {
    Error e = session.error();
    e.path = "/mesh/data";
    return e;
  }
  if (auto error = session.value()->load_document_state(doc)) return *error;
  {
    std::lock_guard lock(mutex_);
    auto it = sessions_.find(old->id());
    if (it == sessions_.end() || it->second != old) {
      return Error{ErrorCode::kNotFound, "no such session", ""};
    }
    it->second = session.value();
  }
  old->close_listeners("replaced");
  persist(*session.value());
  return session;
}

std::size_t Service::restore() {
  if (!store_) return 0;
  std::size_t restored = 0;
  for (StoredSession& stored : store_->load_all()) {
    protocol::SessionDoc doc;
    doc.mesh_drc = std::move(stored.mesh_drc);
    doc.weights = stored.weights;
    MaybeError error;
    if (stored.skeleton) {
      auto json = protocol::parse_json(*stored.skeleton);
      auto skeleton = json ? protocol::skeleton_from_json(json.value())
                           : protocol::Parsed<protocol::SkeletonDoc>(json.error());
      if (skeleton) {
        doc.skeleton = std::move(skeleton.value());
      } else {
        error = skeleton.error();
      }
    }
    if (!error) {
      auto json = protocol::parse_json(stored.pose);
      auto pose = json ? protocol::pose_from_json(json.value())
                       : protocol::Parsed<protocol::PoseDoc>(json.error());
      if (pose) {
        doc.pose = std::move(pose.value());
      } else {
        error = pose.error();
      }
    }
    if (!error) {
      auto session = build(stored.id, stored.token, doc.mesh_drc, MeshFormat::kDrc);
      if (session) {
        error = session.value()->load_document_state(doc);
        if (!error) {
          insert(session.value());
          std::lock_guard lock(mutex_);
          saved_pose_version_[stored.id] = session.value()->pose_version();
          ++restored;
          continue;
        }
      } else {
        error = session.error();
      }
    }
    log_event("error", "restore_failed", {{"session", stored.id}, {"message", error->message}});
  }
  return restored;
}

std::shared_ptr<Session> Service::find(const std::string& id, const std::string& token) {
  std::shared_ptr<Session> session;
  {
    std::lock_guard lock(mutex_);
    auto it = sessions_.find(id);
    if (it != sessions_.end()) session = it->second;
  }
  // Compare even for unknown ids, so both cases take the same time.
  static const std::string kNobody(43, '\0');
  const bool match = constant_time_equal(session ? session->token() : kNobody, token);
  if (!session || !match) return nullptr;
  session->touch();
  return session;
}

void Service::remove(const std::shared_ptr<Session>& session) {
  {
    std::lock_guard lock(mutex_);
    auto it = sessions_.find(session->id());
    if (it == sessions_.end() || it->second != session) return;
    sessions_.erase(it);
    saved_pose_version_.erase(session->id());
  }
  if (store_) {
    try {
      store_->remove(session->id());
    } catch (const std::exception& e) {
      log_event("error", "store_failed", {{"session", session->id()}, {"message", e.what()}});
    }
  }
  session->close_listeners("deleted");
}

void Service::persist(const Session& session) {
  if (!store_) return;
  protocol::SessionDoc doc = session.document();
  StoredSession stored;
  stored.id = session.id();
  stored.token = session.token();
  stored.mesh_drc = std::move(doc.mesh_drc);
  if (doc.skeleton) stored.skeleton = protocol::to_json(*doc.skeleton).dump();
  stored.weights = doc.weights;
  stored.pose = protocol::to_json(doc.pose).dump();
  const std::uint64_t version = session.pose_version();
  try {
    store_->save(stored);
    std::lock_guard lock(mutex_);
    saved_pose_version_[session.id()] = version;
  } catch (const std::exception& e) {
    log_event("error", "store_failed", {{"session", session.id()}, {"message", e.what()}});
  }
}

void Service::save_poses() {
  if (!store_) return;
  std::vector<std::shared_ptr<Session>> dirty;
  {
    std::lock_guard lock(mutex_);
    for (const auto& [id, session] : sessions_) {
      if (saved_pose_version_[id] != session->pose_version()) dirty.push_back(session);
    }
  }
  for (const auto& session : dirty) {
    const std::uint64_t version = session->pose_version();
    try {
      store_->save_pose(session->id(), session->pose_json()["pose"].dump());
      std::lock_guard lock(mutex_);
      saved_pose_version_[session->id()] = version;
    } catch (const std::exception& e) {
      log_event("error", "store_failed", {{"session", session->id()}, {"message", e.what()}});
    }
  }
}

std::size_t Service::session_count() const {
  std::lock_guard lock(mutex_);
  return sessions_.size();
}

std::size_t Service::expire_idle(std::chrono::steady_clock::time_point now) {
  std::vector<std::shared_ptr<Session>> idle;
  {
    std::lock_guard lock(mutex_);
    for (const auto& [id, session] : sessions_) {
      if (session->listener_count() == 0 && now - session->last_active() > options_.idle_timeout) {
        idle.push_back(session);
      }
    }
  }
  for (const auto& session : idle) {
    log_event("info", "session_expired", {{"session", session->id()}});
    remove(session);
  }
  return idle.size();
}

}  // namespace tp::server
