// Static condensation of the STGM Newton system (see stgm_condensation.h).
#include "stgm/stgm_condensation.h"

#include <Eigen/OrderingMethods>
#include <algorithm>
#include <cmath>

namespace tp {
namespace {

using Interior = Eigen::Matrix<double, 18, 18>;

// In-place Cholesky K_ii = L L^T of a unit's interior block (lower triangle of `a` becomes L; the
// upper triangle is left as it was), and the reciprocals of L's diagonal in `inverse`. False at
// the first pivot that is not positive (the matrix is not positive definite). Written out for
// the fixed size: Eigen's LLT runs its general-size kernels here, which cost several times the
// 1,140 multiply-adds it needs; divisions are multiplications by the reciprocals (a division's
// latency would sit on the substitutions' dependency chains).
bool cholesky_in_place(Interior& a, Eigen::Matrix<double, 18, 1>& inverse) {
  for (int j = 0; j < 18; ++j) {
    for (int k = 0; k < j; ++k) {
      const double ljk = a(j, k);
      for (int i = j; i < 18; ++i) a(i, j) -= a(i, k) * ljk;
    }
    const double pivot = a(j, j);
    if (!(pivot > 0.0)) return false;
    const double d = std::sqrt(pivot);
    a(j, j) = d;
    inverse[j] = 1.0 / d;
    for (int i = j + 1; i < 18; ++i) a(i, j) *= inverse[j];
  }
  return true;
}

// z = L^-1 z (forward substitution), all columns at each step (independent chains).
template <int C>
void forward_substitute(const Interior& l, const Eigen::Matrix<double, 18, 1>& inverse,
                        Eigen::Matrix<double, 18, C>& z) {
  for (int k = 0; k < 18; ++k) {
    for (int c = 0; c < C; ++c) {
      const double zk = z(k, c) * inverse[k];
      z(k, c) = zk;
      for (int i = k + 1; i < 18; ++i) z(i, c) -= l(i, k) * zk;
    }
  }
}

// x = L^-T x (back substitution).
void back_substitute(const Interior& l, const Eigen::Matrix<double, 18, 1>& inverse,
                     StgmCondensation::InteriorStep& x) {
  for (int k = 17; k >= 0; --k) {
    double v = x[k];
    for (int i = k + 1; i < 18; ++i) v -= l(i, k) * x[i];
    x[k] = v * inverse[k];
  }
}

}  // namespace

StgmCondensation::StgmCondensation(const StgmStructure& structure) : st_(structure) {
  const auto units = static_cast<std::size_t>(structure.num_units);
  hessian.resize(units);
  gradient.resize(units);
  unit_skipped.assign(units, 0);
  hub_held.assign(structure.hubs.size(), 0);
  eliminated_.resize(units);
  factor_.resize(units);
  inverse_diagonal_.resize(units);
  const auto hubs = static_cast<int>(structure.hubs.size());
  const int n = 6 * hubs;
  // Fill-reducing order of the hubs (AMD on the skeleton's graph), fixed once: each hub's 6
  // unknowns stay together, and the factorisation needs no permutation per solve.
  {
    std::vector<Eigen::Triplet<double>> graph;
    for (int h = 0; h < hubs; ++h) graph.emplace_back(h, h, 1.0);
    for (const auto& [a, b] : structure.unit_hubs) {
      graph.emplace_back(a, b, 1.0);
      graph.emplace_back(b, a, 1.0);
    }
    Eigen::SparseMatrix<double> pattern(hubs, hubs);
    pattern.setFromTriplets(graph.begin(), graph.end());
    Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int> inverse;
    Eigen::AMDOrdering<int>()(pattern, inverse);
    const Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int> order = inverse.inverse();
    position_.assign(order.indices().data(), order.indices().data() + hubs);
  }
  std::vector<Eigen::Triplet<double>> triplets;
  auto block = [&](int a, int b) {
    for (int r = 0; r < 6; ++r)
      for (int c = 0; c < 6; ++c) triplets.emplace_back(at(a) + r, at(b) + c, 0.0);
  };
  for (int h = 0; h < hubs; ++h) block(h, h);
  for (const auto& [a, b] : structure.unit_hubs) {
    block(a, b);
    block(b, a);
  }
  hubs_.resize(n, n);
  hubs_.setFromTriplets(triplets.begin(), triplets.end());
  hubs_.makeCompressed();
  for (const auto& [a, b] : structure.unit_hubs) {
    const int ends[2] = {a, b};
    std::array<int, 24> first{};
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 2; ++j)
        for (int c = 0; c < 6; ++c)
          first[static_cast<std::size_t>(12 * i + 6 * j + c)] = slot(at(ends[i]), at(ends[j]) + c);
    slots_.push_back(first);
  }
  for (int h = 0; h < hubs; ++h) {
    std::array<int, 6> diagonal{};
    for (int v = 0; v < 6; ++v) diagonal[static_cast<std::size_t>(v)] = slot(at(h) + v, at(h) + v);
    diagonal_slots_.push_back(diagonal);
  }
  ldlt_.analyzePattern(hubs_);
  solution_.resize(n);
  rhs_.resize(n);
}

