// Weights: which joints move each vertex, and how much (paper section 3.3).
//
// (I) Region segmentation (3.3.1): seed potential E_i = 1 - d_i / (alpha_i r_i) (Eqn. 3.1),
//     seed regions by topological search, island removal by the area-weighted potential
//     X = sum a_ii E_ii, then simultaneous geodesic growth by G_i = g_i / (g_i + t_i),
//     g_i = beta_i l_s (Eqn. 3.2). Every vertex ends in exactly one region.
// (II) Smoothing (3.3.2): wt_k(q) = sum_{j in R_k} a_j D_j / sum_j a_j D_j,
//     D_j = 1 - t_j / Gamma, Gamma = gamma l_s (Eqn. 3.3), over the vertices q_j within
//     geodesic distance Gamma of q. By default Gamma depends on q: each joint's region gets a
//     radius scaled to its own segments, blended by a 1-Lipschitz field (smoothing_radius.h);
//     per_joint_radius = false gives the paper's single Gamma.
// (III) Painted regions (WeightOptions::region_overrides, the page's region brush): vertices
//     moved by hand into a joint's region after (I), so that (II) runs on the edited regions.
//
// Geodesic distance is Dijkstra on the mesh edge graph (paper ref. [11]).
// Weights are stored sparsely, one row per vertex (CSR), nonzero entries only.
#pragma once

#include <Eigen/Core>
#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <vector>

#include "tensepose/core/mesh.h"
#include "tensepose/core/mesh_topology.h"
#include "tensepose/core/status.h"

namespace tp {

struct WeightJoint {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double alpha = 1.0;
  double beta = 1.0;
  std::array<std::int32_t, 2> seed_faces = {-1, -1};  // second may be -1 (single hit)
  // Smoothing radius of this joint's region (core/src/smoothing_radius.h): Gamma_k =
  // gamma * min(smoothing_length, l_s) (l_s when 0); an end joint's radius is also at most the
  // depth of its region, so that the surface nearest it gets its full weight.
  double smoothing_length = 0.0;
  bool limb_end = false;
};

struct WeightOptions {
  double gamma = 1.5;  // Gamma = gamma * l_s; 0 disables smoothing
  // true: each joint's region is smoothed with its own radius (WeightJoint::smoothing_length,
  // limb_end); false: the paper's single Gamma = gamma * l_s for every joint.
  bool per_joint_radius = true;
  int threads = 0;         // worker threads for the smoothing; 0 = hardware concurrency
  int max_influences = 8;  // keep the largest weights per vertex, renormalised
  // Smoothing (Eqn. 3.3) is exact per vertex when that fits an internal visit budget, else
  // evaluated exactly at sampling centres h apart and interpolated (core/src/weight_smoothing.h).
  // 0 = automatic; > 0 forces the sampled method with h = smoothing_spacing * Gamma.
  double smoothing_spacing = 0.0;
  // Called from the calling thread with a fraction in [0, 1], at most ~100 times.
  std::function<void(double)> progress;
  // Set to true from another thread to abandon the computation (returns kCancelled).
  const std::atomic<bool>* cancel = nullptr;
  // Painted regions: empty, or one entry per vertex, -1 (the automatic region of (I)) or the
  // joint whose region R_i the vertex is put in before the smoothing (Eqn. 3.3). The radius
  // field Gamma(v) is that of the automatic regions, so painting changes the weights only of
  // vertices within Gamma(q) of a painted vertex (within Gamma + 2h where sampled).
  std::vector<std::int32_t> region_overrides;
};

// Sparse per-vertex weights: the joints of vertex v are joint[offsets[v] .. offsets[v+1]),
// with weight[] alongside; weights are > 0 and sum to 1 for every referenced vertex.
struct SkinWeights {
  std::vector<std::int32_t> offsets;  // #V+1
  std::vector<std::int32_t> joint;
  std::vector<double> weight;

  std::int64_t nonzeros() const { return static_cast<std::int64_t>(joint.size()); }
};

struct WeightTimings {
  double seeds_ms = 0, islands_ms = 0, growth_ms = 0, smoothing_ms = 0, total_ms = 0;
};

struct WeightResult {
  std::vector<double> seed_radius;  // r_i per joint (Eqn. 3.1)
  std::vector<std::int32_t>
      seed_region;                   // #V: joint of the seed region (after island removal) or -1
  std::vector<std::int32_t> region;  // #V: final region R_i (-1 only for unreferenced vertices)
  std::int64_t islands_removed = 0;  // vertices dropped from seed regions as islands
  // Joints whose region R_i is empty (they get no weight): reported, never silently dropped.
  std::vector<std::int32_t> regionless_joints;
  std::int64_t smoothing_centres = 0;  // sampling centres used; 0 = exact per vertex
  double smoothing_spacing = 0.0;      // centre spacing h (world units) when sampled
  SkinWeights weights;
  WeightTimings timings;
};

// `segment_length` is l_s (> 0), the length the radii, growth and smoothing scale with
// (Deformer::segment_length gives the skeleton's).
Result<WeightResult> compute_weights(const Mesh& mesh, const MeshTopology& topology,
                                     const std::vector<WeightJoint>& joints, double segment_length,
                                     const WeightOptions& options);

}  // namespace tp
