// compute_weights: input validation and the pipeline of paper 3.3 (see weights.h):
// seed radii and seed potential (Eqn. 3.1), island removal, growth (Eqn. 3.2), smoothing
// (Eqn. 3.3), with the painted regions applied between growth and smoothing. Each step lives in its
// own file; this one checks inputs, times the steps and maps their progress onto [0, 1] (the
// smoothing dominates, so it gets most of the range).
#include <chrono>
#include <cmath>
#include <string>

#include "tensepose/core/weights.h"
#include "weights/parallel_chunks.h"
#include "weights/region_growth.h"
#include "weights/seed_regions.h"
#include "weights/smoothing_radius.h"
#include "weights/weight_smoothing.h"

namespace tp {
namespace {

Status validate(const Mesh& mesh, const MeshTopology& topology,
                const std::vector<WeightJoint>& joints, double segment_length,
                const WeightOptions& options) {
  const auto nv = static_cast<std::size_t>(mesh.num_vertices());
  if (topology.offsets.size() != nv + 1 || topology.vertex_area.size() != nv ||
      topology.component.size() != nv) {
    return invalid_argument("weights: topology was not built for this mesh (vertex count differs)");
  }
  if (joints.empty()) return invalid_argument("weights: at least one joint is required");
  if (!(segment_length > 0.0) || !std::isfinite(segment_length)) {
    return invalid_argument("weights: segment_length must be finite and > 0");
  }
  if (!(options.gamma >= 0.0) || !std::isfinite(options.gamma)) {
    return invalid_argument("weights: gamma must be finite and >= 0");
  }
  if (options.threads < 0) return invalid_argument("weights: threads must be >= 0");
  if (options.max_influences < 1) return invalid_argument("weights: max_influences must be >= 1");
  if (!(options.smoothing_spacing >= 0.0) || !std::isfinite(options.smoothing_spacing)) {
    return invalid_argument("weights: smoothing_spacing must be finite and >= 0");
  }
  if (!options.region_overrides.empty()) {
    if (options.region_overrides.size() != nv) {
      return invalid_argument(
          "weights: region_overrides must be empty or have one entry per "
          "vertex (" +
          std::to_string(nv) + ")");
    }
    const auto count = static_cast<std::int32_t>(joints.size());
    for (std::size_t v = 0; v < nv; ++v) {
      const std::int32_t k = options.region_overrides[v];
      if (k < -1 || k >= count) {
        return invalid_argument("weights: region override of vertex " + std::to_string(v) +
                                " is neither -1 nor a joint in [0, " + std::to_string(count) + ")");
      }
    }
  }
  for (std::size_t i = 0; i < joints.size(); ++i) {
    const WeightJoint& j = joints[i];
    const std::string name = "weights: joint " + std::to_string(i) + ": ";
    if (!j.position.allFinite()) return invalid_argument(name + "position is not finite");
    if (!(j.alpha > 0.0) || !std::isfinite(j.alpha)) {
      return invalid_argument(name + "alpha must be finite and > 0");
    }
    if (!(j.beta > 0.0) || !std::isfinite(j.beta)) {
      return invalid_argument(name + "beta must be finite and > 0");
    }
    if (!(j.smoothing_length >= 0.0) || !std::isfinite(j.smoothing_length)) {
      return invalid_argument(name + "smoothing_length must be finite and >= 0");
    }
    if (j.seed_faces[0] < 0 || j.seed_faces[0] >= mesh.num_faces()) {
      return invalid_argument(name + "seed face " + std::to_string(j.seed_faces[0]) +
                              " is out of range [0, " + std::to_string(mesh.num_faces()) + ")");
    }
    if (j.seed_faces[1] < -1 || j.seed_faces[1] >= mesh.num_faces()) {
      return invalid_argument(name + "second seed face " + std::to_string(j.seed_faces[1]) +
                              " is neither -1 nor in range [0, " +
                              std::to_string(mesh.num_faces()) + ")");
    }
  }
  return Status::ok();
}

// Puts each painted vertex into its joint's region; an unreferenced vertex (region -1) stays
// out of every region, since it has no edges to smooth over.
void paint_regions(const std::vector<std::int32_t>& overrides, std::vector<std::int32_t>& region) {
  for (std::size_t v = 0; v < overrides.size(); ++v) {
    if (overrides[v] >= 0 && region[v] >= 0) region[v] = overrides[v];
  }
}

class Stopwatch {
 public:
  double lap_ms() {
    const auto now = std::chrono::steady_clock::now();
    const double ms = std::chrono::duration<double, std::milli>(now - last_).count();
    last_ = now;
    return ms;
  }

 private:
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

}  // namespace

Result<WeightResult> compute_weights(const Mesh& mesh, const MeshTopology& topology,
                                     const std::vector<WeightJoint>& joints, double segment_length,
                                     const WeightOptions& options) {
  if (Status s = validate(mesh, topology, joints, segment_length, options); !s) return s;
  Stopwatch clock;
  ProgressReporter progress(options.progress);
  WeightResult result;

  Result<std::vector<double>> radii = seed_radii(mesh, topology, joints);
  if (!radii) return radii.error();
  result.seed_radius = std::move(radii).value();
  SeedLabels labels = label_seed_potential(mesh, topology, joints, result.seed_radius);
  result.timings.seeds_ms = clock.lap_ms();
  progress.report(0.05);
  if (is_cancelled(options.cancel)) return cancelled("cancelled");

  result.islands_removed = remove_islands(mesh, topology, joints, labels);
  result.seed_region = std::move(labels.joint);
  result.timings.islands_ms = clock.lap_ms();
  progress.report(0.1);
  if (is_cancelled(options.cancel)) return cancelled("cancelled");

  if (!grow_regions(mesh, topology, joints, segment_length, result.seed_region, result.region,
                    options.cancel)) {
    return cancelled("cancelled");
  }
  // The radius field of the automatic regions: painting then changes no radius, only the
  // regions the smoothing averages (weights.h, (III)).
  const std::vector<double> radius =
      smoothing_radii(mesh, topology, joints, result.region, segment_length, options);
  paint_regions(options.region_overrides, result.region);
  std::vector<char> owns(joints.size(), 0);
  for (std::int32_t r : result.region) {
    if (r >= 0) owns[static_cast<std::size_t>(r)] = 1;
  }
  for (std::size_t i = 0; i < joints.size(); ++i) {
    if (!owns[i]) result.regionless_joints.push_back(static_cast<std::int32_t>(i));
  }
  result.timings.growth_ms = clock.lap_ms();
  progress.report(0.2);

  SmoothedWeights smoothed;
  if (!smooth_weights(topology, result.region, radius, static_cast<std::int32_t>(joints.size()),
                      options, progress, 0.2, 1.0, smoothed)) {
    return cancelled("cancelled");
  }
  result.weights = std::move(smoothed.weights);
  result.smoothing_centres = smoothed.centres;
  result.smoothing_spacing = smoothed.spacing;
  result.timings.smoothing_ms = clock.lap_ms();
  result.timings.total_ms = result.timings.seeds_ms + result.timings.islands_ms +
                            result.timings.growth_ms + result.timings.smoothing_ms;
  progress.set_phase(0.0, 1.0);
  progress.report(1.0);
  return result;
}

}  // namespace tp
