// Saved STGM states for undo, redo and reset (see pose_history.h).
#include "pose_history.h"

#include <algorithm>

namespace tp::server {

std::optional<protocol::Error> PoseHistory::queue(const protocol::PoseDoc& doc,
                                                  const Pose& before) {
  std::lock_guard lock(mutex_);
  if (doc.restore && doc.restore != doc.save && !saved_.contains(*doc.restore) &&
      std::none_of(pending_.begin(), pending_.end(), [&](const Op& op) {
        return op.kind == Op::Kind::kSave && op.name == *doc.restore;
      })) {
    return protocol::Error{protocol::ErrorCode::kUnknownId, "no saved state '" + *doc.restore + "'",
                           "/restore"};
  }
  if (doc.save) pending_.push_back({Op::Kind::kSave, *doc.save, before});
  if (doc.restore) pending_.push_back({Op::Kind::kRestore, *doc.restore, {}});
  if (doc.reset) pending_.push_back({Op::Kind::kReset, {}, {}});
  return std::nullopt;
}

std::vector<PoseHistory::Op> PoseHistory::take() {
  std::lock_guard lock(mutex_);
  return std::exchange(pending_, {});
}

void PoseHistory::run(const std::vector<Op>& ops, Deformer& deformer) {
  for (const Op& op : ops) {
    switch (op.kind) {
      case Op::Kind::kSave: {
        if (!deformer.set_pose(op.pose).is_ok()) break;  // validated when the edit came in
        deformer.solve();
        DeformerSnapshot snapshot = deformer.snapshot();
        std::lock_guard lock(mutex_);
        if (!saved_.contains(op.name)) order_.push_back(op.name);
        saved_[op.name] = std::move(snapshot);
        while (order_.size() > kMaxSnapshots) {
          saved_.erase(order_.front());
          order_.pop_front();
        }
        break;
      }
      case Op::Kind::kRestore: {
        std::optional<DeformerSnapshot> snapshot;
        {
          std::lock_guard lock(mutex_);
          if (auto it = saved_.find(op.name); it != saved_.end()) snapshot = it->second;
        }
        if (snapshot)
          (void)deformer.restore_snapshot(*snapshot);  // same structure: cleared on change
        break;
      }
      case Op::Kind::kReset:
        deformer.reset_state();
        break;
    }
  }
}

void PoseHistory::clear() {
  std::lock_guard lock(mutex_);
  pending_.clear();
  saved_.clear();
  order_.clear();
}

}  // namespace tp::server
