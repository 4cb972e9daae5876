// The rigid part of a pose change (used by stgm_solver.cpp; STGM.md section 3).
//
// Before relaxing, the solver moves the whole structure by the best-fit rigid motion (Kabsch)
// that takes the fixed hubs from their current to their target transforms: rigid motions cost
// no energy, so that part is exact. What it leaves of the fixed hubs' motion is applied in
// substeps of bounded rotation and translation, each relaxed from the previous one.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "tensepose/core/pose.h"
#include "tensepose/core/stgm_solver.h"
#include "tensepose/core/stgm_structure.h"

namespace tp::detail {

struct RigidMotion {
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d from_centroid = Eigen::Vector3d::Zero(), to_centroid = Eigen::Vector3d::Zero();

  // The motion at fraction f of the way (rotation slerped about the source centroid).
  Eigen::Vector3d apply(double f, const Eigen::Vector3d& x) const;
  // The inverse of apply(f, .).
  Eigen::Vector3d undo(double f, const Eigen::Vector3d& y) const;
  Eigen::Quaterniond turn(double f) const;
};

// Best fit over the fixed hubs (those with a target in `pose`); each contributes its centre and
// two points one `ls` away along its axes, so a single fixed hub determines the motion
// completely. The identity when no hub is fixed.
RigidMotion fit_rigid_motion(const StgmStructure& structure, const StgmState& state,
                             const Pose& pose, double ls);

// Substeps needed for what `rigid` leaves of the fixed hubs' motion, within the options'
// max_substep_degrees and max_substep_length (in segment lengths `ls`).
int count_substeps(const StgmStructure& structure, const StgmState& state, const Pose& pose,
                   const RigidMotion& rigid, double ls, const StgmSolverOptions& options);

}  // namespace tp::detail