// First row of hub h's unknowns in the hub system.
int StgmCondensation::at(int h) const { return 6 * position_[static_cast<std::size_t>(h)]; }

// Value index of (row, col); a 6 x 6 block's column c starts at slot(row0, col0 + c).
int StgmCondensation::slot(int row, int col) const {
  const int* begin = hubs_.innerIndexPtr() + hubs_.outerIndexPtr()[col];
  const int* end = hubs_.innerIndexPtr() + hubs_.outerIndexPtr()[col + 1];
  return static_cast<int>(std::lower_bound(begin, end, row) - hubs_.innerIndexPtr());
}

bool StgmCondensation::solve(double damping, Eigen::VectorXd& hub_step,
                             std::vector<InteriorStep>& interior_step) {
  std::fill(hubs_.valuePtr(), hubs_.valuePtr() + hubs_.nonZeros(), 0.0);
  rhs_.setZero();
  double* values = hubs_.valuePtr();
  for (std::size_t u = 0; u < hessian.size(); ++u) {
    if (unit_skipped[u]) continue;
    const UnitMatrix& K = hessian[u];
    Interior& l = factor_[u];
    l = K.bottomRightCorner<18, 18>();
    l.diagonal().array() += damping;
    if (!cholesky_in_place(l, inverse_diagonal_[u])) return false;
    // With K_ii = L L^T and [Y, y] = L^-1 [K_ih, g_i]: S_u = K_hh - Y^T Y, r_u = g_h - Y^T y.
    Eigen::Matrix<double, 18, 13>& z = eliminated_[u];
    z.leftCols<12>() = K.bottomLeftCorner<18, 12>();
    z.col(12) = gradient[u].tail<18>();
    forward_substitute(l, inverse_diagonal_[u], z);
    const Eigen::Matrix<double, 12, 12> s =
        K.topLeftCorner<12, 12>() - z.leftCols<12>().transpose().lazyProduct(z.leftCols<12>());
    const Eigen::Matrix<double, 12, 1> r =
        gradient[u].head<12>() - z.leftCols<12>().transpose().lazyProduct(z.col(12));
    const auto [a, b] = st_.unit_hubs[u];
    const int ends[2] = {a, b};
    for (int i = 0; i < 2; ++i) {
      rhs_.segment<6>(at(ends[i])) -= r.segment<6>(6 * i);
      for (int j = 0; j < 2; ++j) {
        // Block (hub i, hub j): its column c holds 6 consecutive values (column-major).
        for (int c = 0; c < 6; ++c) {
          const int first = slots_[u][static_cast<std::size_t>(12 * i + 6 * j + c)];
          for (int row = 0; row < 6; ++row) values[first + row] += s(6 * i + row, 6 * j + c);
        }
      }
    }
  }
  for (std::size_t h = 0; h < hub_held.size(); ++h) {
    for (int v = 0; v < 6; ++v) {
      const int d = diagonal_slots_[h][static_cast<std::size_t>(v)];
      if (hub_held[h]) {
        values[d] = 1.0;
        rhs_[at(static_cast<int>(h)) + v] = 0.0;
      } else {
        values[d] += damping;
      }
    }
  }
  ldlt_.factorize(hubs_);
  if (ldlt_.info() != Eigen::Success || ldlt_.vectorD().minCoeff() <= 0) return false;
  solution_ = ldlt_.solve(rhs_);
  hub_step.resize(solution_.size());
  for (std::size_t h = 0; h < hub_held.size(); ++h) {
    hub_step.segment<6>(6 * static_cast<Eigen::Index>(h)) =
        solution_.segment<6>(at(static_cast<int>(h)));
  }
  interior_step.resize(hessian.size());
  for (std::size_t u = 0; u < hessian.size(); ++u) {
    if (unit_skipped[u]) {
      interior_step[u].setZero();
      continue;
    }
    const auto [a, b] = st_.unit_hubs[u];
    Eigen::Matrix<double, 12, 1> dh;
    dh << hub_step.segment<6>(6 * a), hub_step.segment<6>(6 * b);
    // x_i = -K_ii^-1 (g_i + K_ih dh) = -L^-T (y + Y dh).
    interior_step[u] = -eliminated_[u].col(12) - eliminated_[u].leftCols<12>().lazyProduct(dh);
    back_substitute(factor_[u], inverse_diagonal_[u], interior_step[u]);
  }
  return true;
}

}  // namespace tp
