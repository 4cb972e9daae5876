// The secant predictor of a drag step (stgm_solver.h): a solver that remembers its last solve
// reaches the same equilibrium as a fresh solver started from the same state (which has no
// history, so no prediction), within the solver's stopping tolerance, and in fewer iterations
// over a smooth drag.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "tensepose/core/shapes.h"
#include "tensepose/core/stgm_solver.h"

namespace tp {
namespace {

TEST(StgmSecant, ASmoothDragReachesTheSameEquilibriumAsAFreshSolveInFewerIterations) {
  const Skeleton skeleton = make_bar({}).skeleton;
  auto structure = std::make_shared<const StgmStructure>(build_stgm(skeleton, 1.0).value());
  const double ls = structure->segment_length;
  StgmSolver remembering(structure, {});
  StgmState state = StgmState::rest(*structure);
  Pose pose = Pose::all_free(skeleton);
  pose.targets[0] = JointTarget{skeleton.joints[0].rest_position, Eigen::Quaterniond::Identity()};
  const std::size_t last = skeleton.joints.size() - 1;
  int iterations = 0, fresh_iterations = 0;
  double worst = 0.0;
  for (int i = 1; i <= 60; ++i) {
    // The last joint turned about z and lifted along a slow arc: a smooth drag of ~2 degrees
    // and ~0.03 l_s per step.
    const double a = 0.04 * i;
    pose.targets[last] = JointTarget{
        skeleton.joints[last].rest_position + Eigen::Vector3d(0, 0.75 * ls * std::sin(a), 0),
        Eigen::Quaterniond(Eigen::AngleAxisd(0.8 * std::sin(a), Eigen::Vector3d::UnitZ()))};
    StgmState fresh_state = state;
    StgmSolver fresh(structure, {});
    const StgmSolveReport fresh_report = fresh.solve(fresh_state, pose);
    const StgmSolveReport report = remembering.solve(state, pose);
    ASSERT_TRUE(report.converged && fresh_report.converged) << "step " << i;
    iterations += report.iterations;
    fresh_iterations += fresh_report.iterations;
    for (std::size_t h = 0; h < state.hub_position.size(); ++h) {
      worst = std::max(worst, (state.hub_position[h] - fresh_state.hub_position[h]).norm() / ls);
      worst = std::max(worst, state.hub_rotation[h].angularDistance(fresh_state.hub_rotation[h]));
    }
  }
  // Both stop once the Newton step still wanted is below kStallStep = 1e-6 l_s (or radians);
  // near a minimum the error is about that step, so 1e-5 leaves a factor 10 (measured: 3e-10).
  EXPECT_LT(worst, 1e-5);
  // The prediction saves work on a smooth drag (measured: 174 iterations against 323).
  EXPECT_LT(iterations, fresh_iterations * 3 / 4);
}

}  // namespace
}  // namespace tp
