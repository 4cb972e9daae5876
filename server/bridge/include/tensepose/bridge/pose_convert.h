// Pose document <-> tp::Pose, and joint states -> their wire form.
//
// to_core applies `doc` on top of `base` (a partial update; with doc.replace, on top of an
// all-free pose). A listed joint without position/rotation keeps them "as it is now": its target
// in `base` when it was fixed there, else its state in `current` (one per joint, e.g. the
// solved JointStates; empty means the rest position and no rotation, as for a pose file).
// Unknown ids are kUnknownId at /joints/i/id.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "tensepose/core/deformer.h"
#include "tensepose/core/pose.h"
#include "tensepose/core/skeleton.h"
#include "tensepose/protocol/error.h"
#include "tensepose/protocol/pose_doc.h"

namespace tp::bridge {

protocol::Parsed<Pose> to_core(const protocol::PoseDoc& doc, const Skeleton& skeleton,
                               const Pose& base, std::span<const JointState> current = {});

// The fixed joints of `pose` (free joints are not listed).
protocol::PoseDoc to_doc(const Pose& pose, const Skeleton& skeleton);

protocol::JointStateDoc to_doc(const JointState& state, const std::string& id);

protocol::Vec3 to_wire(const Eigen::Vector3d& v);
protocol::Quat to_wire(const Eigen::Quaterniond& q);  // [x, y, z, w]
Eigen::Vector3d to_core(const protocol::Vec3& v);
Eigen::Quaterniond to_core(const protocol::Quat& q);  // normalised

}  // namespace tp::bridge
