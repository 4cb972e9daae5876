// Region growth (paper 3.3.1 step 4, Eqn. 3.2; STGM.md section 4).
//
// All seed regions grow at once in one multi-source Dijkstra on the edge graph. The growth
// potential G_i = g_i / (g_i + t_i), g_i = beta_i * l_s, is largest where t_i / g_i is
// smallest, so the search key of a vertex is t_i / g_i and an edge of length l costs l / g_i
// for the region that crosses it. A vertex goes to the region that reaches it with the smallest
// key. A region grows only through its own vertices (t_i is measured inside R_i), so every
// region stays edge-connected, as the paper's "topologically-continuous" regions are.
//
// t_i is measured from the joint: a seed vertex keeps its seed region and starts at key
// |q - p_i| / g_i, so t_i at a grown vertex is the distance from p_i to a seed vertex plus the
// edge-graph path beyond it. Measured from the seed region's border (t_i = 0 on every seed
// vertex), a joint with a large seed ball starts its growth r_i from the joint while a thin
// limb's joint starts at its small r_i, and the border between them lands down the limb by about
// half the difference: the creature's leg roots would go to the chest and the pelvis (issue 9).
//
// Referenced vertices on a component that holds no seed region go, one by one, to the joint
// nearest by Euclidean distance. Unreferenced vertices (component -1) get region -1.
#pragma once

#include <atomic>
#include <cstdint>
#include <vector>

#include "tensepose/core/mesh.h"
#include "tensepose/core/mesh_topology.h"
#include "tensepose/core/weights.h"

namespace tp {

// Returns false when cancelled (region is then incomplete).
bool grow_regions(const Mesh& mesh, const MeshTopology& topology,
                  const std::vector<WeightJoint>& joints, double segment_length,
                  const std::vector<std::int32_t>& seed_region, std::vector<std::int32_t>& region,
                  const std::atomic<bool>* cancel);

}  // namespace tp
