// Service ownership in a shared store (service.h, leases.h): claiming a session on its
// first request here, asking its holder for a handoff, renewing the leases held, handing over
// the sessions other replicas asked for, dropping the ones whose writes were fenced or whose
// leases were taken over, and expiring the idle sessions nobody holds. With SQLite every lease
// is this replica's and none of this acts.
#include <ctime>

#include "ids.h"
#include "log.h"
#include "service.h"
#include "token_hash.h"

namespace tp::server {
namespace {

using protocol::Error;
using protocol::ErrorCode;
using SteadyClock = std::chrono::steady_clock;

}  // namespace

std::shared_ptr<Session> Service::in_memory(const std::string& id) const {
  std::lock_guard lock(mutex_);
  auto it = sessions_.find(id);
  return it != sessions_.end() ? it->second : nullptr;
}

Lease Service::lease_of(const std::string& id) const {
  std::lock_guard lock(mutex_);
  auto it = leases_.find(id);
  return it != leases_.end() ? it->second.lease : Lease{options_.replica_id, 0};
}

bool Service::lease_lapsed(const std::string& id) const {
  if (!shared()) return false;
  std::lock_guard lock(mutex_);
  auto it = leases_.find(id);
  return it != leases_.end() && SteadyClock::now() > it->second.until;
}

void Service::drop_moved(const Session& session, const char* why) {
  {
    std::lock_guard lock(mutex_);
    auto it = sessions_.find(session.id());
    if (it == sessions_.end() || it->second.get() != &session) return;
    forget_locked(session.id());
  }
  session.close_listeners("moved", true);
  log_event("info", "session_moved", {{"session", session.id()}, {"why", why}});
}

Error Service::fenced(const Session& session) {
  metrics_.add(Metrics::Counter::kFencedWrites);
  log_event("warn", "store_write_fenced",
            {{"session", session.id()}, {"epoch", lease_of(session.id()).epoch}});
  drop_moved(session, "fenced");
  return Error{ErrorCode::kSessionMoving,
               "another replica took this session over: this change was not saved here; retry", ""};
}

protocol::Result<std::shared_ptr<Session>> Service::load_claimed(const std::string& id,
                                                                 const std::string& token) {
  if (!is_session_id(id)) return Error{ErrorCode::kNotFound, "no such session", ""};
  std::optional<StoredEntry> entry;
  try {
    entry = store_->entry(id);
  } catch (const std::exception& e) {
    return store_error(id, e);
  }
  static const std::string kNobody(64, '\0');
  const bool match = constant_time_equal(entry ? entry->token_hash : kNobody, token_hash(token));
  if (!entry || !match) return Error{ErrorCode::kNotFound, "no such session", ""};
  {
    std::unique_lock lock(mutex_);
    loaded_.wait(lock, [&] { return !loading_.contains(id); });
    if (auto it = sessions_.find(id); it != sessions_.end()) return it->second;
    if (sessions_.size() >= options_.max_sessions) {
      return Error{
          ErrorCode::kTooManySessions,
          "this replica holds " + std::to_string(options_.max_sessions) + " sessions already", ""};
    }
    loading_.insert(id);
  }
  protocol::Result<std::shared_ptr<Session>> result = claim_and_load(*entry);
  {
    std::lock_guard lock(mutex_);
    loading_.erase(id);
  }
  loaded_.notify_all();
  return result;
}

protocol::Result<std::shared_ptr<Session>> Service::claim_and_load(const StoredEntry& entry) {
  const auto start = SteadyClock::now();
  std::optional<Lease> lease;
  try {
    lease = ownership_->claim(entry.id, options_.replica_id);
    if (!lease) {
      ownership_->request_handoff(entry.id, options_.replica_id);
      return Error{ErrorCode::kSessionMoving,
                   "another replica holds this session and is asked to hand it over: retry", ""};
    }
  } catch (const std::exception& e) {
    return store_error(entry.id, e);
  }
  protocol::Result<std::shared_ptr<Session>> loaded =
      Error{ErrorCode::kNotFound, "the session was deleted meanwhile", ""};
  try {
    loaded = load_stored(entry, Held{*lease, start + options_.lease});
  } catch (const std::exception& e) {
    loaded = store_error(entry.id, e);
  }
  if (loaded) {
    log_event("info", "session_claimed", {{"session", entry.id}, {"epoch", lease->epoch}});
    return loaded;
  }
  if (loaded.error().code != ErrorCode::kStoreUnavailable &&
      loaded.error().code != ErrorCode::kMemoryBudget) {
    metrics_.add(Metrics::Counter::kRestoreFailures);
    log_event("error", "restore_failed",
              {{"session", entry.id}, {"message", loaded.error().message}});
  }
  try {
    ownership_->release(entry.id, *lease);  // another replica (or a later request) may load it
  } catch (const std::exception& e) {
    store_error(entry.id, e);
  }
  return loaded;
}

void Service::renew_leases() {
  if (!shared()) return;
  std::vector<std::pair<std::string, Lease>> held;
  {
    std::lock_guard lock(mutex_);
    for (const auto& [id, h] : leases_) held.emplace_back(id, h.lease);
  }
  const auto start = SteadyClock::now();
  std::vector<RenewedLease> renewed;
  try {
    renewed = ownership_->renew(options_.replica_id, held);
  } catch (const std::exception& e) {
    store_error("", e);
    return;
  }
  std::set<std::string> kept;
  std::vector<std::string> asked;
  {
    std::lock_guard lock(mutex_);
    for (const RenewedLease& r : renewed) {
      kept.insert(r.id);
      if (auto it = leases_.find(r.id); it != leases_.end())
        it->second.until = start + options_.lease;
      if (r.handoff_requested) asked.push_back(r.id);
    }
  }
  for (const auto& [id, lease] : held) {
    if (kept.contains(id)) continue;
    std::shared_ptr<Session> session;
    {
      std::lock_guard lock(mutex_);
      auto it = leases_.find(id);
      // Claimed anew meanwhile (another epoch): that hold is not the one that was lost.
      if (it == leases_.end() || it->second.lease.epoch != lease.epoch) continue;
      if (auto s = sessions_.find(id); s != sessions_.end()) session = s->second;
    }
    if (!session) continue;
    metrics_.add(Metrics::Counter::kLeasesLost);
    drop_moved(*session, "lease_lost");
  }
  for (const std::string& id : asked) hand_over(id);
}

void Service::hand_over_requested() {
  if (!shared()) return;
  std::vector<std::string> asked;
  try {
    asked = ownership_->handoff_requests(options_.replica_id);
  } catch (const std::exception& e) {
    store_error("", e);
    return;
  }
  for (const std::string& id : asked) hand_over(id);
}

// Out of memory first (requests here then answer session_moving), streams closed with 1001,
// the whole session written (pose included), then the lease released for the asker's retry.
// A failed write puts it back: it is handed over on a later pass.
void Service::hand_over(const std::string& id) {
  std::lock_guard order(persist_mutex_);
  std::shared_ptr<Session> session;
  Lease lease;
  {
    std::lock_guard lock(mutex_);
    auto it = sessions_.find(id);
    if (it == sessions_.end()) return;
    session = it->second;
    lease = leases_.at(id).lease;
    sessions_.erase(it);
  }
  session->close_listeners("moved", true);
  if (auto error = write_locked(*session)) {
    std::lock_guard lock(mutex_);
    if (error->code == ErrorCode::kStoreUnavailable) {
      sessions_.emplace(id, session);
    } else {
      forget_locked(id);  // fenced: it is someone else's already
    }
    return;
  }
  {
    std::lock_guard lock(mutex_);
    forget_locked(id);
  }
  try {
    ownership_->release(id, lease);
  } catch (const std::exception& e) {
    store_error(id, e);  // the lease then runs out by itself
  }
  log_event("info", "session_handed_over", {{"session", id}});
}

void Service::release_all() {
  if (!shared()) return;
  std::vector<std::pair<std::string, Lease>> held;
  {
    std::lock_guard lock(mutex_);
    for (const auto& [id, h] : leases_) held.emplace_back(id, h.lease);
    leases_.clear();
  }
  for (const auto& [id, lease] : held) {
    try {
      ownership_->release(id, lease);
    } catch (const std::exception& e) {
      store_error(id, e);
    }
  }
}

std::size_t Service::expire_unheld() {
  const std::int64_t before =
      static_cast<std::int64_t>(std::time(nullptr)) - options_.idle_timeout.count();
  std::vector<std::string> ids;
  try {
    ids = ownership_->remove_unheld_idle(before);
  } catch (const std::exception& e) {
    store_error("", e);
    return 0;
  }
  for (const std::string& id : ids) {
    log_event("info", "session_expired", {{"session", id}, {"at", "store"}});
  }
  return ids.size();
}

}  // namespace tp::server
