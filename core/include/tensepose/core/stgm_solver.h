// StgmSolver: quasi-static equilibrium of the Skeleton TGM for a pose (STGM.md section 3).
//
// Unknowns: the rigid transform of every free hub (position + rotation) and the position of
// every interior node. Fixed hubs are boundary conditions. Members are springs with their rest
// lengths: struts stiff, cables soft and tension-only (a slack cable keeps a small fraction of
// its stiffness so the problem stays well posed). The energy
//     E = 1/2 sum_m k_m (|x_a - x_b| - L_m)^2
//       + 1/2 k_t l_s^2 sum_u |log(R_b R_a^T)|^2      (turn of unit u's hub b against hub a)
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
// A drag step (one substep, the same hubs fixed, the state the last solve returned, the fixed
// hubs moving nearly as they did last time) may start from the secant prediction instead: the
// free unknowns moved again by their last motion, scaled to this one, when that start has the
// lower energy. The equilibrium it relaxes to meets the same tolerances; it only takes fewer
// iterations (about 3 instead of 6 on a smooth drag).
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
//
// Why a twisted bar would buckle without the turn spring (the second term of E). A unit's
// members alone resist a turn of one hub against the other about the segment less and less as
// the turn grows: twisting one unit (length free) raises its energy up to about 100 degrees,
// after which it falls to a second minimum near 140 degrees; the turning moment peaks near 50
// degrees. A chain of such softening units with both ends held is unstable once the turn per
// unit nears that peak: one unit snaps onto the far branch and takes most of the twist while
// the others unwind, it shortens (to 60% on a 150 degree twist of a 6-segment bar; a 120 degree
// twist does the same), its hubs tilt and the bar bows off its axis. Substeps do not help: the
// linear profile is not a minimum there. With the linear turn spring (k_t = turn_stiffness) a
// unit's moment grows with its turn, every unit takes the same share, and 150 and 180 degree
// twists are linear and on the axis (tests/core/stgm_solver_test.cpp). The spring costs
// nothing for rigid motions (both hubs turn alike) and at rest, so rest and rigid invariance
// stay exact.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <vector>

#include "tensepose/core/pose.h"
#include "tensepose/core/stgm_structure.h"

namespace tp {

struct StgmSolverOptions {
  // Struts 10x stiffer than cables and slack cables at 5%: with these and turn_stiffness, a 90,
  // 150 or 180 degree twist of a 6-segment bar distributes linearly (tests/core).
  double strut_stiffness = 10.0;  // relative to cables
  double cable_stiffness = 1.0;
  double slack_fraction = 0.05;  // stiffness kept by a cable shorter than its rest length
  // k_t: a unit's resistance to the turn of one hub against the other, times l_s^2, per radian
  // squared ("Why a twisted bar would buckle" above). Below 0.07 a 180 degree twist of a 6-segment
  // bar still snaps; 0.15 leaves a factor 2 and bends a bar as out of plane as without it.
  double turn_stiffness = 0.15;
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
  int iterations = 0;      // total over substeps
  int factorizations = 0;  // condensed solves (one factorisation each), total over substeps
  int damping_raises = 0;  // Levenberg retries after an indefinite system or a rise of E
  double residual = 0.0;   // RMS of (length - rest length) / l_s over active members, final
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
