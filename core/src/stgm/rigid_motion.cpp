// Kabsch fit of the fixed hubs' motion and the substep count; see rigid_motion.h.
#include "stgm/rigid_motion.h"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

namespace tp::detail {

Eigen::Vector3d RigidMotion::apply(double f, const Eigen::Vector3d& x) const {
  return turn(f) * (x - from_centroid) + from_centroid + f * (to_centroid - from_centroid);
}

Eigen::Vector3d RigidMotion::undo(double f, const Eigen::Vector3d& y) const {
  return turn(f).conjugate() * (y - from_centroid - f * (to_centroid - from_centroid)) +
         from_centroid;
}

Eigen::Quaterniond RigidMotion::turn(double f) const {
  return Eigen::Quaterniond::Identity().slerp(f, rotation);
}

RigidMotion fit_rigid_motion(const StgmStructure& structure, const StgmState& state,
                             const Pose& pose, double ls) {
  std::vector<Eigen::Vector3d> from, to;
  for (std::size_t h = 0; h < structure.hubs.size(); ++h) {
    if (!pose.targets[h]) continue;
    const JointTarget& t = *pose.targets[h];
    for (int axis = -1; axis < 2; ++axis) {
      const Eigen::Vector3d offset =
          axis < 0 ? Eigen::Vector3d::Zero() : Eigen::Vector3d(ls * Eigen::Vector3d::Unit(axis));
      from.push_back(state.hub_position[h] + state.hub_rotation[h] * offset);
      to.push_back(t.position + t.rotation * offset);
    }
  }
  RigidMotion rigid;
  if (from.empty()) return rigid;
  for (std::size_t i = 0; i < from.size(); ++i) {
    rigid.from_centroid += from[i] / static_cast<double>(from.size());
    rigid.to_centroid += to[i] / static_cast<double>(to.size());
  }
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < from.size(); ++i) {
    cov += (to[i] - rigid.to_centroid) * (from[i] - rigid.from_centroid).transpose();
  }
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(cov, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  d(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1.0 : 1.0;
  rigid.rotation = Eigen::Quaterniond(svd.matrixU() * d * svd.matrixV().transpose()).normalized();
  return rigid;
}

int count_substeps(const StgmStructure& structure, const StgmState& state, const Pose& pose,
                   const RigidMotion& rigid, double ls, const StgmSolverOptions& options) {
  int substeps = 1;
  for (std::size_t h = 0; h < structure.hubs.size(); ++h) {
    if (!pose.targets[h]) continue;
    const JointTarget& t = *pose.targets[h];
    const Eigen::Vector3d offset = t.position - rigid.apply(1.0, state.hub_position[h]);
    const Eigen::Quaterniond turn =
        t.rotation * (rigid.rotation * state.hub_rotation[h]).conjugate();
    const double angle =
        turn.angularDistance(Eigen::Quaterniond::Identity()) * 180.0 / std::numbers::pi;
    substeps =
        std::max({substeps, static_cast<int>(std::ceil(angle / options.max_substep_degrees)),
                  static_cast<int>(std::ceil(offset.norm() / ls / options.max_substep_length))});
  }
  return substeps;
}

}  // namespace tp::detail
