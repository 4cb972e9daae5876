// Weights (paper 3.3) against mesh size: the paper names this step's cost on dense meshes as
// its weak point; the targets are 0.5 s at 100k faces and 5 s at 1M faces on 2 cores.
//
//  - BM_WeightsBar/<faces>: the generated capped bar (shapes.h) with its 6-joint skeleton,
//    built directly at ~10k, ~100k and ~1M faces.
//  - BM_WeightsArm/<level>: the shared arm (16.6k faces) with the 5 joints of arm.tgf,
//    subdivided 1-to-4 level times (66k, 266k, 1.06M faces); skipped without shared meshes.
// gamma = 1.5 with per-joint smoothing radii (the default), all hardware threads. Run with
// --benchmark_repetitions=3 for medians.
#include <benchmark/benchmark.h>

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "tensepose/core/mesh_io.h"
#include "tensepose/core/mesh_topology.h"
#include "tensepose/core/picking.h"
#include "tensepose/core/shapes.h"
#include "tensepose/core/weights.h"

namespace tp {
namespace {

struct Case {
  Mesh mesh;
  MeshTopology topology;
  std::vector<WeightJoint> joints;
  double segment_length = 0.0;
};

// Seed faces by position (picking.h), the average segment length of a chain; each joint's
// smoothing scale is the mean of its segments and the two ends are limb ends, as the Deformer
// sets them (smoothing_radius.h).
Case bind_joints(Mesh mesh, const std::vector<Eigen::Vector3d>& points) {
  Case c;
  c.mesh = std::move(mesh);
  c.topology = build_topology(c.mesh);
  const std::size_t n = points.size();
  for (std::size_t k = 0; k < n; ++k) {
    WeightJoint j;
    j.position = points[k];
    j.seed_faces = place_joint_from_position(c.mesh, points[k])->seed_faces;
    double sum = 0.0;
    int segments = 0;
    for (std::size_t other : {k - 1, k + 1}) {
      if (other < n) {
        sum += (points[other] - points[k]).norm();
        ++segments;
      }
    }
    j.smoothing_length = segments ? sum / segments : 0.0;
    j.limb_end = segments == 1;
    c.joints.push_back(j);
    if (k > 0) c.segment_length += (points[k] - points[k - 1]).norm();
  }
  c.segment_length /= static_cast<double>(n - 1);
  return c;
}

const Case& bar_case(int faces) {
  static std::map<int, Case> cache;
  if (auto it = cache.find(faces); it != cache.end()) return it->second;
  BarOptions o;  // length 6, radius 0.5: sides ~ rings / 2 keeps the triangles near-equilateral
  o.sides = static_cast<int>(std::lround(std::sqrt(faces / 4.0)));
  o.rings = faces / (2 * o.sides);
  const GeneratedShape bar = make_bar(o);
  std::vector<Eigen::Vector3d> points;
  for (const Joint& j : bar.skeleton.joints) points.push_back(j.rest_position);
  return cache[faces] = bind_joints(bar.mesh, points);
}

const Case* arm_case(int level) {
  static std::map<int, Case> cache;
  if (auto it = cache.find(level); it != cache.end()) return &it->second;
  const std::string dir = TENSEPOSE_SHARED_MESHES;
  std::ifstream tgf(dir + "/arm.tgf");
  Result<LoadedMesh> loaded = load_mesh_file(dir + "/arm.obj");
  if (!tgf || !loaded) return nullptr;
  std::vector<Eigen::Vector3d> points;
  std::string line;
  while (std::getline(tgf, line) && !line.empty() && line[0] != '#') {
    std::istringstream in(line);
    int index = 0;
    Eigen::Vector3d p;
    in >> index >> p.x() >> p.y() >> p.z();
    points.push_back(p);
  }
  Mesh mesh = loaded->mesh;
  for (int k = 0; k < level; ++k) mesh = subdivide_midpoint(mesh);
  return &(cache[level] = bind_joints(std::move(mesh), points));
}

void run(benchmark::State& state, const Case& c) {
  WeightOptions o;
  o.gamma = 1.5;
  WeightResult last;
  for (auto _ : state) {
    Result<WeightResult> r = compute_weights(c.mesh, c.topology, c.joints, c.segment_length, o);
    if (!r) {
      state.SkipWithError(r.error().to_string().c_str());
      return;
    }
    last = std::move(r).value();
  }
  state.counters["faces"] = static_cast<double>(c.mesh.num_faces());
  state.counters["centres"] = static_cast<double>(last.smoothing_centres);
  state.counters["h_over_Gamma"] = last.smoothing_spacing / (o.gamma * c.segment_length);
  state.counters["nnz_per_v"] =
      static_cast<double>(last.weights.nonzeros()) / static_cast<double>(c.mesh.num_vertices());
  state.counters["seed_ms"] = last.timings.seeds_ms + last.timings.islands_ms;
  state.counters["growth_ms"] = last.timings.growth_ms;
  state.counters["smooth_ms"] = last.timings.smoothing_ms;
}

void BM_WeightsBar(benchmark::State& state) {
  run(state, bar_case(static_cast<int>(state.range(0))));
}
BENCHMARK(BM_WeightsBar)
    ->Arg(10'000)
    ->Arg(100'000)
    ->Arg(1'000'000)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->UseRealTime();

void BM_WeightsArm(benchmark::State& state) {
  const Case* c = arm_case(static_cast<int>(state.range(0)));
  if (c == nullptr) {
    state.SkipWithError("shared meshes (arm.obj, arm.tgf) not found");
    return;
  }
  run(state, *c);
}
BENCHMARK(BM_WeightsArm)
    ->DenseRange(0, 3)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->UseRealTime();

}  // namespace
}  // namespace tp

BENCHMARK_MAIN();
