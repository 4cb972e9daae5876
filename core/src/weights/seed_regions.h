// Seed regions (paper 3.3.1 steps 1-3, Eqn. 3.1; STGM.md section 4).
//
//  - seed_radii: r_i, the largest distance from joint p_i to the vertices of its seed faces and
//    of the edge-graph shortest path between them (one face only when the second is -1 or the
//    two faces lie on different components).
//  - label_seed_potential: E_i(q) = 1 - |q - p_i| / (alpha_i r_i); a referenced vertex with some
//    E_i > 0 joins the seed region of the joint with the largest E_i (lowest index on ties) among
//    the joints at most 1.5 max(1, alpha_i) times as far from it as its nearest joint (a user who
//    raises alpha_i asks joint i to reach further, and gets it). E_i divides the distance by
//    r_i, the thickness at the joint, so without that bound a joint in a thick body (r_i ~ the
//    body's half thickness) outranks the joint of a thin limb at the limb's root, where the limb's
//    joint is two or more times nearer: the creature's chest and pelvis would take the top of each
//    leg, the fox's chest and hips the top of its legs (issue 9). Vertices left out go to growth.
//  - remove_islands: each joint's seed region is split into edge-connected pieces; the piece
//    with the largest X = sum of vertex_area * E_i is kept, the others ("islands") are dropped.
//    A joint left with no seed vertex claims the vertex of its seed faces nearest to p_i, from
//    another seed region if that one keeps other vertices: every joint owns a seed region
//    unless its seed faces' vertices are all sole seeds of other joints (compute_weights then
//    reports it in WeightResult::regionless_joints).
#pragma once

#include <cstdint>
#include <vector>

#include "tensepose/core/mesh.h"
#include "tensepose/core/mesh_topology.h"
#include "tensepose/core/status.h"
#include "tensepose/core/weights.h"

namespace tp {

// kInvalidArgument when a joint's r_i is zero (seed faces degenerate onto the joint).
Result<std::vector<double>> seed_radii(const Mesh& mesh, const MeshTopology& topology,
                                       const std::vector<WeightJoint>& joints);

struct SeedLabels {
  std::vector<std::int32_t> joint;  // #V: joint of the seed region, -1 if none
  std::vector<double> potential;    // #V: E of that joint (0 where joint is -1)
};

SeedLabels label_seed_potential(const Mesh& mesh, const MeshTopology& topology,
                                const std::vector<WeightJoint>& joints,
                                const std::vector<double>& radii);

// Drops islands from labels.joint in place; returns the number of vertices dropped.
std::int64_t remove_islands(const Mesh& mesh, const MeshTopology& topology,
                            const std::vector<WeightJoint>& joints, SeedLabels& labels);

}  // namespace tp
