// Weight smoothing (paper 3.3.2, Eqn. 3.3; STGM.md section 4), built for 1M-face meshes.
//
// Exact definition: for a vertex q, over the vertices q_j with edge-graph distance t_j < Gamma
// (Gamma = Gamma(q), the radius field of smoothing_radius.h; gamma * l_s everywhere in the
// paper), wt_k(q) = sum_{q_j in R_k} a_j D_j / sum_j a_j D_j, D_j = 1 - t_j/Gamma. In (b) below
// Gamma stands for the largest radius when B and h are chosen (the choice the paper's single
// Gamma would give, so the cost is at most that); each search uses its own vertex's radius.
// One bounded Dijkstra per vertex costs V * B visits, B = vertices in a Gamma-ball; on dense
// meshes B reaches 1e4-1e5 and that is the paper's named weak point. So:
//
//  (a) Exact: when V * B (B measured on a few sample balls) fits the visit budget
//      max(kMinVisits, kVisitsPerVertex * V), every vertex gets its own bounded Dijkstra.
//  (b) Sampled: otherwise, centres are chosen greedily h apart (a vertex becomes a centre when
//      no centre is within h of it; each new centre floods radius h), Eqn. 3.3 is evaluated
//      exactly at each centre (radius Gamma), and each vertex blends the centres within 2h with
//      tent weights 1 - d / 2h (every vertex has one within h, so the blend is never empty).
//      h is chosen so that the centre searches, #centres * B * (1 + h/Gamma)^2 visits, fit the
//      budget; for a 2D-like ball this gives h/Gamma independent of the resolution, so the
//      error does not grow with mesh density while the cost stays linear in V.
//      Region interiors stay exact: each centre search runs on to radius Gamma + h or to the
//      first vertex of another region (distance f); a vertex at distance d from a centre with
//      d + Gamma <= f has a Gamma-ball inside one region, so its exact weight is 1 for that
//      region and it gets exactly that.
//
// Searches run on options.threads threads with per-thread scratch; rows keep the
// options.max_influences largest weights, renormalised to sum 1 (joint ids ascending).
// With gamma = 0 every referenced vertex gets its region's joint with weight 1.
#pragma once

#include <cstdint>
#include <vector>

#include "tensepose/core/mesh_topology.h"
#include "tensepose/core/weights.h"
#include "weights/parallel_chunks.h"

namespace tp {

struct SmoothedWeights {
  SkinWeights weights;
  std::int64_t centres = 0;  // 0 = exact per vertex
  double spacing = 0.0;      // h when sampled
};

// Returns false when cancelled. Progress is reported in [progress_lo, progress_hi].
// radius: Gamma(v) per vertex (smoothing_radius.h).
bool smooth_weights(const MeshTopology& topology, const std::vector<std::int32_t>& region,
                    const std::vector<double>& radius, std::int32_t num_joints,
                    const WeightOptions& options, ProgressReporter& progress, double progress_lo,
                    double progress_hi, SmoothedWeights& out);

}  // namespace tp
