// The Newton system of the STGM energy (stgm_solver.h, solver_impl.h): each active member's
// gradient and Hessian terms (member_terms.h) and each unit's turn spring (turn_terms.h),
// assembled unit by unit for the condensed solve (stgm_condensation.h), and the step applied to
// the hub transforms (exponential map) and interior nodes.
#include "stgm/solver_impl.h"
#include "stgm/turn_terms.h"
#include "tensepose/core/stgm_unit.h"

#include <cmath>

namespace tp {
namespace {

using detail::add_member_terms;
using detail::hub_end_jacobian;
using detail::MemberForce;
using detail::MemberJacobian;
using detail::MemberPlaces;

}  // namespace

// w = log(R_b R_a^T) of unit u's hubs, at the state update_world() last saw.
Eigen::Vector3d StgmSolver::Impl::unit_turn(std::size_t u) const {
  const auto [a, b] = st->unit_hubs[u];
  return detail::relative_turn(last_rotation[static_cast<std::size_t>(a)],
                               last_rotation[static_cast<std::size_t>(b)]);
}

// A hub end's world position x = c + R o and its Jacobian (member_terms.h), q = R o.
MemberJacobian<6> StgmSolver::Impl::hub_jacobian(std::int32_t node, const StgmState& s,
                                                 Eigen::Vector3d& q) const {
  const StgmNode& nd = st->nodes[static_cast<std::size_t>(node)];
  q = node_world[static_cast<std::size_t>(node)] - s.hub_position[static_cast<std::size_t>(nd.hub)];
  return hub_end_jacobian(q);
}

// Newton system of E = 1/2 sum k (l - L)^2, unit by unit (stgm_condensation.h), with the
// full second-order terms (geometric stiffness k (l - L) d2l, and the exponential map's
// curvature at hub ends). It may be indefinite away from equilibrium (compressed struts);
// the Levenberg damping in relax() is raised until it is positive definite. Also fills the
// global gradient and diagonal (per variable) that the stopping tests use.
void StgmSolver::Impl::assemble(const StgmState& s) {
  for (std::size_t u = 0; u < condensation.hessian.size(); ++u) {
    condensation.hessian[u].setZero();
    condensation.gradient[u].setZero();
  }
  Eigen::Vector3d qa = Eigen::Vector3d::Zero(), qb = Eigen::Vector3d::Zero();
  const MemberJacobian<3> I = Eigen::Matrix3d::Identity();
  for (const MemberSlots& ms : active) {
    const auto u = static_cast<std::size_t>(ms.unit);
    if (hanging.unit_hanging[u]) continue;
    const StgmMember& m = st->members[static_cast<std::size_t>(ms.member)];
    const Eigen::Vector3d d =
        node_world[static_cast<std::size_t>(m.a)] - node_world[static_cast<std::size_t>(m.b)];
    const double l = d.norm();
    if (l < 1e-300) continue;
    const Eigen::Vector3d n = d / l;
    const double k = stiffness(m, l), tension = k * (l - m.rest_length);
    const auto ba = static_cast<std::size_t>(node_block[static_cast<std::size_t>(m.a)]);
    const auto bb = static_cast<std::size_t>(node_block[static_cast<std::size_t>(m.b)]);
    const bool fa = block_fixed[ba] != 0, fb = block_fixed[bb] != 0;
    const bool ha = ms.la < 12, hb = ms.lb < 12;  // hub ends
    auto& K = condensation.hessian[u];
    auto& g = condensation.gradient[u];
    const MemberPlaces at{ms.la, ms.lb, fa, fb};
    const MemberForce force{n, k, tension, l};
    if (ha && !hb) {
      add_member_terms<6, 3>(K, g, at, hub_jacobian(m.a, s, qa), I, qa, qb, force);
    } else if (!ha && hb) {
      add_member_terms<3, 6>(K, g, at, I, hub_jacobian(m.b, s, qb), qa, qb, force);
    } else if (!ha && !hb) {
      add_member_terms<3, 3>(K, g, at, I, I, qa, qb, force);
    } else {
      add_member_terms<6, 6>(K, g, at, hub_jacobian(m.a, s, qa), hub_jacobian(m.b, s, qb), qa, qb,
                             force);
    }
  }
  const double ls = st->segment_length > 0 ? st->segment_length : 1.0;
  for (std::size_t u = 0; u < condensation.hessian.size(); ++u) {
    if (!hanging.unit_hanging[u]) add_turn_terms(u, opt.turn_stiffness * ls * ls);
  }
  scatter_gradient_and_diagonal();
}

void StgmSolver::Impl::add_turn_terms(std::size_t u, double k) {
  const auto [a, b] = st->unit_hubs[u];
  auto held = [&](std::int32_t h) {
    return block_fixed[static_cast<std::size_t>(hub_block[static_cast<std::size_t>(h)])] != 0;
  };
  detail::add_turn_terms(condensation.hessian[u], condensation.gradient[u], unit_turn(u), k,
                         held(a), held(b));
}

// Global gradient and Hessian diagonal from the unit systems.
void StgmSolver::Impl::scatter_gradient_and_diagonal() {
  gradient.setZero();
  diag.setZero();
  for (std::size_t u = 0; u < condensation.hessian.size(); ++u) {
    if (hanging.unit_hanging[u]) continue;
    const auto& K = condensation.hessian[u];
    const auto& g = condensation.gradient[u];
    auto add = [&](int block, int local, int width) {
      const int off = block_offset[static_cast<std::size_t>(block)];
      for (int v = 0; v < width; ++v) {
        gradient[off + v] += g[local + v];
        diag[off + v] += K(local + v, local + v);
      }
    };
    add(hub_block[static_cast<std::size_t>(st->unit_hubs[u][0])], 0, 6);
    add(hub_block[static_cast<std::size_t>(st->unit_hubs[u][1])], 6, 6);
    for (int k = 0; k < 6; ++k) {
      const StgmNode& node = st->nodes[u * stgm_unit::kNodes + 6 + static_cast<std::size_t>(k)];
      add(interior_block[static_cast<std::size_t>(node.interior)], 12 + 3 * k, 3);
    }
  }
}

// The condensed solution in the global block layout of `step`.
void StgmSolver::Impl::gather_step() {
  step.setZero();
  for (std::size_t h = 0; h < hub_block.size(); ++h) {
    if (hub_block[h] >= 0)
      step.segment<6>(block_offset[static_cast<std::size_t>(hub_block[h])]) =
          hub_step.segment<6>(6 * static_cast<Eigen::Index>(h));
  }
  for (std::size_t u = 0; u < interior_step.size(); ++u) {
    for (int k = 0; k < 6; ++k) {
      const StgmNode& node = st->nodes[u * stgm_unit::kNodes + 6 + static_cast<std::size_t>(k)];
      const auto b =
          static_cast<std::size_t>(interior_block[static_cast<std::size_t>(node.interior)]);
      step.segment<3>(block_offset[b]) = interior_step[u].segment<3>(3 * k);
    }
  }
}

void StgmSolver::Impl::apply_step(const StgmState& from, StgmState& to) const {
  to = from;
  for (std::size_t h = 0; h < hub_block.size(); ++h) {
    const int b = hub_block[h];
    if (b < 0 || block_fixed[static_cast<std::size_t>(b)]) continue;
    const int off = block_offset[static_cast<std::size_t>(b)];
    to.hub_position[h] += step.segment<3>(off);
    const Eigen::Vector3d w = step.segment<3>(off + 3);
    const double angle = w.norm();
    if (angle > 0) {
      to.hub_rotation[h] =
          (Eigen::Quaterniond(Eigen::AngleAxisd(angle, w / angle)) * from.hub_rotation[h])
              .normalized();
    }
  }
  for (std::size_t i = 0; i < interior_block.size(); ++i) {
    const auto b = static_cast<std::size_t>(interior_block[i]);
    to.interior[i] += step.segment<3>(block_offset[b]);
  }
}

// The Newton step estimated per variable as gradient / undamped diagonal (`diag`), largest
// over the free blocks: positions in segment lengths, rotations in radians.
double StgmSolver::Impl::jacobi_step(double ls) const {
  double largest = 0.0;
  for (std::size_t b = 0; b < block_size.size(); ++b) {
    if (block_fixed[b]) continue;
    for (int i = 0; i < block_size[b]; ++i) {
      const int v = block_offset[b] + i;
      const double step_v = std::abs(gradient[v]) / std::max(diag[v], 1e-300);
      largest = std::max(largest, i < 3 ? step_v / ls : step_v);
    }
  }
  return largest;
}

}  // namespace tp
