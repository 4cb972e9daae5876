// Skeleton document <-> tp::Skeleton.
//
// to_core places joints given by a ray on `mesh` (picking.h: midway between the first two faces
// hit; those faces become the seed faces), keeps given seed faces, and resolves segment ids.
// Errors carry the path of the joint or segment at fault (ray_miss at /joints/i/ray). Whether
// the skeleton is valid (validate_skeleton: unique names, segments between distinct joints...)
// and fits the mesh (joints inside, seed faces valid) is checked once, by tp::Deformer::create.
#pragma once

#include "tensepose/core/mesh.h"
#include "tensepose/core/skeleton.h"
#include "tensepose/protocol/error.h"
#include "tensepose/protocol/skeleton_doc.h"

namespace tp::bridge {

protocol::Result<Skeleton> to_core(const protocol::SkeletonDoc& doc, const Mesh& mesh);

// The bound document: every joint by position with its seed faces; stiffness and gamma as given.
protocol::SkeletonDoc to_doc(const Skeleton& skeleton, double stiffness, double gamma);

}  // namespace tp::bridge
