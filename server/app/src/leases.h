// Session ownership (issue 16): who may write a session's row. In a store shared by replicas
// (PostgreSQL, postgres_store.h) a replica serves a session only while it holds the session's
// lease (owner, lease_epoch, lease_until in the row). claim() takes a free or expired lease and
// bumps the epoch; every write of session_store.h carries the writer's Lease, so a paused or
// partitioned replica whose lease was taken over can never overwrite its successor (the epoch is
// a fencing token): its writes return false ("fenced"). A replica that wants a session held
// elsewhere records itself in handoff_to; the holder sees it in renew(), flushes and release()s.
//
// Leases are an interface of their own, apart from the rows, because only a shared store has
// them: a store with one replica (SQLite, or none) pairs its rows with SoleOwner below, which
// knows no backend and makes this replica the owner of every session, for ever.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace tp::server {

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

class Leases {
 public:
  virtual ~Leases() = default;

  // Whether several replicas share the store, so that leases can be lost and writes fenced.
  virtual bool shared() const = 0;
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
  // Deletes the sessions that no replica holds (lease free or run out) and that were last
  // active before `active_before` (Unix seconds; rows of unknown activity, 0, stay); returns
  // their ids. The idle expiry of sessions no replica has in memory, which no replica's own
  // expiry sees: those of a replica that died, or that nobody asked for since.
  virtual std::vector<std::string> remove_unheld_idle(std::int64_t active_before) = 0;
};

// One replica owns every session at epoch 0: claims succeed, every held lease renews, nobody
// asks for a handoff. The rows' writes under it are never fenced.
class SoleOwner final : public Leases {
 public:
  bool shared() const override { return false; }
  std::optional<Lease> claim(const std::string&, const std::string& replica) override {
    return Lease{replica, 0};
  }
  std::vector<RenewedLease> renew(const std::string&,
                                  const std::vector<std::pair<std::string, Lease>>& held) override {
    std::vector<RenewedLease> out;
    for (const auto& entry : held) out.push_back({entry.first, false});
    return out;
  }
  std::vector<std::string> handoff_requests(const std::string&) override { return {}; }
  void request_handoff(const std::string&, const std::string&) override {}
  void release(const std::string&, const Lease&) override {}
  // The sole replica expires every stored session itself, loaded or pending.
  std::vector<std::string> remove_unheld_idle(std::int64_t) override { return {}; }
};

}  // namespace tp::server
