// Pose document <-> tp::PoseEdit / tp::Pose; joint states -> wire.
#include "tensepose/bridge/pose_convert.h"

namespace tp::bridge {

protocol::Vec3 to_wire(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
protocol::Quat to_wire(const Eigen::Quaterniond& q) { return {q.x(), q.y(), q.z(), q.w()}; }
Eigen::Vector3d to_core(const protocol::Vec3& v) { return {v[0], v[1], v[2]}; }
Eigen::Quaterniond to_core(const protocol::Quat& q) {
  return Eigen::Quaterniond(q[3], q[0], q[1], q[2]).normalized();
}

protocol::Result<PoseEdit> to_core(const protocol::PoseDoc& doc, const Skeleton& skeleton) {
  PoseEdit edit;
  edit.replace = doc.replace;
  for (std::size_t i = 0; i < doc.joints.size(); ++i) {
    const protocol::JointPoseDoc& in = doc.joints[i];
    auto joint = skeleton.find(in.id);
    if (!joint) {
      return protocol::Error{protocol::ErrorCode::kUnknownId, "no joint '" + in.id + "'",
                             "/joints/" + std::to_string(i) + "/id"};
    }
    JointEdit out;
    out.joint = *joint;
    out.fixed = in.fixed;
    if (in.position) out.position = to_core(*in.position);
    if (in.rotation) out.rotation = to_core(*in.rotation);
    edit.joints.push_back(std::move(out));
  }
  return edit;
}

protocol::PoseDoc to_doc(const Pose& pose, const Skeleton& skeleton) {
  protocol::PoseDoc doc;
  for (std::size_t k = 0; k < pose.targets.size() && k < skeleton.joints.size(); ++k) {
    if (!pose.targets[k]) continue;
    doc.joints.push_back({skeleton.joints[k].name, true, to_wire(pose.targets[k]->position),
                          to_wire(pose.targets[k]->rotation)});
  }
  return doc;
}

protocol::JointStateDoc to_doc(const JointState& state, const std::string& id) {
  return {id, to_wire(state.position), to_wire(state.rotation), state.fixed};
}

}  // namespace tp::bridge
