// Joint motions of the codec 4 prediction (skin_prediction.h).
#include "skin_prediction.h"

namespace tp::protocol::detail {

void joint_motions(std::span<const FrameJoint> joints, const SkinBasis& skin,
                   std::vector<JointMotion>& out) {
  out.resize(joints.size());
  for (std::size_t j = 0; j < joints.size(); ++j) {
    const auto [x, y, z, w] = joints[j].rotation;
    // The rotation matrix of the unit quaternion, each entry evaluated exactly as written (the
    // README's order; a decoder in another language repeats it).
    out[j].r = {
        1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - z * w),       2.0 * (x * z + y * w),
        2.0 * (x * y + z * w),       1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - x * w),
        2.0 * (x * z - y * w),       2.0 * (y * z + x * w),       1.0 - 2.0 * (x * x + y * y)};
    out[j].position = joints[j].position;
    out[j].origin = skin.origins[j];
  }
}

}  // namespace tp::protocol::detail
