// Smoothing radius per vertex, Gamma(v), for the weight smoothing (paper 3.3.2, Eqn. 3.3).
//
// The paper uses one Gamma = gamma * l_s for the whole skeleton. One radius cannot suit a long
// spine and a short foot: large enough to blend the spine, it spreads the leg over the whole
// foot so that the foot's nearest surface never gets full weight and stays behind when the foot
// moves. So each joint k gets its own radius, scaled to its region's own size:
//
//   Gamma_k = gamma * min(l_k, l_s), l_k = mean length of the segments that meet at joint k
//             (WeightJoint::smoothing_length; l_s when 0): joints with short segments get a
//             tighter blend, joints with long ones keep the paper's (and its cost: no smoothing
//             ball is larger than the paper's, so the smoothing costs at most what it did);
//   for an end joint (WeightJoint::limb_end), Gamma_k is also at most the depth of its region:
//             the edge-graph distance from the region's vertex nearest the joint to the nearest
//             vertex of another region, so the surface nearest the joint has weight 1.
//
// A radius that jumped at region borders would make the weights jump there, so the radius is
// the 1-Lipschitz field Gamma(v) = min over vertices u of Gamma_{region(u)} + t(u, v) (t: edge-
// graph distance), one multi-source Dijkstra: inside a region it is that region's radius unless
// a region of smaller radius is nearer than the difference.
//
// With WeightOptions::per_joint_radius false (or joints that set neither field), Gamma(v) is
// the paper's gamma * l_s everywhere.
#pragma once

#include <cstdint>
#include <vector>

#include "tensepose/core/mesh.h"
#include "tensepose/core/mesh_topology.h"
#include "tensepose/core/weights.h"

namespace tp {

// #V radii (0 where region is -1); region is the final R_i of every vertex, segment_length l_s.
std::vector<double> smoothing_radii(const Mesh& mesh, const MeshTopology& topology,
                                    const std::vector<WeightJoint>& joints,
                                    const std::vector<std::int32_t>& region, double segment_length,
                                    const WeightOptions& options);

}  // namespace tp
