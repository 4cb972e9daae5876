// Pose: what the user prescribes in the deforming phase (paper step 3).
//
// A fixed joint has a target rigid transform: its world position and its rotation about the
// joint relative to rest (unit quaternion). Its STGM hub is moved rigidly by that transform.
// Free joints (std::nullopt) follow the STGM simulation.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>
#include <vector>

#include "tensepose/core/skeleton.h"
#include "tensepose/core/status.h"

namespace tp {

struct JointTarget {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
};

struct Pose {
  std::vector<std::optional<JointTarget>> targets;  // one per joint; nullopt = free

  // Every joint free.
  static Pose all_free(const Skeleton& skeleton);
  // Every joint fixed at its rest position with no rotation: the rest pose.
  static Pose all_fixed_at_rest(const Skeleton& skeleton);
};

// Size matches the skeleton, positions finite, rotations finite and of norm 1 +- 1e-3
// (they are normalised by the solver).
Status validate_pose(const Pose& pose, const Skeleton& skeleton);

}  // namespace tp
