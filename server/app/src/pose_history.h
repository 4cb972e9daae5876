// PoseHistory: the STGM states a pose edit can start from (protocol/README.md section 3.2).
//
// The structure's state depends on the path of edits (a large twist has several equilibria),
// so undo and redo cannot re-solve their way back: an edit may `save` the state as it is
// before it (the exact equilibrium of the pose before it, solved first if edits were
// coalesced), `restore` a saved state, or `reset` to the rest state. Restoring a state with
// the pose it was saved with gives it back bit for bit (Deformer::solve does not re-solve an
// equilibrium). Saved states are kept per session, at most kMaxSnapshots (the oldest goes).
//
// Thread-safe: queue() runs on the edit's thread, take() and run() in the frame job.
#pragma once

#include <deque>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "tensepose/core/deformer.h"
#include "tensepose/protocol/error.h"
#include "tensepose/protocol/pose_doc.h"

namespace tp::server {

class PoseHistory {
 public:
  static constexpr std::size_t kMaxSnapshots = 256;

  struct Op {
    enum class Kind { kSave, kRestore, kReset } kind;
    std::string name;
    Pose pose;  // kSave: the pose before the edit
  };

  // The edit's operations, in the order save, restore, reset. `before` is the target pose
  // before the edit. An error (restore of a name never saved) queues nothing.
  std::optional<protocol::Error> queue(const protocol::PoseDoc& doc, const Pose& before);
  std::vector<Op> take();
  // Runs operations on the deformer (its pose changes only for a save, which solves).
  void run(const std::vector<Op>& ops, Deformer& deformer);
  // Forgets everything (the skeleton changed).
  void clear();

 private:
  mutable std::mutex mutex_;
  std::vector<Op> pending_;
  std::map<std::string, DeformerSnapshot> saved_;
  std::deque<std::string> order_;  // names, oldest first
};

}  // namespace tp::server
