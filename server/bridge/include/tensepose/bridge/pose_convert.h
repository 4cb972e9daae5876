// Pose document <-> tp::PoseEdit / tp::Pose, and joint states -> their wire form.
//
// to_core resolves the joint ids of a pose document into a PoseEdit; what an edit means (a
// listed joint without position/rotation stays where it is) is the deformer's rule
// (Deformer::apply, Deformer::edited_pose). Unknown ids are kUnknownId at /joints/i/id.
#pragma once

#include <string>

#include "tensepose/core/deformer.h"
#include "tensepose/core/pose.h"
#include "tensepose/core/skeleton.h"
#include "tensepose/protocol/error.h"
#include "tensepose/protocol/pose_doc.h"

namespace tp::bridge {

protocol::Result<PoseEdit> to_core(const protocol::PoseDoc& doc, const Skeleton& skeleton);

// The fixed joints of `pose` (free joints are not listed).
protocol::PoseDoc to_doc(const Pose& pose, const Skeleton& skeleton);

protocol::JointStateDoc to_doc(const JointState& state, const std::string& id);

protocol::Vec3 to_wire(const Eigen::Vector3d& v);
protocol::Quat to_wire(const Eigen::Quaterniond& q);  // [x, y, z, w]
Eigen::Vector3d to_core(const protocol::Vec3& v);
Eigen::Quaterniond to_core(const protocol::Quat& q);  // normalised

}  // namespace tp::bridge
