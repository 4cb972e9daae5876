// Rig: the posed mesh as a skinned glTF 2.0 binary (GLB) that engines and DCC tools play, and
// the skeleton of a skinned GLB read back.
//
// What the file holds (glTF 2.0 section 3.7.3, "Skins"):
// - the rest mesh (POSITION, indices) on a root node without transform;
// - one node per joint, in a tree: a spanning tree of the skeleton graph per connected component
//   (breadth-first from the component's centre, the joint of least eccentricity), every
//   component's root a child of one "tensepose root" node, so all joints share a common root;
//   segments the tree cannot hold (those closing cycles) are kept by name in the skin's extras;
// - the skin: inverseBindMatrices = F_k^-1, where F_k = [U V W | p_k] is joint k's rest frame
//   (Eqns. 3.5-3.7, the frame the parametrization of Eqn. 3.4 is taken in); the root node is the
//   last skin joint, with the identity as inverse bind matrix, and carries vertices that have no
//   weight (they keep their rest position, as in the restore);
// - JOINTS_0/WEIGHTS_0: per vertex the 4 largest weights, renormalised to sum 1;
// - the pose: each joint node's TRS is its local part of F'_k, the deformed frame (world matrix of
//   the node = F'_k; local = parent world^-1 * world). Linear skinning then gives
//   sum_k w_k F'_k F_k^-1 q = sum_k w_k (p'_k + R'_k R_k^T (q - p_k)), which is exactly the
//   linear blend of Eqn. 3.8 with the same weights;
// - optionally an animation, one keyframe per pose (LINEAR translation and rotation channels of
//   every joint node), the node TRS being the first keyframe.
//
// Exact and approximate: for BlendMode::kLinear and vertices with at most 4 influences the file
// reproduces our frames up to float32 rounding. A vertex with more influences loses the smallest
// (their share is reported in RigExportStats and redistributed by renormalisation). A session
// posed with BlendMode::kDualQuaternion is still written as the linear blend: glTF skins are
// linear, so players show the linear-blend frame of the same joint frames.
//
// Joint nodes carry their alpha, beta and exact (double) rest position in extras.tensepose; the
// reader uses that rest position only where it agrees with the inverse bind matrix to float32
// precision, so an edited file is read from its inverse bind matrices.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "tensepose/core/deformer.h"
#include "tensepose/core/mesh.h"
#include "tensepose/core/parametrization.h"
#include "tensepose/core/skeleton.h"
#include "tensepose/core/status.h"
#include "tensepose/core/weights.h"

namespace tp {

// One pose of the rig: the frame of every joint (Deformer::joint_frames()) at `time` seconds.
struct RigKeyframe {
  double time = 0.0;
  std::vector<JointFrame> frames;
};

struct RigExportStats {
  std::int64_t vertices = 0;
  std::int64_t truncated_vertices = 0;   // vertices with more than 4 influences
  double max_dropped_weight = 0.0;       // largest weight sum cut from one vertex (before renorm)
  std::int64_t unweighted_vertices = 0;  // bound to the root: they keep their rest position
  std::int64_t extra_segments = 0;       // segments outside the spanning tree (cycles)
};

struct RigExport {
  std::vector<std::uint8_t> glb;
  RigExportStats stats;
};

struct RigInput {
  const Mesh* mesh = nullptr;
  const Skeleton* skeleton = nullptr;
  const SkinWeights* weights = nullptr;  // #V rows, joints of `skeleton`
  std::vector<JointFrame> rest_frames;   // F_k, one per joint (Deformer::rest_frames())
};

// kInvalidArgument when the sizes disagree, keyframes is empty, a frame or time is not finite,
// or times are not strictly increasing from >= 0.
Result<RigExport> export_rig(const RigInput& input, std::span<const RigKeyframe> keyframes);
// The deformer's mesh, skeleton, weights and rest frames; kInvalidArgument without weights.
Result<RigExport> export_rig(const Deformer& deformer, std::span<const RigKeyframe> keyframes);

// The skeleton of a skinned GLB (its first skin): one joint per skin joint at its rest world
// position (the mesh node's world matrix times the inverse of the joint's inverse bind matrix,
// i.e. in the space the mesh loader places the vertices in; without inverse bind matrices the
// joint node's world position), named after the node ("joint<i>" when unnamed, "_<i>" appended
// to repeated names); a segment from each joint to its nearest joint ancestor; plus what
// export_rig keeps in extras (the extra segments, alpha, beta). The "tensepose root" node is not a
// joint. kNotFound when the file has no skin; kParseError for a malformed file or skin (checked
// as load_mesh_bytes checks GLB uploads); kInvalidArgument when the skeleton is not valid
// (validate_skeleton).
Result<Skeleton> read_rig_skeleton(std::span<const std::uint8_t> glb);
Result<Skeleton> load_rig_skeleton_file(const std::string& path);

}  // namespace tp
