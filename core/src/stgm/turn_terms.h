// A unit's turn spring in the Newton system: E = k/2 |w|^2, w = log(R_b R_a^T), the rotation of
// the unit's second hub against its first (stgm_solver.h says why units have it; used by
// stgm_solver.cpp to fill each unit's 30 x 30 system, stgm_condensation.h).
//
// Rotations are perturbed on the left (R <- exp(d) R), as at hub ends (member_terms.h). The
// angle t = |w| depends only on tr(R_b R_a^T); expanding that to second order gives the
// gradient k w at hub b and -k w at hub a (R w = w), the diagonal Hessian blocks k H with
//     H = n n^T + (t/2) cot(t/2) (I - n n^T) = I + c [w]x^2,   c = 1/t^2 - cot(t/2) / (2t)
// (c -> 1/12 as t -> 0), and the off-diagonal block (b, a) -k J_r^-1(w) = -k (H + [w]x / 2)
// (the [w]x / 2 from the Baker-Campbell-Hausdorff term of the two perturbations), (a, b) its
// transpose. Exact, so Newton keeps its quadratic convergence.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

#include "stgm/stgm_condensation.h"

namespace tp::detail {

// w = log(R_b R_a^T), |w| <= pi.
inline Eigen::Vector3d relative_turn(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  Eigen::Quaterniond q = b * a.conjugate();
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  const double s = q.vec().norm();
  if (s < 1e-300) return Eigen::Vector3d::Zero();
  return 2.0 * std::atan2(s, q.w()) * q.vec() / s;
}

// Adds the terms at the rotation blocks of hub a (local 3..5) and hub b (9..11); a held hub
// gets none.
inline void add_turn_terms(StgmCondensation::UnitMatrix& K, StgmCondensation::UnitVector& g,
                           const Eigen::Vector3d& w, double k, bool held_a, bool held_b) {
  if (k <= 0) return;
  const double t = w.norm();
  const double c =
      t < 1e-4 ? 1.0 / 12.0 : 1.0 / (t * t) - std::cos(t / 2) / (2.0 * t * std::sin(t / 2));
  Eigen::Matrix3d wx;
  wx << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
  const Eigen::Matrix3d S = k * (Eigen::Matrix3d::Identity() + c * wx * wx);
  if (!held_a) {
    K.block<3, 3>(3, 3) += S;
    g.segment<3>(3) -= k * w;
  }
  if (!held_b) {
    K.block<3, 3>(9, 9) += S;
    g.segment<3>(9) += k * w;
  }
  if (!held_a && !held_b) {
    K.block<3, 3>(9, 3) -= S + 0.5 * k * wx;
    K.block<3, 3>(3, 9) -= S - 0.5 * k * wx;
  }
}

}  // namespace tp::detail
