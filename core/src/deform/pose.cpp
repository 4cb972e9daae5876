// Pose construction and validation (see pose.h).
#include "tensepose/core/pose.h"

#include <cmath>
#include <string>

namespace tp {

Pose Pose::all_free(const Skeleton& skeleton) {
  return Pose{std::vector<std::optional<JointTarget>>(skeleton.joints.size())};
}

Pose Pose::all_fixed_at_rest(const Skeleton& skeleton) {
  Pose pose;
  for (const Joint& j : skeleton.joints)
    pose.targets.push_back(JointTarget{j.rest_position, Eigen::Quaterniond::Identity()});
  return pose;
}

Status validate_pose(const Pose& pose, const Skeleton& skeleton) {
  if (pose.targets.size() != skeleton.joints.size()) {
    return invalid_argument("pose has " + std::to_string(pose.targets.size()) +
                            " joints, skeleton has " + std::to_string(skeleton.joints.size()));
  }
  for (std::size_t i = 0; i < pose.targets.size(); ++i) {
    if (!pose.targets[i]) continue;
    const JointTarget& t = *pose.targets[i];
    const std::string where = "joint \"" + skeleton.joints[i].name + "\"";
    if (!t.position.allFinite()) return invalid_argument(where + ": position is not finite");
    if (!t.rotation.coeffs().allFinite())
      return invalid_argument(where + ": rotation is not finite");
    if (std::abs(t.rotation.norm() - 1.0) > 1e-3) {
      return invalid_argument(where + ": rotation is not a unit quaternion");
    }
  }
  return Status::ok();
}

}  // namespace tp
