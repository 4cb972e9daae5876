// The session store interface: the durable rows the service saves and loads sessions from, with
// two backends: SQLite (sqlite_store.h, embedded, one replica: `--data DIR`) and PostgreSQL
// (postgres_store.h, shared by replicas: `--store postgresql://...`).
//
// Ownership is not in this interface: every write carries the writer's Lease (leases.h), which
// only a shared store checks; the leases themselves (claim, renew, handoff) are the Leases
// interface, which the PostgreSQL backend implements beside this one and which a store with one
// replica leaves to SoleOwner. So a backend lists its row operations only.
//
// The five writes are one operation over a variant (StoreWrite), not five methods: they share
// one contract (conditional on the lease and on the row existing or not, false when nothing was
// written) and a backend tells them apart only by its SQL.
//
// Rows: id, token hash (token_hash.h), Draco mesh, skeleton and pose JSON, weights flag, a
// version (the service's write counter: a write never replaces a newer row), last activity.
// Every failure of the store itself throws std::runtime_error.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "leases.h"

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

// The five conditional writes. Each is conditional on the writer's Lease in a shared store.
struct InsertRow {  // a new row, held by the lease (lease_until = now + the store's lease time)
  StoredSession row;
};
struct UpdateRow {  // an existing row's contents, unless the stored row is newer (version)
  StoredSession row;
};
struct SavePose {  // an existing row's pose document
  std::string id;
  std::string pose;
};
struct SaveActivity {  // an existing row's last activity (Unix seconds)
  std::string id;
  std::int64_t last_active = 0;
};
struct RemoveRow {  // an existing row
  std::string id;
};
using StoreWrite = std::variant<InsertRow, UpdateRow, SavePose, SaveActivity, RemoveRow>;

// A backend's visitor of a StoreWrite: one lambda per alternative (std::visit checks that none
// is missing).
template <typename... Lambdas>
struct Overloaded : Lambdas... {
  using Lambdas::operator()...;
};

class SessionStore {
 public:
  virtual ~SessionStore() = default;

  // Applies `op` when its condition holds: false when nothing was written (an insert of an
  // id that exists, a write to a row that does not, an update older than the row, or, in a
  // shared store, a row not held by `lease`: fenced).
  virtual bool write(const StoreWrite& op, const Lease& lease) = 0;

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
};

}  // namespace tp::server
