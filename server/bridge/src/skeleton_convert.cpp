// Skeleton document <-> tp::Skeleton.
#include "tensepose/bridge/skeleton_convert.h"

#include <string>

#include "tensepose/bridge/error_convert.h"
#include "tensepose/bridge/pose_convert.h"
#include "tensepose/core/picking.h"

namespace tp::bridge {

protocol::Result<Skeleton> to_core(const protocol::SkeletonDoc& doc, const Mesh& mesh) {
  Skeleton skeleton;
  skeleton.joints.reserve(doc.joints.size());
  for (std::size_t i = 0; i < doc.joints.size(); ++i) {
    const protocol::JointDoc& in = doc.joints[i];
    const std::string path = "/joints/" + std::to_string(i);
    Joint joint;
    joint.name = in.id;
    joint.alpha = in.alpha;
    joint.beta = in.beta;
    if (in.ray) {
      auto placed = place_joint_from_ray(mesh, to_core(in.ray->origin), to_core(in.ray->direction));
      if (!placed.is_ok()) return ray_error(placed.error(), path + "/ray");
      joint.rest_position = placed->position;
      joint.seed_faces = placed->seed_faces;
    } else {
      joint.rest_position = to_core(*in.position);
      if (in.seed_faces) {
        const auto faces = static_cast<std::int32_t>(mesh.num_faces());
        for (int k = 0; k < 2; ++k) {
          std::int32_t f = (*in.seed_faces)[static_cast<std::size_t>(k)];
          if (f >= faces) {
            return protocol::Error{protocol::ErrorCode::kInvalidArgument,
                                   "seed face " + std::to_string(f) + " is not a face of the mesh",
                                   path + "/seed_faces/" + std::to_string(k)};
          }
        }
        joint.seed_faces = *in.seed_faces;
      }
    }
    skeleton.joints.push_back(std::move(joint));
  }
  for (std::size_t i = 0; i < doc.segments.size(); ++i) {
    const auto& [a, b] = doc.segments[i];
    auto ia = skeleton.find(a);
    auto ib = skeleton.find(b);
    if (!ia || !ib) {
      return protocol::Error{protocol::ErrorCode::kUnknownId, "no joint '" + (ia ? b : a) + "'",
                             "/segments/" + std::to_string(i) + (ia ? "/1" : "/0")};
    }
    skeleton.segments.push_back(Segment{*ia, *ib});
  }
  return skeleton;
}

protocol::SkeletonDoc to_doc(const Skeleton& skeleton, double stiffness, double gamma) {
  protocol::SkeletonDoc doc;
  doc.stiffness = stiffness;
  doc.gamma = gamma;
  for (const Joint& j : skeleton.joints) {
    protocol::JointDoc out;
    out.id = j.name;
    out.position = to_wire(j.rest_position);
    out.alpha = j.alpha;
    out.beta = j.beta;
    if (j.seed_faces[0] >= 0) out.seed_faces = j.seed_faces;
    doc.joints.push_back(std::move(out));
  }
  for (const Segment& s : skeleton.segments) {
    doc.segments.emplace_back(skeleton.joints[static_cast<std::size_t>(s.a)].name,
                              skeleton.joints[static_cast<std::size_t>(s.b)].name);
  }
  return doc;
}

}  // namespace tp::bridge
