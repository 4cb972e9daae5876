// One STGM member's terms in the Newton system of E = 1/2 sum k (l - L)^2 (STGM.md section 3;
// used by stgm_solver.cpp to fill each unit's 30 x 30 system, stgm_condensation.h).
//
// A member joins nodes a and b of one unit; each node is either an interior node (its block is
// its position: W = 3, Jacobian I) or a hub end (W = 6: the hub's position and rotation,
// Jacobian [I, -[q]x] for x = c + R o, the rotation perturbed on the left, q = R o). The terms
// are the full second order ones: k g g^T, the geometric stiffness (tension / l)(I - n n^T), and
// at hub ends the exponential map's curvature contracted with the force f,
// d2(f . x)/dtheta2 = sym(f q^T) - (f . q) I.
#pragma once

#include <Eigen/Core>

#include "stgm/stgm_condensation.h"

namespace tp::detail {

template <int W>
using MemberJacobian = Eigen::Matrix<double, 3, W>;

inline MemberJacobian<6> hub_end_jacobian(const Eigen::Vector3d& q) {
  MemberJacobian<6> J;
  J.leftCols<3>().setIdentity();
  J.rightCols<3>() << 0, q.z(), -q.y(), -q.z(), 0, q.x(), q.y(), -q.x(), 0;
  return J;
}

// Where the member's two nodes sit in the unit system (offsets la, lb) and which are held.
struct MemberPlaces {
  int la, lb;
  bool fixed_a, fixed_b;
};

// The member's state: unit direction n from b to a, stiffness k, tension k (l - L), length l.
struct MemberForce {
  Eigen::Vector3d n;
  double k, tension, l;
};

// J^T M for a node's Jacobian J: M itself at an interior node (W = 3, J = I).
template <int W, int C>
Eigen::Matrix<double, W, C> jacobian_transpose_times(const MemberJacobian<W>& J,
                                                     const Eigen::Matrix<double, 3, C>& M) {
  if constexpr (W == 3) {
    return M;
  } else {
    return J.transpose().lazyProduct(M);
  }
}

// M J for a node's Jacobian J: M itself at an interior node (W = 3, J = I).
template <int W>
Eigen::Matrix<double, 3, W> times_jacobian(const Eigen::Matrix3d& M, const MemberJacobian<W>& J) {
  if constexpr (W == 3) {
    return M;
  } else {
    return M.lazyProduct(J);
  }
}

template <int WA, int WB>
void add_member_terms(StgmCondensation::UnitMatrix& K, StgmCondensation::UnitVector& g,
                      const MemberPlaces& at, const MemberJacobian<WA>& Ja,
                      const MemberJacobian<WB>& Jb, const Eigen::Vector3d& qa,
                      const Eigen::Vector3d& qb, const MemberForce& force) {
  const Eigen::Vector3d& n = force.n;
  const Eigen::Matrix<double, WA, 1> ga = jacobian_transpose_times<WA, 1>(Ja, n);
  const Eigen::Matrix<double, WB, 1> gb = -jacobian_transpose_times<WB, 1>(Jb, n);
  const Eigen::Matrix3d G =
      force.tension / force.l * (Eigen::Matrix3d::Identity() - n * n.transpose());
  // G Ja and G Jb, shared by the three blocks below.
  const Eigen::Matrix<double, 3, WA> GJa = times_jacobian<WA>(G, Ja);
  const Eigen::Matrix<double, 3, WB> GJb = times_jacobian<WB>(G, Jb);
  auto rotation_term = [](auto& block, const Eigen::Vector3d& f, const Eigen::Vector3d& q) {
    block.template bottomRightCorner<3, 3>() +=
        0.5 * (f * q.transpose() + q * f.transpose()) - f.dot(q) * Eigen::Matrix3d::Identity();
  };
  if (!at.fixed_a) {
    Eigen::Matrix<double, WA, WA> haa =
        force.k * ga.lazyProduct(ga.transpose()) + jacobian_transpose_times<WA, WA>(Ja, GJa);
    if constexpr (WA == 6) rotation_term(haa, force.tension * n, qa);
    K.template block<WA, WA>(at.la, at.la) += haa;
    g.template segment<WA>(at.la) += force.tension * ga;
  }
  if (!at.fixed_b) {
    Eigen::Matrix<double, WB, WB> hbb =
        force.k * gb.lazyProduct(gb.transpose()) + jacobian_transpose_times<WB, WB>(Jb, GJb);
    if constexpr (WB == 6) rotation_term(hbb, -force.tension * n, qb);
    K.template block<WB, WB>(at.lb, at.lb) += hbb;
    g.template segment<WB>(at.lb) += force.tension * gb;
  }
  if (!at.fixed_a && !at.fixed_b) {
    const Eigen::Matrix<double, WA, WB> hab =
        force.k * ga.lazyProduct(gb.transpose()) - jacobian_transpose_times<WA, WB>(Ja, GJb);
    K.template block<WA, WB>(at.la, at.lb) += hab;
    K.template block<WB, WA>(at.lb, at.la) += hab.transpose();
  }
}

}  // namespace tp::detail
