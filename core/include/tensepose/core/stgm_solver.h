// StgmSolver: quasi-static equilibrium of the Skeleton TGM for a pose (STGM.md section 3).
//
// Unknowns: the rigid transform of every free hub (position + rotation) and the position of
// every interior node. Fixed hubs are boundary conditions. Members are springs with their rest
// lengths: struts stiff, cables soft and tension-only (a slack cable keeps a small fraction of
// its stiffness so the problem stays well posed). The energy
//     E = 1/2 sum_m k_m (|x_a - x_b| - L_m)^2
// is minimised by Newton's method with its full Hessian (geometric stiffness included) and
// Levenberg damping, raised until the damped system is positive definite and the step lowers E.
// The system is solved by static condensation (stgm_condensation.h): each unit's 6 interior
// nodes are eliminated with one 18 x 18 Cholesky, leaving 6 unknowns per joint in a sparse
// LDL^T (symbolic analysis done once per structure), so an iteration costs time linear in the
// number of joints. There is no time stepping, hence nothing that can oscillate ("no vibration
// or divergence", section 4).
//
// Large edits have several equilibria. When one rigid motion explains the fixed hubs' edit
// (Kabsch fit, the rest within one substep), it moves the whole structure exactly: rigid
// motions cost no energy. Otherwise the fixed hubs go from their current to their target
// transforms in substeps of bounded rotation and translation, each warm-started from the
// previous one, so the structure follows the same branch a slow drag would.
//
// Why a free branch could fold if it were solved, and why it is placed. Members only resist
// changes of length, and a unit has other realisations with nearly the same member lengths:
// on the creature, with the head pulled far out and then released, the chest-neck unit
// settled turned by 88 degrees at 26% of its length with every member within 2% (7% for a
// slack cable) of its rest length -- a local minimum of E a few percent above zero; random
// edits also found units turned inside out (far hub mirrored through the near one). Stiffer
// slack cables do not remove these minima, they are geometry. But a part of the structure that
// hangs by one joint from the rest (no fixed joint beyond it) carries no load: its global
// minimum is zero energy, the rest shape moved rigidly with the hub it hangs from. So those
// parts are taken out of the solve and placed exactly (stgm_branches.h): the loaded core is
// solved, then every hanging branch follows its hub. That holds whatever the edit history.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <vector>

#include "tensepose/core/pose.h"
#include "tensepose/core/stgm_structure.h"

namespace tp {

struct StgmSolverOptions {
  // Struts 10x stiffer than cables and slack cables at 5%: with these, a 90 degree twist of a
  // 6-segment bar distributes linearly (15, 30, 45, 60, 75 degrees; tests/core).
  double strut_stiffness = 10.0;  // relative to cables
  double cable_stiffness = 1.0;
  double slack_fraction = 0.05;       // stiffness kept by a cable shorter than its rest length
  double max_substep_degrees = 15.0;  // rotation of any fixed hub per substep
  double max_substep_length = 0.5;    // translation of any fixed hub per substep, times l_s
  int max_iterations = 200;           // Levenberg-Marquardt iterations per substep (bound)
  double tolerance = 1e-11;           // stop when RMS member length error / l_s is below
  // Stop when a step moves nothing more than this (times l_s, or radians) or lowers the
  // energy by less than this fraction: the equilibrium is reached to that precision.
  double step_tolerance = 1e-9;
};

// The simulated state: one rigid transform per hub (joint) and the interior nodes.
struct StgmState {
  std::vector<Eigen::Vector3d> hub_position;     // world position of the joint
  std::vector<Eigen::Quaterniond> hub_rotation;  // rotation relative to rest
  std::vector<Eigen::Vector3d> interior;         // interior node positions

  static StgmState rest(const StgmStructure& structure);
};

struct StgmSolveReport {
  int substeps = 0;
  int iterations = 0;     // total over substeps
  double residual = 0.0;  // RMS of (length - rest length) / l_s over active members, final
  bool converged = true;
  double solve_ms = 0.0;
};

// World position of node n in `state`.
Eigen::Vector3d node_position(const StgmStructure& structure, const StgmState& state,
                              std::int32_t node);

class StgmSolver {
 public:
  StgmSolver(std::shared_ptr<const StgmStructure> structure, StgmSolverOptions options);
  ~StgmSolver();
  StgmSolver(StgmSolver&&) noexcept;
  StgmSolver& operator=(StgmSolver&&) noexcept;

  // Solves in place; `pose` must have one target slot per joint (validate_pose).
  StgmSolveReport solve(StgmState& state, const Pose& pose);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace tp
