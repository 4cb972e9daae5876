// PosingModel: the domain state of one session (protocol/README.md section 3): the skeleton
// bound to the mesh, the tp::Deformer with its weights, the target pose the edits build, the
// saved states of the pose history, and the joint states of the latest solve.
//
// Concurrency: `state_mutex_` guards the deformer and is held while computing (binding, the
// frame's solve and blend); `pose_mutex_` guards the skeleton, the target pose and the joint
// states and is held briefly, never while computing, so an edit or a read from an I/O thread
// never waits for a solve. Lock order: state_mutex_ before pose_mutex_. The skeleton is kept
// once here (immutable, replaced as a whole); its document form is derived from it.
// Every mutating call validates everything first and changes nothing on error.
// The painted regions (bridge/painted_regions.h) belong to the skeleton: its document carries them,
// binding a skeleton sets them, and every weights computation smooths the painted regions.
#pragma once

#include <atomic>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "metrics.h"
#include "pose_history.h"
#include "tensepose/bridge/painted_regions.h"
#include "tensepose/core/deformer.h"
#include "tensepose/protocol/error.h"
#include "tensepose/protocol/messages.h"
#include "tensepose/protocol/responses.h"
#include "tensepose/protocol/session_doc.h"
#include "tensepose/protocol/skeleton_doc.h"
#include "tensepose/protocol/skin_basis.h"

namespace tp::server {

using MaybeError = std::optional<protocol::Error>;

struct SessionLimits {
  std::size_t max_joints = 256;
  int quantization_bits = protocol::kDefaultQuantizationBits;
  int weight_threads = 1;
  int encode_speed = 5;
};

// The skin basis of the session's weights (protocol/skin_basis.h) and its bytes for GET /skin.
struct SessionSkin {
  protocol::SkinBasis basis;
  std::vector<std::uint8_t> bytes;
};

// What the frame job's solve produced, for the frame and the statistics.
struct FrameSolve {
  std::vector<protocol::JointStateDoc> joints;  // empty without a skeleton
  std::shared_ptr<const SessionSkin> skin;      // of the weights blended; null without weights
  double solve_ms = 0.0, blend_ms = 0.0;
  MaybeError error;  // the deformer refused the target pose (the frame shows the previous one)
};

class PosingModel {
 public:
  PosingModel(std::shared_ptr<const Mesh> mesh, std::shared_ptr<const MeshTopology> topology,
              SessionLimits limits, Metrics& metrics);

  protocol::Result<protocol::PickResponse> pick(const protocol::Ray& ray) const;

  // Binds a skeleton: new deformer, no weights, every joint free, history cleared.
  protocol::Result<protocol::SkeletonResponse> set_skeleton(const protocol::SkeletonDoc& doc);
  std::optional<protocol::SkeletonDoc> skeleton_doc() const;
  std::size_t joint_count() const;
  protocol::Branches branches() const;

  // Computes the weights without holding the state lock (frames keep being served);
  // `progress` is called with fractions in [0, 1). The response's frame and edit_seq are the
  // caller's to fill. Conflict when a weights job runs or the skeleton changed meanwhile.
  protocol::Result<protocol::WeightsResponse> compute_weights(
      const protocol::WeightsRequest& request, const std::function<void(double)>& progress);
  // Paints, erases or replaces painted regions (protocol/README.md section 4, PUT /regions)
  // and recomputes the weights with them, as compute_weights does with the current alpha, beta
  // and gamma; the regions change only when the weights do.
  protocol::Result<protocol::WeightsResponse> paint_regions(
      const protocol::RegionsRequest& request, const std::function<void(double)>& progress);
  std::int64_t painted_vertices() const;
  bool has_weights() const;
  // The skin basis of the current weights; null without weights.
  std::shared_ptr<const SessionSkin> skin() const;
  bool weights_running() const { return weights_running_.load(); }
  // Abandons a running weights computation for good (the session was deleted): it answers
  // not_found and changes nothing.
  void cancel() { cancelled_ = true; }
  protocol::Result<protocol::WeightsDump> weights_dump() const;
  protocol::Result<protocol::JointWeightsDump> joint_weights(const std::string& joint) const;

  // A pose edit: validated and merged into the target pose, history operations queued.
  MaybeError edit(const protocol::PoseDoc& doc);
  protocol::PoseDoc target_doc() const;
  std::vector<protocol::JointStateDoc> joint_states() const;

  // The frame job: runs queued history operations, solves the target pose and blends into
  // `out` (the rest positions without a skeleton).
  FrameSolve solve_into(Positions& out);

  // The skeleton, weights flag and target pose of a session document (one consistent state).
  void fill_document(protocol::SessionDoc& doc) const;

  // The skinned GLB of the current joint frames (tensepose/core/rig.h).
  protocol::Result<std::vector<std::uint8_t>> export_rig() const;

 private:
  // The weights job of compute_weights and paint_regions (paint: null keeps the regions).
  protocol::Result<protocol::WeightsResponse> run_weights(
      const protocol::WeightsRequest& request, const protocol::RegionsRequest* paint,
      const std::function<void(double)>& progress);
  protocol::SkeletonDoc skeleton_doc_locked() const;  // pose_mutex_ held, skeleton bound
  std::vector<protocol::JointStateDoc> joint_docs(const std::vector<JointState>& states) const;

  const std::shared_ptr<const Mesh> mesh_;
  const std::shared_ptr<const MeshTopology> topology_;
  const SessionLimits limits_;
  Metrics& metrics_;

  mutable std::mutex state_mutex_;
  std::unique_ptr<Deformer> deformer_;
  std::uint64_t skeleton_generation_ = 0;
  std::atomic<bool> weights_running_{false};
  std::atomic<bool> cancelled_{false};

  mutable std::mutex pose_mutex_;
  std::shared_ptr<const Skeleton> skeleton_;  // bound; alpha/beta of the last weights
  double stiffness_ = 1.0, gamma_ = 1.5;
  bridge::PaintedVertices painted_;  // of skeleton_; the weights (when computed) smooth these
  bool has_weights_ = false;         // mirrors the deformer, for callers that must not wait for it
  std::shared_ptr<const SessionSkin> skin_;  // of the deformer's weights (set under both locks)
  Pose target_;
  std::vector<JointState> current_;  // solved states of the latest frame
  PoseHistory history_;              // saved states for undo / redo / reset (leaf lock)
};

}  // namespace tp::server
