// Service: the registry of sessions and everything around them that is not a socket: creation
// from uploads, samples and documents, lookup by id + token, deletion, persistence (restore
// after the ports are bound, on demand and in the background, full saves on structural changes,
// pose and activity saves every `save_interval`), idle expiry (on the last activity, which is
// persisted: it holds across restarts), the memory budget (an estimate per session, refused
// before it is built), single-use stream tickets.
//
// Durability: a structural change is acknowledged only once written (else `store_unavailable`,
// kept in memory and retried by the background pass); a deletion is written before the session
// leaves memory. Writes of one session are ordered (one writer at a time, a version per row),
// and a session that was deleted or replaced is never written again: no write brings an old
// session back after a restart.
// Ownership (issue 16, leases.h): with a shared store (PostgreSQL) the service holds a
// lease per session in memory. A session not in memory is loaded on its first authenticated
// request when its lease can be claimed; when another replica holds it, the service asks for a
// handoff and answers session_moving (503, retry). The background pass saves poses every
// save_interval (an edit reaches the store within 0.5 s), renews the leases every lease/3, and
// hands over the sessions other replicas asked for (flush, streams closed with 1001, lease
// released). A write refused by the store (fenced: the lease was taken over, e.g. after this
// process was paused past its lease) or a lease found lost at renewal drops the session from
// memory and closes its streams (1001): this replica never serves or writes it again until it
// claims it anew. shutdown() releases every lease after the last saves.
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
#include "stream_tickets.h"
#include "worker_pool.h"

namespace tp::server {

struct ServiceOptions {
  SessionLimits session;
  std::int64_t max_faces = 2'000'000;
  std::size_t max_sessions = 64;
  std::chrono::seconds idle_timeout{86400};
  std::chrono::milliseconds save_interval{500};
  int workers = 2;
  int worker_nice = 10;   // the frame workers' nice value (thread_priority.h)
  std::string data_dir;   // empty: no persistence
  std::string store_url;  // postgresql://...: the shared PostgreSQL store instead of data_dir
  std::string replica_id = "local";  // this replica's name in the store's `owner` column
  std::chrono::seconds lease{10};    // a session's ownership lease in a shared store
  std::optional<char> id_prefix;     // the first hex digit of new session ids (routing key)
  // Estimated bytes of all sessions in memory (Service::estimated_bytes); a session that would
  // pass it is refused with memory_budget before it is built. 0: no budget.
  std::size_t memory_budget_bytes = std::size_t{4} << 30;
};

class Service {
 public:
  Service(ServiceOptions options, Metrics& metrics);
  ~Service();
  Service(const Service&) = delete;
  Service& operator=(const Service&) = delete;

  // Restore (service_restore.cpp). index_stored reads the stored sessions' index (cheap: no
  // meshes), deletes the expired ones and returns how many are pending; start_restore loads
  // the pending ones on a background thread while fewer than max_sessions are loaded. A
  // pending session is also loaded by its first lookup. restore() does both and waits: how
  // many sessions are loaded (failures are logged and counted).
  std::size_t index_stored();
  void start_restore();
  std::size_t restore();
  // Stored sessions not loaded yet (for /health and /metrics).
  std::size_t restore_pending() const;

  // `token`, when given, receives the new session's bearer token: the only time it is known in
  // clear (the service keeps its hash).
  protocol::Result<std::shared_ptr<Session>> create_from_bytes(std::span<const std::uint8_t> bytes,
                                                               MeshFormat format,
                                                               std::string* token = nullptr);
  protocol::Result<std::shared_ptr<Session>> create_from_sample(const std::string& name,
                                                                std::string* token = nullptr);
  // Replaces the session with one built from the document (same id and token); the old one's
  // listeners are closed. Nothing changes on error.
  protocol::Result<std::shared_ptr<Session>> replace_with_document(
      const std::shared_ptr<Session>& session, const protocol::SessionDoc& doc);

  // not_found when the id is unknown or the token wrong (indistinguishable on purpose);
  // too_many_sessions or store_unavailable when a stored session cannot be loaded now.
  protocol::Result<std::shared_ptr<Session>> lookup(const std::string& id,
                                                    const std::string& token);
  // lookup, with nullptr for every error.
  std::shared_ptr<Session> find(const std::string& id, const std::string& token);
  // A single-use stream ticket for the session (stream_tickets.h), in clear.
  std::string issue_stream_ticket(const Session& session);
  std::chrono::seconds stream_ticket_lifetime() const { return tickets_.lifetime(); }
  // The session a live ticket was issued for (the ticket is used up); nullptr otherwise.
  std::shared_ptr<Session> redeem_stream_ticket(const std::string& id, const std::string& ticket);
  // Deletes it from the store, then from memory. A store failure keeps it (store_unavailable).
  MaybeError remove(const std::shared_ptr<Session>& session);
  // Saves the whole session: store_unavailable when the write failed (retried in the
  // background), not_found when it was deleted or replaced meanwhile (nothing written).
  MaybeError persist(const Session& session);
  // For /ready: no store, or the store takes a write now and the last write succeeded.
  bool store_ready();
  // Shared store: extends the leases of the sessions in memory; those found taken over are
  // dropped. Then hands over the sessions other replicas asked for.
  void renew_leases();
  void hand_over_requested();
  // Flushes and releases every lease (shutdown; SIGTERM).
  void release_all();

