// Per-frame cost of posing: STGM solve + blend (paper section 4 reports 47.9, 12.9 and 11.9
// updates/s for 1.9k, 6k and 7.8k faces with 5-6 segments, C# on a Core i3 540).
//
// Each iteration is one interactive drag step: the last joint of a bar moves a little along
// a circle (one substep), the first joint is fixed, the others follow; then the mesh is
// restored and blended. Counters give the median and p99 of the per-frame time in ms.
//
// BM_SolveSkeleton is the STGM solve alone on skeletons of 6 to 24 segments: a 6- and a
// 24-segment bar (both ends fixed, the last one dragged), the hand of ../shared/meshes
// (hand.tgf, 21 joints: wrist and the five fingertips fixed, the index tip dragged, so every
// unit carries load) and a generated branching skeleton (21 joints, the spine ends and all limb
// ends fixed, one limb end dragged).
//
//   build/release/bin/frame_bench --benchmark_counters_tabular=true
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "tensepose/core/deformer.h"
#include "tensepose/core/shapes.h"
#include "tensepose/core/stgm_solver.h"
#include "tensepose/core/tgf.h"

namespace tp {
namespace {

struct Scene {
  Deformer deformer;
  std::size_t last;
};

// A bar with about `faces` faces and a 6-segment skeleton.
Scene make_scene(int faces) {
  const int sides = std::max(8, static_cast<int>(std::sqrt(faces / 10.0)));
  const int rings = std::max(2, faces / (2 * sides));
  GeneratedShape bar = make_bar({.rings = rings, .sides = sides, .skeleton_segments = 6});
  auto mesh = std::make_shared<const Mesh>(std::move(bar.mesh));
  auto topology = std::make_shared<const MeshTopology>(build_topology(*mesh));
  Deformer d = std::move(Deformer::create(mesh, topology, std::move(bar.skeleton))).value();
  if (!d.compute_weights({}).is_ok()) std::abort();
  const std::size_t last = d.skeleton().joints.size() - 1;
  return {std::move(d), last};
}

Pose drag_pose(const Scene& s, int frame) {
  const Skeleton& sk = s.deformer.skeleton();
  Pose pose = Pose::all_free(sk);
  pose.targets[0] = JointTarget{sk.joints[0].rest_position, Eigen::Quaterniond::Identity()};
  const double a = 0.05 * frame;  // ~3 degrees of the drag circle per frame
  const Eigen::Vector3d offset =
      sk.mean_segment_length() * Eigen::Vector3d(0, std::sin(a), 1.0 - std::cos(a));
  pose.targets[s.last] =
      JointTarget{sk.joints[s.last].rest_position + offset, Eigen::Quaterniond::Identity()};
  return pose;
}

void report_percentiles(benchmark::State& state, std::vector<double>& ms) {
  std::sort(ms.begin(), ms.end());
  auto at = [&](double q) {
    return ms[std::min(ms.size() - 1,
                       static_cast<std::size_t>(q * static_cast<double>(ms.size())))];
  };
  state.counters["p50_ms"] = at(0.5);
  state.counters["p99_ms"] = at(0.99);
}

void BM_SolveAndBlend(benchmark::State& state) {
  Scene scene = make_scene(static_cast<int>(state.range(0)));
  Positions out;
  std::vector<double> solve_ms, blend_ms, frame_ms;
  int frame = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    if (!scene.deformer.set_pose(drag_pose(scene, ++frame)).is_ok()) std::abort();
    const StgmSolveReport report = scene.deformer.solve();
    const auto t1 = std::chrono::steady_clock::now();
    scene.deformer.deform(out);
    const auto t2 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(out.data());
    solve_ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    blend_ms.push_back(std::chrono::duration<double, std::milli>(t2 - t1).count());
    frame_ms.push_back(std::chrono::duration<double, std::milli>(t2 - t0).count());
    state.counters["iterations"] = report.iterations;
  }
  std::sort(solve_ms.begin(), solve_ms.end());
  std::sort(blend_ms.begin(), blend_ms.end());
  state.counters["faces"] = static_cast<double>(scene.deformer.mesh().num_faces());
  state.counters["solve_p50_ms"] = solve_ms[solve_ms.size() / 2];
  state.counters["blend_p50_ms"] = blend_ms[blend_ms.size() / 2];
  report_percentiles(state, frame_ms);
}
BENCHMARK(BM_SolveAndBlend)
    ->Arg(2000)
    ->Arg(6000)
    ->Arg(8000)
    ->Arg(20000)
    ->Arg(100000)
    ->Arg(1000000)
    ->Unit(benchmark::kMillisecond)
    ->MinTime(1.0);

// Skeletons of BM_SolveSkeleton, with the joints to fix and the one to drag (the last fixed).
struct SkeletonCase {
  Skeleton skeleton;
  std::vector<std::size_t> fixed;
};

// The joints of degree 1 (ends), in index order.
std::vector<std::size_t> ends(const Skeleton& s) {
  std::vector<int> degree(s.joints.size(), 0);
  for (const Segment& seg : s.segments) {
    ++degree[static_cast<std::size_t>(seg.a)];
    ++degree[static_cast<std::size_t>(seg.b)];
  }
  std::vector<std::size_t> out;
  for (std::size_t j = 0; j < s.joints.size(); ++j)
    if (degree[j] == 1) out.push_back(j);
  return out;
}

std::optional<SkeletonCase> skeleton_case(int which) {
  SkeletonCase c;
  if (which == 0 || which == 1) {
    c.skeleton =
        make_bar({.length = which == 0 ? 6.0 : 24.0, .skeleton_segments = which == 0 ? 6 : 24})
            .skeleton;
    c.fixed = {0, c.skeleton.joints.size() - 1};
  } else if (which == 2) {
    Result<Skeleton> hand = load_tgf_file(std::string(TENSEPOSE_SHARED_MESHES) + "/hand.tgf");
    if (!hand.is_ok()) return std::nullopt;
    c.skeleton = std::move(hand).value();
    c.fixed = ends(c.skeleton);
  } else {
    c.skeleton = make_branching_skeleton();
    c.fixed = ends(c.skeleton);
  }
  return c;
}

void BM_SolveSkeleton(benchmark::State& state) {
  std::optional<SkeletonCase> c = skeleton_case(static_cast<int>(state.range(0)));
  if (!c) {
    state.SkipWithError("hand.tgf not found in TENSEPOSE_SHARED_MESHES");
    return;
  }
  auto structure = std::make_shared<const StgmStructure>(build_stgm(c->skeleton, 1.0).value());
  StgmSolver solver(structure, {});
  StgmState stgm = StgmState::rest(*structure);
  Pose pose = Pose::all_free(c->skeleton);
  for (std::size_t j : c->fixed) {
    pose.targets[j] =
        JointTarget{c->skeleton.joints[j].rest_position, Eigen::Quaterniond::Identity()};
  }
  const std::size_t drag = c->fixed.back();
  const double ls = structure->segment_length;
  std::vector<double> ms;
  int frame = 0, iterations = 0;
  for (auto _ : state) {
    const double a = 0.05 * ++frame;  // ~3 degrees of the drag circle per step
    pose.targets[drag]->position = c->skeleton.joints[drag].rest_position +
                                   ls * Eigen::Vector3d(0, std::sin(a), 1.0 - std::cos(a));
    const StgmSolveReport report = solver.solve(stgm, pose);
    ms.push_back(report.solve_ms);
    iterations += report.iterations;
  }
  state.counters["joints"] = static_cast<double>(c->skeleton.joints.size());
  state.counters["unknowns"] = static_cast<double>(
      6 * c->skeleton.joints.size() + 3 * static_cast<std::size_t>(structure->num_interior));
  state.counters["iterations"] = static_cast<double>(iterations) / std::max(1, frame);
  report_percentiles(state, ms);
}
// 0: bar, 6 segments; 1: bar, 24 segments; 2: hand.tgf (21 joints); 3: branching (21 joints).
BENCHMARK(BM_SolveSkeleton)->DenseRange(0, 3)->Unit(benchmark::kMillisecond)->MinTime(1.0);

}  // namespace
}  // namespace tp

BENCHMARK_MAIN();
