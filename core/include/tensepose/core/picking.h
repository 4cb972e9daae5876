// Picking: where a click puts a joint (paper 3.2 "selection", 3.3.1 step 1; STGM.md section 2).
//
// A click is a ray. The joint goes midway between the first two faces the ray crosses (entry
// and exit of the local shape); those two faces become the joint's seed faces. With a single
// hit the joint goes at that hit. A joint given as a 3D position gets the two faces such a ray
// across the local thickness would cross: the nearest face, and the nearest face on the other
// side of the joint (its closest point beyond the plane through the joint perpendicular to the
// direction of the first); see place_joint_near in picking.cpp for why.
// Brute force over all faces (a click is rare; 1M faces take ~20 ms).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

#include "tensepose/core/mesh.h"
#include "tensepose/core/status.h"

namespace tp {

struct RayHit {
  std::int32_t face = -1;
  double t = 0.0;  // distance along the (normalised) direction
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
};

// All faces crossed by the ray origin + t * direction, t > 0, nearest first.
std::vector<RayHit> intersect_ray(const Mesh& mesh, const Positions& positions,
                                  const Eigen::Vector3d& origin, const Eigen::Vector3d& direction);

struct JointPlacement {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  std::array<std::int32_t, 2> seed_faces = {-1, -1};
  int hits = 0;  // faces the ray crossed (0 for placement by position)
};

// kInvalidArgument for a non-finite or zero direction; kNotFound when the ray misses.
Result<JointPlacement> place_joint_from_ray(const Mesh& mesh, const Eigen::Vector3d& origin,
                                            const Eigen::Vector3d& direction);

// kInvalidArgument when the mesh has no faces or the position is not finite.
Result<JointPlacement> place_joint_from_position(const Mesh& mesh, const Eigen::Vector3d& position);

// Distance from a point to the nearest face, and that face.
struct NearestFace {
  std::int32_t face = -1;
  double distance = 0.0;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
};
NearestFace nearest_face(const Mesh& mesh, const Eigen::Vector3d& position);

// place_joint_from_position when the nearest face is known already (the search is O(faces)).
// The mesh must have faces and `nearest` must be nearest_face(mesh, position).
JointPlacement place_joint_near(const Mesh& mesh, const Eigen::Vector3d& position,
                                const NearestFace& nearest);

}  // namespace tp
