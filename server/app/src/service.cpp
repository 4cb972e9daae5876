// Session registry and expiry (persistence: service_persistence.cpp; leases: service_leases.cpp;
// restore: service_restore.cpp).
#include "service.h"

#include <algorithm>
#include <tuple>

#ifdef TENSEPOSE_HAVE_POSTGRES
#include "postgres_store.h"
#endif

#include "activity_clock.h"
#include "ids.h"
#include "log.h"
#include "sqlite_store.h"
#include "tensepose/bridge/error_convert.h"
#include "token_hash.h"

namespace tp::server {
namespace {

using protocol::Error;
using protocol::ErrorCode;
using SteadyClock = std::chrono::steady_clock;

// The rows, and the leases of a store shared by replicas (a store for one replica, or none, owns
// every session: SoleOwner).
std::pair<std::shared_ptr<SessionStore>, std::shared_ptr<Leases>> open_store(
    const ServiceOptions& options) {
  if (!options.store_url.empty()) {
#ifdef TENSEPOSE_HAVE_POSTGRES
    auto shared = std::make_shared<PostgresStore>(options.store_url, options.lease);
    return {shared, shared};
#else
    throw std::runtime_error("this build has no PostgreSQL store (libpq was not found)");
#endif
  }
  std::shared_ptr<SessionStore> rows;
  if (!options.data_dir.empty()) rows = std::make_shared<SqliteStore>(options.data_dir);
  return {std::move(rows), std::make_shared<SoleOwner>()};
}

}  // namespace

Service::Service(ServiceOptions options, Metrics& metrics)
    : options_(std::move(options)),
      metrics_(metrics),
      workers_(options_.workers, options_.worker_nice) {
  std::tie(store_, ownership_) = open_store(options_);
  if (store_) write_version_ = store_->max_version();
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
  if (restorer_.joinable()) restorer_.join();
  workers_.stop();
  save_poses();
  release_all();
}

void Service::background() {
  auto last_expiry = SteadyClock::now();
  auto last_renewal = last_expiry;
  std::unique_lock lock(background_mutex_);
  while (!stopping_) {
    background_wake_.wait_for(lock, options_.save_interval);
    if (stopping_) break;
    lock.unlock();
    try {
      save_poses();
      auto now = SteadyClock::now();
      if (shared() && now - last_renewal >= options_.lease / 3) {
        renew_leases();
        last_renewal = now;
      } else {
        hand_over_requested();
      }
      if (now - last_expiry > std::chrono::seconds(5)) {
        expire_idle(now);
        last_expiry = now;
      }
    } catch (const std::exception& e) {
      log_event("error", "background_exception", {{"what", e.what()}});
    }
    lock.lock();
  }
}

MaybeError Service::admit() const {
  std::lock_guard lock(mutex_);
  if (sessions_.size() + pending_.size() >= options_.max_sessions) {
    return Error{ErrorCode::kTooManySessions,
                 "the server holds " + std::to_string(options_.max_sessions) + " sessions already",
                 ""};
  }
  return std::nullopt;
}

protocol::Result<std::shared_ptr<Session>> Service::build(std::string id, std::string token_hash,
                                                          std::span<const std::uint8_t> bytes,
                                                          MeshFormat format) {
  LoadOptions load;
  load.max_faces = options_.max_faces;
  auto loaded = load_mesh_bytes(bytes, format, load);
  if (!loaded.is_ok()) return bridge::to_error(loaded.error());
  if (loaded->mesh.num_faces() == 0) {
    return Error{ErrorCode::kInvalidArgument, "the mesh has no faces", ""};
  }
  auto session = make_session(std::move(id), std::move(token_hash), std::move(loaded.value()));
  if (!session) return session;
  session.value()->request_frame();
  return session;
}

std::size_t Service::estimated_bytes(const Mesh& mesh) {
  return static_cast<std::size_t>(mesh.num_vertices()) * kBytesPerVertex +
         static_cast<std::size_t>(mesh.num_faces()) * kBytesPerFace;
}

protocol::Result<std::shared_ptr<Session>> Service::make_session(std::string id,
                                                                 std::string token_hash,
                                                                 LoadedMesh loaded) {
  // The store keeps positions as float32 (drc_mesh.h). The session works on exactly those, so
  // that a restored session segments, weights and poses as it did before the restart.
  loaded.mesh.positions = loaded.mesh.positions.cast<float>().cast<double>();
  const std::size_t bytes = estimated_bytes(loaded.mesh);
  if (options_.memory_budget_bytes > 0) {
    std::size_t used = budget_used_->load();
    do {
      if (used + bytes > options_.memory_budget_bytes) {
        return Error{ErrorCode::kMemoryBudget,
                     "this session needs about " + std::to_string(bytes >> 20) +
                         " MB, and the server's memory budget has " +
                         std::to_string((options_.memory_budget_bytes -
                                         std::min(used, options_.memory_budget_bytes)) >>
                                        20) +
                         " MB left",
                     ""};
      }
    } while (!budget_used_->compare_exchange_weak(used, used + bytes));
  } else {
    budget_used_->fetch_add(bytes);
  }
  // The estimate is given back when the session's memory is: when its last holder lets go.
  return std::shared_ptr<Session>(
      new Session(std::move(id), std::move(token_hash), std::move(loaded), options_.session,
                  workers_, metrics_),
      [used = budget_used_, bytes](Session* session) {
        delete session;
        used->fetch_sub(bytes);
      });
}

void Service::insert(const std::shared_ptr<Session>& session) {
  std::lock_guard lock(mutex_);
  sessions_[session->id()] = session;
}

void Service::forget_locked(const std::string& id) {
  sessions_.erase(id);
  saved_pose_version_.erase(id);
  saved_activity_.erase(id);
  unsaved_.erase(id);
  leases_.erase(id);
}

// A new session whose first save failed: it was never acknowledged, so it goes.
void Service::discard(const std::shared_ptr<Session>& session) {
  {
    std::lock_guard lock(mutex_);
    auto it = sessions_.find(session->id());
    if (it != sessions_.end() && it->second == session) forget_locked(session->id());
  }
  session->close_listeners("deleted");
}

bool Service::is_current(const Session& session) const {
  std::lock_guard lock(mutex_);
  auto it = sessions_.find(session.id());
  return it != sessions_.end() && it->second.get() == &session;
}

protocol::Result<std::shared_ptr<Session>> Service::create_from_bytes(
    std::span<const std::uint8_t> bytes, MeshFormat format, std::string* token) {
  if (auto error = admit()) return *error;
  const std::string clear = new_token();
  auto session = build(new_session_id(options_.id_prefix), token_hash(clear), bytes, format);
  if (!session) return session;
  insert(session.value());
  if (auto error = persist_new(*session.value())) {
    discard(session.value());
    return *error;
  }
  if (token) *token = clear;
  return session;
}

protocol::Result<std::shared_ptr<Session>> Service::create_from_sample(const std::string& name,
                                                                       std::string* token) {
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
  const std::string clear = new_token();
  auto made =
      make_session(new_session_id(options_.id_prefix), token_hash(clear), std::move(loaded));
  if (!made) return made;
  auto session = made.value();
  auto skeleton = session->set_skeleton(sample->skeleton);
  if (!skeleton) return skeleton.error();
  auto weights = session->compute_weights({});
  if (!weights) return weights.error();
  insert(session);
  if (auto error = persist_new(*session)) {
    discard(session);
    return *error;
  }
  if (token) *token = clear;
  return session;
}

protocol::Result<std::shared_ptr<Session>> Service::replace_with_document(
    const std::shared_ptr<Session>& old, const protocol::SessionDoc& doc) {
  auto session = build(old->id(), old->token_hash(), doc.mesh_drc, MeshFormat::kDrc);
  if (!session) {
    Error e = session.error();
    e.path = "/mesh/data";
    return e;
  }
  if (auto error = session.value()->load_document_state(doc)) return *error;
  session.value()->touch_at(old->last_active());
  {
    std::lock_guard order(persist_mutex_);
    {
      std::lock_guard lock(mutex_);
      auto it = sessions_.find(old->id());
      if (it == sessions_.end() || it->second != old) {
        return Error{ErrorCode::kNotFound, "no such session", ""};
      }
      it->second = session.value();
    }
    old->close_listeners("replaced");
    if (store_) {
      if (auto error = write_locked(*session.value())) return *error;
    }
  }
  return session;
}

protocol::Result<std::shared_ptr<Session>> Service::lookup(const std::string& id,
                                                           const std::string& token) {
  // Memory and the pending index in one look: two looks could miss a stored session that the
  // restore moved from one to the other in between.
  Located found = locate(id);
  std::shared_ptr<Session> session = found.session;
  // Compare even for unknown ids, so both cases take the same time.
  static const std::string kNobody(64, '\0');
  const std::string expected = session                      ? session->token_hash()
                               : found.pending_hash.empty() ? kNobody
                                                            : found.pending_hash;
  const bool match = constant_time_equal(expected, token_hash(token));
  if (session && match && lease_lapsed(id)) {
    renew_leases();  // drops it when another replica took it over meanwhile
    session = in_memory(id);
    if (session && lease_lapsed(id)) {
      return Error{ErrorCode::kStoreUnavailable,
                   "the session store cannot confirm this replica still holds the session", ""};
    }
  }
  if (!session && shared()) {
    auto loaded = load_claimed(id, token);
    if (!loaded) return loaded;
    session = loaded.value();
  } else if (!session && match) {  // pending: loaded now
    auto loaded = load_pending(id);
    if (!loaded) return loaded;
    session = loaded.value();
  } else if (!session || !match) {
    return Error{ErrorCode::kNotFound, "no such session", ""};
  }
  session->touch();
  return session;
}

std::shared_ptr<Session> Service::find(const std::string& id, const std::string& token) {
  auto session = lookup(id, token);
  return session ? session.value() : nullptr;
}

std::string Service::issue_stream_ticket(const Session& session) {
  return tickets_.issue(session.id(), SteadyClock::now());
}

std::shared_ptr<Session> Service::redeem_stream_ticket(const std::string& id,
                                                       const std::string& ticket) {
  if (!tickets_.redeem(id, ticket, SteadyClock::now())) return nullptr;
  std::shared_ptr<Session> session = in_memory(id);
  if (session) session->touch();
  return session;
}

MaybeError Service::remove(const std::shared_ptr<Session>& session) {
  {
    std::lock_guard order(persist_mutex_);
    if (!is_current(*session)) return std::nullopt;
    if (store_) {
      try {
        if (!store_->write(RemoveRow{session->id()}, lease_of(session->id())) && shared()) {
          return fenced(*session);
        }
        store_failed_ = false;
      } catch (const std::exception& e) {
        return store_error(session->id(), e);
      }
    }
    std::lock_guard lock(mutex_);
    forget_locked(session->id());
  }
  session->cancel();  // a weights computation of it stops now instead of running to its end
  session->close_listeners("deleted");
  return std::nullopt;
}

std::size_t Service::session_count() const {
  std::lock_guard lock(mutex_);
  return sessions_.size();
}

std::size_t Service::expire_idle(SteadyClock::time_point now) {
  std::vector<std::shared_ptr<Session>> idle;
  {
    std::lock_guard lock(mutex_);
    for (const auto& [id, session] : sessions_) {
      if (session->listener_count() == 0 && now - session->last_active() > options_.idle_timeout) {
        idle.push_back(session);
      }
    }
  }
  std::size_t removed = expire_pending();
  for (const auto& session : idle) {
    if (remove(session)) continue;  // the store failed: tried again next pass
    log_event("info", "session_expired", {{"session", session->id()}});
    ++removed;
  }
  if (shared()) removed += expire_unheld();
  metrics_.add(Metrics::Counter::kSessionsExpired, removed);
  return removed;
}

}  // namespace tp::server
