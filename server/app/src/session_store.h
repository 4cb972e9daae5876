// The session store interface: the durable rows the service saves and loads sessions from, with
// two backends: SQLite (sqlite_store.h, embedded, one replica: `--data DIR`) and PostgreSQL
// (postgres_store.h, shared by replicas: `--store postgresql://...`).
//
// Ownership (issue 16): in a shared store a replica serves a session only while it holds the
// session's lease (owner, lease_epoch, lease_until). claim() takes a free or expired lease and
// bumps the epoch; every write is conditional on the writer's Lease (owner and epoch), so a
// paused or partitioned replica whose lease was taken over can never overwrite its successor
// (the epoch is a fencing token): its writes return false ("fenced"). A replica that wants a
// session held elsewhere records itself in handoff_to; the holder sees it in renew(), flushes
// and release()s. In a store that is not shared (SQLite) this replica trivially owns every
// session: claims always succeed and writes are never fenced.
//
// Rows: id, token hash (token_hash.h), Draco mesh, skeleton and pose JSON, weights flag, a
// version (the service's write counter: a write never replaces a newer row), last activity.
// Every failure of the store itself throws std::runtime_error.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace tp::server {

struct StoredSession {
  std::string id;
  std::string token_hash;
  std::vector<std::uint8_t> mesh_drc;   // Draco mesh, float32 positions (mesh_codec.h)
  std::optional<std::string> skeleton;  // skeleton document JSON
  bool weights = false;
  std::string pose;              // pose document JSON
  std::uint64_t version = 0;     // the service's write counter: larger is newer
  std::int64_t last_active = 0;  // Unix seconds of the last client activity
};

// What the service needs to know of a stored session before loading it (no mesh, no weights).
struct StoredEntry {
  std::string id;
  std::string token_hash;
  std::int64_t last_active = 0;
};

// The writer's hold on a session: the fencing token every write carries.
struct Lease {
  std::string owner;
  std::int64_t epoch = 0;
};

// A held session as renew() found it.
struct RenewedLease {
  std::string id;
  bool handoff_requested = false;  // another replica asked for it (handoff_to)
};

class SessionStore {
 public:
  virtual ~SessionStore() = default;

  // Whether several replicas share this store, so that leases matter.
  virtual bool shared() const = 0;

  // A new row, held by `lease` (lease_until = now + the store's lease time); false when the id
  // exists already (nothing written).
  virtual bool insert(const StoredSession& session, const Lease& lease) = 0;
  // Replaces an existing row's contents; false when there is no such row, the row is newer, or
  // (shared store) it is not held by `lease`: nothing written.
  virtual bool update(const StoredSession& session, const Lease& lease) = 0;
  // Existing rows only, with the same conditions as update() (version aside).
  virtual bool save_pose(const std::string& id, const std::string& pose, const Lease& lease) = 0;
  virtual bool save_activity(const std::string& id, std::int64_t last_active,
                             const Lease& lease) = 0;
  virtual bool remove(const std::string& id, const Lease& lease) = 0;

  // Every stored session, most recently active first: cheap (no blobs), for the index at start.
  virtual std::vector<StoredEntry> index() = 0;
  // One stored session's entry; nullopt when there is no such row.
  virtual std::optional<StoredEntry> entry(const std::string& id) = 0;
  // One stored session in full; nullopt when there is no such row.
  virtual std::optional<StoredSession> load(const std::string& id) = 0;
  // The largest version stored (the service continues its counter from it).
  virtual std::uint64_t max_version() = 0;
  // Whether a write could start now.
  virtual bool writable() = 0;

  // Takes the session's lease for `replica` when it is free or expired (bumping the epoch);
  // nullopt when there is no such row or another replica holds the lease.
  virtual std::optional<Lease> claim(const std::string& id, const std::string& replica) = 0;
  // Extends the leases `replica` still holds among `held`; returns those (the others were taken
  // over or deleted: fenced).
  virtual std::vector<RenewedLease> renew(
      const std::string& replica, const std::vector<std::pair<std::string, Lease>>& held) = 0;
  // The sessions `replica` holds that another replica asked for (cheap: no renewal).
  virtual std::vector<std::string> handoff_requests(const std::string& replica) = 0;
  // Asks the holder of the session (if another replica) to hand it to `replica`.
  virtual void request_handoff(const std::string& id, const std::string& replica) = 0;
  // Gives the lease up (it is claimable at once); nothing when `lease` no longer holds it.
  virtual void release(const std::string& id, const Lease& lease) = 0;
};

}  // namespace tp::server
