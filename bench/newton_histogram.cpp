// Newton work per drag step of the STGM solve (issue 13, item 3): histograms of the
// Levenberg-Marquardt iterations, condensed solves (one factorisation each) and damping raises
// per step, and the solve time, over two drags of one joint with the first joint fixed:
// - "sine": server_latency_bench's edit sequence (the last joint turned about z by
//   0.8 sin(0.05 i) rad at its rest position);
// - "random": a seeded random walk of the last joint (each step up to 0.05 l_s per axis and
//   2 degrees about a random axis, kept within 1.5 l_s of its rest position).
// Skeletons: the bars' 6 segments (server_latency_bench's bars), the hand of ../shared/meshes
// (hand.tgf) and the fox's 5-segment principal-axis skeleton (fox.ply); a missing mesh is
// skipped.
//
//   build/ci/bin/newton_histogram [--steps N]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "tensepose/core/mesh_io.h"
#include "tensepose/core/shapes.h"
#include "tensepose/core/stgm_solver.h"
#include "tensepose/core/tgf.h"

namespace tp {
namespace {

struct Named {
  std::string name;
  Skeleton skeleton;
};

std::vector<Named> skeletons() {
  std::vector<Named> out;
  out.push_back({"bar, 6 segments", make_bar({}).skeleton});
  const std::string dir = TENSEPOSE_SHARED_MESHES;
  if (Result<Skeleton> hand = load_tgf_file(dir + "/hand.tgf"); hand.is_ok())
    out.push_back({"hand.tgf", std::move(hand).value()});
  else
    std::printf("(%s/hand.tgf absent: skipped)\n", dir.c_str());
  if (auto fox = load_mesh_file(dir + "/fox.ply"); fox.is_ok())
    out.push_back({"fox, 5 segments", principal_axis_skeleton(fox->mesh, 5)});
  else
    std::printf("(%s/fox.ply absent: skipped)\n", dir.c_str());
  return out;
}

// Count per value, printed as "value:count".
void print_histogram(const char* what, const std::vector<int>& values) {
  std::map<int, int> count;
  double sum = 0.0;
  for (int v : values) {
    ++count[v];
    sum += v;
  }
  std::printf("  %-15s mean %5.2f |", what, sum / static_cast<double>(values.size()));
  for (auto [value, n] : count) std::printf(" %d:%d", value, n);
  std::printf("\n");
}

void run(const Named& s, bool random, int steps) {
  auto structure = std::make_shared<const StgmStructure>(build_stgm(s.skeleton, 1.0).value());
  StgmSolver solver(structure, {});
  StgmState state = StgmState::rest(*structure);
  const std::size_t last = s.skeleton.joints.size() - 1;
  const Eigen::Vector3d rest = s.skeleton.joints[last].rest_position;
  const double ls = structure->segment_length;
  Pose pose = Pose::all_free(s.skeleton);
  pose.targets[0] = JointTarget{s.skeleton.joints[0].rest_position, Eigen::Quaterniond::Identity()};
  JointTarget drag{rest, Eigen::Quaterniond::Identity()};
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::vector<int> iterations, factorizations, raises;
  std::vector<double> ms;
  int unconverged = 0;
  double worst_residual = 0.0;
  for (int i = 1; i <= steps; ++i) {
    if (random) {
      const Eigen::Vector3d move(unit(rng), unit(rng), unit(rng));
      const Eigen::Vector3d next = drag.position + 0.05 * ls * move;
      if ((next - rest).norm() < 1.5 * ls) drag.position = next;
      const Eigen::Vector3d axis = Eigen::Vector3d(unit(rng), unit(rng), unit(rng)).normalized();
      drag.rotation = (Eigen::Quaterniond(Eigen::AngleAxisd(2.0 * M_PI / 180.0 * unit(rng), axis)) *
                       drag.rotation)
                          .normalized();
    } else {
      drag.rotation =
          Eigen::Quaterniond(Eigen::AngleAxisd(0.8 * std::sin(0.05 * i), Eigen::Vector3d::UnitZ()));
    }
    pose.targets[last] = drag;
    const StgmSolveReport report = solver.solve(state, pose);
    if (i <= 10) continue;  // warm-up, as server_latency_bench
    iterations.push_back(report.iterations);
    factorizations.push_back(report.factorizations);
    raises.push_back(report.damping_raises);
    ms.push_back(report.solve_ms);
    unconverged += report.converged ? 0 : 1;
    worst_residual = std::max(worst_residual, report.residual);
  }
  std::sort(ms.begin(), ms.end());
  std::printf("%s, %s drag, %zu steps: solve p50 %.3f ms, worst residual %.2e, %d unconverged\n",
              s.name.c_str(), random ? "random" : "sine", ms.size(), ms[ms.size() / 2],
              worst_residual, unconverged);
  print_histogram("iterations", iterations);
  print_histogram("factorizations", factorizations);
  print_histogram("damping raises", raises);
}

}  // namespace
}  // namespace tp

int main(int argc, char** argv) {
  int steps = 300;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (std::string(argv[i]) == "--steps") steps = std::max(20, std::atoi(argv[i + 1]));
  }
  for (const tp::Named& s : tp::skeletons()) {
    tp::run(s, false, steps + 10);
    tp::run(s, true, steps + 10);
  }
  return 0;
}
