// Deformer: one posable mesh, the whole method of the paper behind one facade.
//
//   rest mesh + skeleton --(bind)--> seed faces, STGM structure (section 2, 3.2)
//                        --(compute_weights)--> regions, smoothed weights (3.3),
//                                               joint-local coordinates (3.4, Eqns. 3.4-3.7)
//   pose (fixed joints) --(solve)--> STGM equilibrium: every joint's frame
//                        --(deform)--> blended restored positions (Eqn. 3.8)
//
// The facade is what the server and the command-line tool use; it owns no threads (weights
// may use worker threads when asked through WeightOptions::threads). It is not thread-safe:
// callers serialise access (the server keeps one per session behind a lock).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "tensepose/core/mesh.h"
#include "tensepose/core/mesh_topology.h"
#include "tensepose/core/parametrization.h"
#include "tensepose/core/pose.h"
#include "tensepose/core/skeleton.h"
#include "tensepose/core/status.h"
#include "tensepose/core/stgm_solver.h"
#include "tensepose/core/stgm_structure.h"
#include "tensepose/core/weights.h"

namespace tp {

struct DeformerOptions {
  double stiffness = 1.0;  // c: loop radius r = c * l_s (section 3.2)
  StgmSolverOptions solver;
  BlendMode blend = BlendMode::kLinear;
  // A joint farther than this fraction of the bounding-box diagonal from the surface is refused.
  double max_joint_distance = 0.25;
  // Largest skeleton accepted (kLimitExceeded beyond).
  std::size_t max_joints = 512;
};

// The deformed state of one joint: its hub's rigid transform (rotation relative to rest).
struct JointState {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  bool fixed = false;
};

// One edit of the pose (a pose document with its joint names resolved): the listed joints
// change; the others keep their targets, or become free when `replace`.
struct JointEdit {
  std::int32_t joint = 0;
  bool fixed = true;                           // false: the joint becomes free
  std::optional<Eigen::Vector3d> position;     // absent: where the joint is now
  std::optional<Eigen::Quaterniond> rotation;  // absent: its rotation now
};
struct PoseEdit {
  bool replace = false;  // start from every joint free instead of the pose edited
  std::vector<JointEdit> joints;
};

// The STGM state with the pose it is the equilibrium of (when `solved`): what undo and redo
// keep, so that going back to a point of the history gives exactly the state it had there.
struct DeformerSnapshot {
  StgmState state;
  Pose pose;
  bool solved = false;
  StgmSolveReport report;
};

class Deformer {
 public:
  // Validates the skeleton against the mesh, fills missing seed faces (picking.h) and builds
  // the STGM. The pose starts with every joint free (the rest state).
  static Result<Deformer> create(std::shared_ptr<const Mesh> mesh,
                                 std::shared_ptr<const MeshTopology> topology, Skeleton skeleton,
                                 const DeformerOptions& options = {});

  const Mesh& mesh() const { return *mesh_; }
  const MeshTopology& topology() const { return *topology_; }
  const Skeleton& skeleton() const { return skeleton_; }
  const DeformerOptions& options() const { return options_; }

  // The deformer is move-only (it owns the solver's factorisation).
  Deformer(Deformer&&) noexcept;
  Deformer& operator=(Deformer&&) noexcept;
  ~Deformer();

  // The inputs compute_weights() needs, so a caller can run it elsewhere (another thread)
  // and hand the result to set_weights().
  std::vector<WeightJoint> weight_joints() const;
  // l_s used by STGM and weights: the mean segment length, or a quarter of the bounding-box
  // diagonal for a skeleton without segments.
  double segment_length() const;
  Status compute_weights(WeightOptions options);
  Status set_weights(WeightResult weights);
  bool has_weights() const { return weights_.has_value(); }
  const WeightResult* weights() const { return weights_ ? &*weights_ : nullptr; }

  // Replaces the pose (validated first; nothing changes on error).
  Status set_pose(const Pose& pose);
  // Applies an edit to the pose (edited_pose with this pose and the joint states; nothing
  // changes on error).
  Status apply(const PoseEdit& edit);
  // The pose `edit` makes of `base`, validated (validate_pose). A joint fixed without a position
  // or rotation stays where it is: its target in `base` when it was fixed there (and the edit
  // does not replace), else its state in `current` (one per joint, e.g. the solved states;
  // empty: the rest position and no rotation). Joint indices outside the skeleton are
  // kInvalidArgument.
  static Result<Pose> edited_pose(const Pose& base, const PoseEdit& edit, const Skeleton& skeleton,
                                  std::span<const JointState> current);
  const Pose& pose() const { return pose_; }

  // Moves the STGM from its current state to the equilibrium of the current pose. When the
  // state already is the equilibrium of this very pose (solved for it, or restored with it),
  // nothing is computed: solving again changes nothing, bit for bit.
  StgmSolveReport solve();
  // The STGM state goes back to rest (the pose is unchanged; the next solve starts from rest).
  void reset_state();
  DeformerSnapshot snapshot() const;
  // The state (and what it was solved for) of a snapshot of this deformer's structure.
  Status restore_snapshot(const DeformerSnapshot& snapshot);
  JointState joint_state(std::int32_t joint) const;
  const StgmStructure& structure() const { return *structure_; }
  const StgmState& state() const { return state_; }
  // Frames of every joint in the current state (Eqns. 3.5-3.7 on the deformed hub ends).
  std::vector<JointFrame> joint_frames() const;
  // Frames of every joint at rest (Eqns. 3.5-3.7 on the rest hub ends): those the weights'
  // local coordinates (Eqn. 3.4) are taken in.
  std::vector<JointFrame> rest_frames() const;

  // Restored and blended positions (#V by 3). Without weights: the rest positions.
  void deform(Positions& out) const;

 private:
  Deformer() = default;

  std::shared_ptr<const Mesh> mesh_;
  std::shared_ptr<const MeshTopology> topology_;
  Skeleton skeleton_;
  DeformerOptions options_;
  std::shared_ptr<const StgmStructure> structure_;
  std::unique_ptr<StgmSolver> solver_;
  StgmState state_;
  Pose pose_;
  std::optional<Pose> solved_for_;  // the pose state_ is the converged equilibrium of
  StgmSolveReport last_report_;
  std::optional<WeightResult> weights_;
  std::optional<Parametrization> parametrization_;
};

}  // namespace tp
