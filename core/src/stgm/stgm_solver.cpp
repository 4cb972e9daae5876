// Quasi-static STGM solver: Levenberg-Marquardt over hub rigid transforms and interior nodes
// (see stgm_solver.h). The Newton system of members and turn springs is assembled unit by unit
// in newton_system.cpp; the linear solve condenses out the interior nodes
// (stgm_condensation.h); free-hanging branches are placed, not solved (stgm_branches.h); the
// rigid part of the motion is applied exactly (rigid_motion.h).
#include "tensepose/core/stgm_solver.h"

#include "stgm/rigid_motion.h"
#include "stgm/solver_impl.h"
#include "tensepose/core/stgm_unit.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <tuple>

namespace tp {
namespace {

// A stalled relaxation counts as converged when the Newton step still wanted is below this
// fraction of the segment length (1e-6 l_s: far under the 14-bit frame quantization).
constexpr double kStallStep = 1e-6;

// Damping (relative to the mean Hessian diagonal) at or below which a step is a Newton step for
// the stopping test: the Levenberg term shortens it by a relative 1e-6 at most on every
// direction stiffer than 1e-6 of the mean.
constexpr double kNewtonDamping = 1e-12;

// Relative change of the energy that is round-off (about 50 ulps): E, a sum over hundreds of
// members, cannot tell a step this small from none.
constexpr double kRoundOff = 1e-14;

}  // namespace

void StgmSolver::Impl::add_block(int size, int hub) {
  block_offset.push_back(n_vars);
  block_size.push_back(size);
  block_hub.push_back(hub);
  n_vars += size;
}

void StgmSolver::Impl::build_blocks() {
  hub_block.assign(st->hubs.size(), -1);
  for (std::size_t h = 0; h < st->hubs.size(); ++h) {
    if (st->hubs[h].ends.empty()) continue;
    hub_block[h] = static_cast<int>(block_size.size());
    add_block(6, static_cast<int>(h));
  }
  interior_block.assign(static_cast<std::size_t>(st->num_interior), -1);
  for (int i = 0; i < st->num_interior; ++i) {
    interior_block[static_cast<std::size_t>(i)] = static_cast<int>(block_size.size());
    add_block(3, -1);
  }
  node_block.resize(st->nodes.size());
  for (std::size_t n = 0; n < st->nodes.size(); ++n) {
    const StgmNode& node = st->nodes[n];
    node_block[n] = node.interior >= 0 ? interior_block[static_cast<std::size_t>(node.interior)]
                                       : hub_block[static_cast<std::size_t>(node.hub)];
  }
}

// Local offset of a node in its unit's system: hub a, hub b (6 each), interior nodes (3 each).
int StgmSolver::Impl::local_offset(std::int32_t node) {
  const int local = node % stgm_unit::kNodes;
  return local < 3 ? 0 : local < 6 ? 6 : 12 + 3 * (local - 6);
}

void StgmSolver::Impl::build_pattern() {
  for (std::size_t m = 0; m < st->members.size(); ++m) {
    const StgmMember& member = st->members[m];
    if (!member.active) continue;
    active.push_back({static_cast<std::int32_t>(m),
                      static_cast<int>(m / stgm_unit::members().size()), local_offset(member.a),
                      local_offset(member.b)});
  }
  gradient.resize(n_vars);
  diag.resize(n_vars);
  step.resize(n_vars);
  node_world.resize(st->nodes.size());
  hub_matrix.resize(st->hubs.size());
}

void StgmSolver::Impl::update_world(const StgmState& s) {
  last_rotation = s.hub_rotation;
  for (std::size_t h = 0; h < st->hubs.size(); ++h)
    hub_matrix[h] = s.hub_rotation[h].toRotationMatrix();
  for (std::size_t n = 0; n < st->nodes.size(); ++n) {
    const StgmNode& node = st->nodes[n];
    if (node.interior >= 0) {
      node_world[n] = s.interior[static_cast<std::size_t>(node.interior)];
    } else {
      const auto h = static_cast<std::size_t>(node.hub);
      node_world[n] = s.hub_position[h] + hub_matrix[h] * (node.rest - st->hubs[h].rest_center);
    }
  }
}

double StgmSolver::Impl::stiffness(const StgmMember& m, double length) const {
  if (m.kind == MemberKind::kStrut) return opt.strut_stiffness;
  return length < m.rest_length ? opt.cable_stiffness * opt.slack_fraction : opt.cable_stiffness;
}

// Energy 1/2 sum k (l - L)^2 and the sum of squared relative length errors, at node_world.
std::pair<double, double> StgmSolver::Impl::energy() const {
  double e = 0.0, rel = 0.0;
  for (const MemberSlots& ms : active) {
    if (hanging.unit_hanging[static_cast<std::size_t>(ms.unit)]) continue;
    const StgmMember& m = st->members[static_cast<std::size_t>(ms.member)];
    const double l =
        (node_world[static_cast<std::size_t>(m.a)] - node_world[static_cast<std::size_t>(m.b)])
            .norm();
    const double r = l - m.rest_length;
    e += 0.5 * stiffness(m, l) * r * r;
    rel += r * r;
  }
  const double ls = st->segment_length > 0 ? st->segment_length : 1.0;
  for (std::size_t u = 0; u < condensation.hessian.size(); ++u) {
    if (hanging.unit_hanging[u]) continue;
    e += 0.5 * opt.turn_stiffness * ls * ls * unit_turn(u).squaredNorm();
  }
  return {e, rel};
}

// The largest component of `step`: positions in segment lengths, rotations in radians.
double StgmSolver::Impl::largest_step(double ls) const {
  double largest = 0.0;
  for (std::size_t b = 0; b < block_size.size(); ++b) {
    const int off = block_offset[b];
    largest = std::max(largest, step.segment<3>(off).cwiseAbs().maxCoeff() / ls);
    if (block_size[b] == 6)
      largest = std::max(largest, step.segment<3>(off + 3).cwiseAbs().maxCoeff());
  }
  return largest;
}

// Levenberg-Marquardt at fixed boundary conditions.
bool StgmSolver::Impl::relax(StgmState& s, StgmSolveReport& report) {
  const double ls = st->segment_length > 0 ? st->segment_length : 1.0;
  const double n_active = std::max<double>(1.0, static_cast<double>(active.size()));
  update_world(s);
  auto [e, rel] = energy();
  // The last relaxation's first accepted damping, a tenth of it: consecutive drag steps need
  // about the same (1e-4 to 1e-1 of the mean diagonal), and each factorisation below it is wasted.
  double lambda = std::max(1e-9, warm_damping / 10.0);
  bool first = true;
  bool converged = false;
  int it = 0;
  for (; it < opt.max_iterations; ++it) {
    if (std::sqrt(rel / n_active) / ls < opt.tolerance) {
      converged = true;
      break;
    }
    assemble(s);
    double mean_diag = 0.0;
    for (int v = 0; v < n_vars; ++v) mean_diag += diag[v];
    mean_diag = std::max(mean_diag / std::max(1, n_vars), 1e-300);
    bool accepted = false, stalled = false;
    double max_step = 0.0;
    while (!accepted) {
      // Only a positive definite system gives a descent step; otherwise damp more.
      const bool definite = condensation.solve(lambda * mean_diag, hub_step, interior_step);
      ++report.factorizations;
      double et = e, relt = rel;
      if (definite) {
        gather_step();
        apply_step(s, trial);
        update_world(trial);
        std::tie(et, relt) = energy();
      }
      if (definite) max_step = largest_step(ls);
      if (definite && lambda <= kNewtonDamping && max_step < opt.step_tolerance) {
        // A (nearly) undamped Newton step below the step tolerance: the equilibrium is reached
        // to that precision, whatever the energy says (at the minimum, E changes by round-off
        // only, so raising the damping until it "decreases" would cost several more solves).
        if (et <= e) s = trial;
        converged = true;
        break;
      }
      if (definite && lambda <= kNewtonDamping && max_step < kStallStep &&
          std::abs(et - e) <= kRoundOff * e) {
        // A (nearly) undamped Newton step under kStallStep whose energy change is round-off:
        // E no longer resolves the step (raising the damping until it "decreases" only repeats
        // the same step 3-4 times). The Newton step is kept.
        s = trial;
        converged = true;
        break;
      }
      if (definite && et <= e) {
        accepted = true;
        s = trial;
        const double decrease = e - et;
        e = et;
        rel = relt;
        // Back towards pure Newton fast (a warm drag step starts indefinite, needs 1e-4 to 1e-1
        // of the mean diagonal once, then none): dividing by only 10 would keep 3 more steps
        // damped.
        if (first) warm_damping = lambda;
        first = false;
        lambda = std::max(lambda / 1000.0, 1e-14);
        // A tiny relative decrease alone is not enough: along a soft direction (a unit's turn
        // spring, a slack cable) a step of 1e-5 l_s lowers a large energy by less than 1e-9.
        if (max_step < opt.step_tolerance ||
            (decrease <= opt.step_tolerance * std::max(e, 1e-300) && max_step < kStallStep))
          converged = true;
      } else {
        lambda *= 100.0;  // from 1e-9 to the ~1e-3 a warm step needs in 3 retries, not 6
        ++report.damping_raises;
        if (lambda > 1e12) {
          // Even a vanishing gradient step no longer lowers the energy. That is equilibrium
          // to machine precision only if the step still wanted is negligible; otherwise the
          // solve has stalled and says so.
          update_world(s);
          converged = jacobi_step(ls) < kStallStep;
          stalled = true;
          break;
        }
      }
    }
    if (converged || stalled) {
      ++it;
      break;
    }
  }
  report.iterations += it;
  return converged;
}

// Substep k of `substeps` from `start`: the fixed hubs at that fraction of the way (the rigid
// part, then the remainder: target relative to the rigidly moved start), the free unknowns of
// `state` moved by the rigid part from the previous fraction to this one.
void StgmSolver::Impl::predict(const detail::RigidMotion& rigid, const StgmState& start,
                               const Pose& pose, int k, int substeps, StgmState& state) const {
  const double f = static_cast<double>(k) / substeps;
  const Eigen::Quaterniond turn = rigid.turn(f);
  for (std::size_t h = 0; h < st->hubs.size(); ++h) {
    if (pose.targets[h]) {
      const JointTarget& t = *pose.targets[h];
      const Eigen::Vector3d rest_offset = t.position - rigid.apply(1.0, start.hub_position[h]);
      const Eigen::Quaterniond rest_turn =
          (t.rotation * (rigid.rotation * start.hub_rotation[h]).conjugate()).normalized();
      state.hub_position[h] = rigid.apply(f, start.hub_position[h]) + f * rest_offset;
      state.hub_rotation[h] =
          (Eigen::Quaterniond::Identity().slerp(f, rest_turn) * turn * start.hub_rotation[h])
              .normalized();
    } else {
      state.hub_position[h] =
          rigid.apply(f, rigid.undo((k - 1.0) / substeps, state.hub_position[h]));
      state.hub_rotation[h] =
          (turn * rigid.turn((k - 1.0) / substeps).conjugate() * state.hub_rotation[h])
              .normalized();
    }
  }
  for (Eigen::Vector3d& x : state.interior) {
    x = rigid.apply(f, rigid.undo((k - 1.0) / substeps, x));
  }
}

namespace {

bool same_state(const StgmState& a, const StgmState& b) {
  if (a.hub_position != b.hub_position || a.interior != b.interior) return false;
  for (std::size_t h = 0; h < a.hub_rotation.size(); ++h) {
    if (a.hub_rotation[h].coeffs() != b.hub_rotation[h].coeffs()) return false;
  }
  return true;
}

}  // namespace

// The fixed hubs' motion from `from` to their targets: per fixed hub the translation and
// l_s times the rotation vector.
void StgmSolver::Impl::fixed_motion(const StgmState& from, const Pose& pose, double ls,
                                    std::vector<double>& out) const {
  out.clear();
  for (std::size_t h = 0; h < st->hubs.size(); ++h) {
    if (!pose.targets[h]) continue;
    const JointTarget& t = *pose.targets[h];
    const Eigen::AngleAxisd turn(t.rotation.normalized() * from.hub_rotation[h].conjugate());
    const Eigen::Vector3d d = t.position - from.hub_position[h];
    const Eigen::Vector3d w = ls * turn.angle() * turn.axis();
    out.insert(out.end(), {d.x(), d.y(), d.z(), w.x(), w.y(), w.z()});
  }
}

// The secant predictor's fraction alpha of the last solve's motion of the free unknowns to
// repeat: the projection of the fixed hubs' motion now onto theirs last time, when the state is
// the last solve's result, the same hubs are fixed and the two motions are nearly parallel
// (within 25 degrees); 0 otherwise.
double StgmSolver::Impl::secant_fraction(const StgmState& start,
                                         const std::vector<char>& hub_fixed) const {
  if (last_fixed != hub_fixed || last_motion.size() != motion.size() || motion.empty() ||
      !same_state(start, last_out))
    return 0.0;
  double dot = 0.0, now = 0.0, before = 0.0;
  for (std::size_t i = 0; i < motion.size(); ++i) {
    dot += motion[i] * last_motion[i];
    now += motion[i] * motion[i];
    before += last_motion[i] * last_motion[i];
  }
  if (before <= 0.0 || now <= 0.0 || dot < 0.9 * std::sqrt(now * before)) return 0.0;
  return std::min(2.0, dot / before);
}

// The free unknowns of `s` moved by alpha times their motion in the last solve.
void StgmSolver::Impl::extrapolate(double alpha, StgmState& s) const {
  for (std::size_t h = 0; h < s.hub_position.size(); ++h) {
    if (last_fixed[h]) continue;
    s.hub_position[h] += alpha * (last_out.hub_position[h] - last_in.hub_position[h]);
    const Eigen::Quaterniond turn = last_out.hub_rotation[h] * last_in.hub_rotation[h].conjugate();
    s.hub_rotation[h] =
        (Eigen::Quaterniond::Identity().slerp(alpha, turn) * s.hub_rotation[h]).normalized();
  }
  for (std::size_t i = 0; i < s.interior.size(); ++i)
    s.interior[i] += alpha * (last_out.interior[i] - last_in.interior[i]);
}

// Moves the fixed hubs from their current to their target transforms: the best-fit rigid
// part of that motion is applied to the whole structure (exact: rigid motions cost no
// energy), the non-rigid remainder in substeps of bounded rotation and translation, each
// relaxed by Levenberg-Marquardt from the previous one.
StgmSolveReport StgmSolver::Impl::solve(StgmState& state, const Pose& pose) {
  const auto t0 = std::chrono::steady_clock::now();
  StgmSolveReport report;
  const double ls = st->segment_length > 0 ? st->segment_length : 1.0;
  std::vector<char> hub_fixed(st->hubs.size(), 0);
  for (std::size_t h = 0; h < st->hubs.size(); ++h) hub_fixed[h] = pose.targets[h] ? 1 : 0;
  hanging = find_hanging_branches(*st, hub_fixed);
  block_fixed.assign(block_size.size(), 0);
  for (std::size_t h = 0; h < st->hubs.size(); ++h) {
    if ((hub_fixed[h] || hanging.hub_hanging[h]) && hub_block[h] >= 0)
      block_fixed[static_cast<std::size_t>(hub_block[h])] = 1;
  }
  for (std::size_t h = 0; h < st->hubs.size(); ++h)
    condensation.hub_held[h] = hub_fixed[h] || hanging.hub_hanging[h] || hub_block[h] < 0;
  condensation.unit_skipped = hanging.unit_hanging;
  for (std::size_t n = 0; n < st->nodes.size(); ++n) {
    const StgmNode& node = st->nodes[n];
    if (node.interior >= 0 && hanging.unit_hanging[n / static_cast<std::size_t>(stgm_unit::kNodes)])
      block_fixed[static_cast<std::size_t>(node_block[n])] = 1;
  }

  // The rigid part is used only when it explains the motion of the fixed hubs (what is left
  // fits in one substep): when the hubs move against each other (a twist, a stretch), a
  // best-fit rigid motion would throw the free joints onto another branch of equilibria.
  detail::RigidMotion rigid = detail::fit_rigid_motion(*st, state, pose, ls);
  if (detail::count_substeps(*st, state, pose, rigid, ls, opt) > 1) rigid = detail::RigidMotion{};
  const StgmState start = state;
  const int substeps = detail::count_substeps(*st, start, pose, rigid, ls, opt);
  // The secant predictor: a drag moves little and smoothly between solves, so the free
  // unknowns are started where repeating alpha times their last motion puts them, when that
  // start has a lower energy than the rigid one (a 6-segment bar's sine drag: 5.9 -> 3.2
  // iterations per step, newton_histogram).
  fixed_motion(start, pose, ls, motion);
  const double alpha = substeps == 1 ? secant_fraction(start, hub_fixed) : 0.0;
  for (int k = 1; k <= substeps; ++k) {
    predict(rigid, start, pose, k, substeps, state);
    if (alpha > 0.0) {
      update_world(state);
      const double rigid_energy = energy().first;
      trial = start;
      predict(detail::RigidMotion{}, start, pose, 1, 1, trial);
      extrapolate(alpha, trial);
      update_world(trial);
      if (energy().first < rigid_energy) std::swap(state, trial);
    }
    const bool converged = relax(state, report);
    report.converged = report.converged && converged;
  }
  report.substeps = substeps;
  place_hanging_branches(*st, hanging, state);
  last_in = start;
  last_out = state;
  last_fixed = hub_fixed;
  std::swap(last_motion, motion);
  update_world(state);
  const double rel = energy().second;
  report.residual = std::sqrt(rel / std::max<double>(1.0, static_cast<double>(active.size()))) / ls;
  report.solve_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return report;
}

StgmSolver::StgmSolver(std::shared_ptr<const StgmStructure> structure, StgmSolverOptions options)
    : impl_(std::make_unique<Impl>(std::move(structure), options)) {}
StgmSolver::~StgmSolver() = default;
StgmSolver::StgmSolver(StgmSolver&&) noexcept = default;
StgmSolver& StgmSolver::operator=(StgmSolver&&) noexcept = default;

StgmSolveReport StgmSolver::solve(StgmState& state, const Pose& pose) {
  return impl_->solve(state, pose);
}

}  // namespace tp