  std::size_t session_count() const;
  // The memory budget: a session's estimated bytes from its mesh, with weights of up to 8
  // joints per vertex (WeightOptions::max_influences), and the sum over sessions in memory.
  // The constants are measured: RSS grows by 10.0-10.6 MB per creature sample session (16396
  // vertices, 32788 faces, 15 joints, weights computed, its skin basis built, served by GET
  // /skin and laid out in the frame encoder; tests/load/README.md), which they estimate as
  // 11.5 MB.
  static constexpr std::size_t kBytesPerVertex = 500;
  static constexpr std::size_t kBytesPerFace = 100;
  static std::size_t estimated_bytes(const Mesh& mesh);
  std::size_t budget_used() const { return budget_used_->load(); }
  std::size_t worker_queue_depth() { return workers_.queued(); }
  std::size_t worker_failures() { return workers_.failed_jobs(); }
  nlohmann::json samples() { return samples_.list(); }
  // Deletes sessions idle for longer than the timeout (no clients, no calls), and in a shared
  // store those no replica holds (a dead replica's); returns how many.
  std::size_t expire_idle(std::chrono::steady_clock::time_point now);
  // Saves poses that changed since their last save.
  void save_poses();
  // Stops the background thread and the workers, saves what is unsaved. Idempotent.
  void shutdown();

 private:
  protocol::Result<std::shared_ptr<Session>> build(std::string id, std::string token,
                                                   std::span<const std::uint8_t> bytes,
                                                   MeshFormat format);
  MaybeError admit() const;
  // A new session object, within the memory budget (its estimate held until it is destroyed).
  protocol::Result<std::shared_ptr<Session>> make_session(std::string id, std::string token_hash,
                                                          LoadedMesh loaded);
  // A session in memory, or else the token hash of a pending one (empty when neither).
  struct Located {
    std::shared_ptr<Session> session;
    std::string pending_hash;
  };
  Located locate(const std::string& id) const;
  // Shared store: loads a session that is not in memory once its lease is claimed.
  protocol::Result<std::shared_ptr<Session>> load_claimed(const std::string& id,
                                                          const std::string& token);
  protocol::Result<std::shared_ptr<Session>> claim_and_load(const StoredEntry& entry);
  bool shared() const { return ownership_->shared(); }
  Lease lease_of(const std::string& id) const;
  // The session's lease ran out locally without a renewal (shared store): it may be anyone's.
  bool lease_lapsed(const std::string& id) const;
  // Forgets a session that moved (fenced, lease lost or handed over) and closes its streams.
  void drop_moved(const Session& session, const char* why);
  // A write the store refused: counted, the session dropped; the answer to give.
  protocol::Error fenced(const Session& session);
  void hand_over(const std::string& id);
  void forget_locked(const std::string& id);  // mutex_ held
  // Loads one pending session (waits if another thread is loading it).
  protocol::Result<std::shared_ptr<Session>> load_pending(const std::string& id);
  struct Held {
    Lease lease;
    std::chrono::steady_clock::time_point until;  // valid here until (renewal start + lease)
  };
  // Loads a stored session into memory, holding `held` (a claimed lease; none: this replica's
  // trivial one, for a store that is not shared).
  protocol::Result<std::shared_ptr<Session>> load_stored(
      const StoredEntry& entry, const std::optional<Held>& held = std::nullopt);
  std::size_t expire_pending();  // pending sessions idle for longer than the timeout
  std::size_t expire_unheld();   // a shared store's idle sessions that no replica holds
  void insert(const std::shared_ptr<Session>& session);
  void discard(const std::shared_ptr<Session>& session);
  bool is_current(const Session& session) const;
  MaybeError persist_new(const Session& session);  // a new session's first write
  std::shared_ptr<Session> in_memory(const std::string& id) const;
  // persist_mutex_ held; `fresh`: the session's first write (a new row).
  MaybeError write_locked(const Session& session, bool fresh = false);
  protocol::Error store_error(const std::string& id, const std::exception& e);
  void save_light(const std::shared_ptr<Session>& session);
  void background();

  ServiceOptions options_;
  Metrics& metrics_;
  WorkerPool workers_;
  SampleLibrary samples_;
  StreamTickets tickets_{std::chrono::seconds(30)};
  std::shared_ptr<SessionStore> store_;  // null: no persistence
  // The store's leases (PostgreSQL: the same object as store_), else SoleOwner: never null.
  std::shared_ptr<Leases> ownership_;
  // Estimated bytes of the live session objects; shared with their deleters, which may run
  // after the service is gone (a connection holding the last reference).
  std::shared_ptr<std::atomic<std::size_t>> budget_used_ =
      std::make_shared<std::atomic<std::size_t>>(0);

  // Lock order: persist_mutex_, then mutex_.
  std::mutex persist_mutex_;         // one store writer: snapshot, current check and write together
  std::uint64_t write_version_ = 0;  // persist_mutex_: the version of the last row written
  std::atomic<bool> store_failed_{false};  // the last write failed

  mutable std::mutex mutex_;
  std::map<std::string, std::shared_ptr<Session>> sessions_;
  std::map<std::string, std::uint64_t> saved_pose_version_;
  std::map<std::string, std::int64_t> saved_activity_;  // Unix seconds
  std::set<std::string> unsaved_;  // structural save failed: retried by the background pass
  std::map<std::string, StoredEntry> pending_;  // stored, not loaded yet (also while loading)
  std::vector<std::string> pending_order_;      // most recently active first
  std::set<std::string> loading_;               // pending ones being loaded by some thread
  std::map<std::string, Held> leases_;          // the sessions in memory
  std::condition_variable loaded_;              // with mutex_: an id left loading_

  std::mutex background_mutex_;
  std::condition_variable background_wake_;
  bool stopping_ = false;
  std::thread background_;
  std::thread restorer_;
};

}  // namespace tp::server
