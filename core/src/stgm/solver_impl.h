// The solver's state and steps (stgm_solver.h), shared by the files that define them:
// stgm_solver.cpp (unknowns, energy, the Levenberg-Marquardt loop and the substepped solve) and
// newton_system.cpp (the Newton system of the member energy and the turn springs, unit by unit,
// and the step taken from its condensed solution).
#pragma once

#include <memory>
#include <utility>
#include <vector>

#include "stgm/member_terms.h"
#include "stgm/rigid_motion.h"
#include "stgm/stgm_condensation.h"
#include "tensepose/core/stgm_branches.h"
#include "tensepose/core/stgm_solver.h"

namespace tp {

struct StgmSolver::Impl {
  std::shared_ptr<const StgmStructure> st;
  StgmSolverOptions opt;

  // Unknown blocks: 6 per hub that owns loop ends (position, rotation), 3 per interior node.
  std::vector<int> hub_block;       // per hub, -1 when the hub has no ends (isolated joint)
  std::vector<int> interior_block;  // per interior node
  std::vector<int> block_offset, block_size, block_hub;
  std::vector<int> node_block;  // per node
  int n_vars = 0;

  // An active member and where its nodes sit in its unit's local system (stgm_condensation.h):
  // offset of the node's block and its width (6 for a hub end, 3 for an interior node).
  struct MemberSlots {
    std::int32_t member;
    int unit;
    int la, lb;  // local offsets
  };
  std::vector<MemberSlots> active;
  StgmCondensation condensation;
  Eigen::VectorXd hub_step;
  std::vector<StgmCondensation::InteriorStep> interior_step;

  // Scratch.
  std::vector<Eigen::Vector3d> node_world;
  std::vector<Eigen::Matrix3d> hub_matrix;
  std::vector<Eigen::Quaterniond> last_rotation;
  Eigen::VectorXd gradient, step, diag;
  StgmState trial;                // scratch of relax(), kept to avoid allocating it on every solve
  std::vector<char> block_fixed;  // fixed hubs, and the hanging parts (not solved)
  HangingBranches hanging;
  double warm_damping = 1e-9;  // the last relaxation's first accepted damping (relax())

  Impl(std::shared_ptr<const StgmStructure> s, StgmSolverOptions o)
      : st(std::move(s)), opt(o), condensation(*st) {
    build_blocks();
    build_pattern();
  }

  void add_block(int size, int hub);

  void build_blocks();

  // Local offset of a node in its unit's system: hub a, hub b (6 each), interior nodes (3 each).
  static int local_offset(std::int32_t node);

  void build_pattern();

  void update_world(const StgmState& s);

  double stiffness(const StgmMember& m, double length) const;

  // Energy 1/2 sum k (l - L)^2 and the sum of squared relative length errors, at node_world.
  std::pair<double, double> energy() const;

  // w = log(R_b R_a^T) of unit u's hubs, at the state update_world() last saw.
  Eigen::Vector3d unit_turn(std::size_t u) const;

  // A hub end's world position x = c + R o and its Jacobian (member_terms.h), q = R o.
  detail::MemberJacobian<6> hub_jacobian(std::int32_t node, const StgmState& s,
                                         Eigen::Vector3d& q) const;

  // Newton system of E = 1/2 sum k (l - L)^2, unit by unit (stgm_condensation.h), with the
  // full second-order terms (geometric stiffness k (l - L) d2l, and the exponential map's
  // curvature at hub ends). It may be indefinite away from equilibrium (compressed struts);
  // the Levenberg damping in relax() is raised until it is positive definite. Also fills the
  // global gradient and diagonal (per variable) that the stopping tests use.
  void assemble(const StgmState& s);

  void add_turn_terms(std::size_t u, double k);

  // Global gradient and Hessian diagonal from the unit systems.
  void scatter_gradient_and_diagonal();

  // The condensed solution in the global block layout of `step`.
  void gather_step();

  void apply_step(const StgmState& from, StgmState& to) const;

  // The Newton step estimated per variable as gradient / undamped diagonal (`diag`), largest
  // over the free blocks: positions in segment lengths, rotations in radians.
  double jacobi_step(double ls) const;

  // The largest component of `step`: positions in segment lengths, rotations in radians.
  double largest_step(double ls) const;

  // Substep k of `substeps` from `start` (stgm_solver.cpp): the fixed hubs on their way to the
  // targets, the free unknowns of `state` following the rigid part.
  void predict(const detail::RigidMotion& rigid, const StgmState& start, const Pose& pose, int k,
               int substeps, StgmState& state) const;

  // The secant predictor (stgm_solver.cpp): the last solve's start and result, its fixed hubs
  // and their motion (fixed_motion()), and this solve's.
  StgmState last_in, last_out;
  std::vector<char> last_fixed;
  std::vector<double> last_motion, motion;
  void fixed_motion(const StgmState& from, const Pose& pose, double ls,
                    std::vector<double>& out) const;
  double secant_fraction(const StgmState& start, const std::vector<char>& hub_fixed) const;
  void extrapolate(double alpha, StgmState& s) const;

  // Levenberg-Marquardt at fixed boundary conditions. Adds its iterations, condensed solves
  // and damping raises to `report`; returns whether it converged.
  bool relax(StgmState& s, StgmSolveReport& report);

  // Moves the fixed hubs from their current to their target transforms: the best-fit rigid
  // part of that motion is applied to the whole structure (exact: rigid motions cost no
  // energy), the non-rigid remainder in substeps of bounded rotation and translation, each
  // relaxed by Levenberg-Marquardt from the previous one.
  StgmSolveReport solve(StgmState& state, const Pose& pose);
};

}  // namespace tp
