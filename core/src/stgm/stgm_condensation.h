// StgmCondensation: the STGM's Newton system solved unit by unit, with every unit's interior
// nodes eliminated (static condensation; used by stgm_solver.cpp).
//
// Each member joins two nodes of one unit, so the Hessian is a sum of one dense 30 x 30 block
// per unit over [hub a (6: position, rotation), hub b (6), the 6 interior nodes (18)]. The
// interior nodes touch nothing outside their unit: eliminating them leaves the Schur complement
//     S_u = K_hh - K_hi K_ii^-1 K_ih   (12 x 12, on the unit's two hubs)
// and the hub system sum_u S_u (6 unknowns per joint, as sparse as the skeleton). The damped
// Hessian is positive definite exactly when every K_ii is and the hub system is, so the
// Levenberg test is the same as on the full system. The work per iteration is one 18 x 18
// Cholesky K_ii = L L^T per unit (then S_u = K_hh - Y^T Y with Y = L^-1 K_ih, one triangular
// solve) plus a sparse LDL^T of the hub system (symbolic analysis done once): linear in the
// number of joints, where the full system's sparse factorisation of 18 unknowns more per
// segment cost most of the time.
#pragma once

#include <Eigen/Core>
#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <array>
#include <vector>

#include "tensepose/core/stgm_structure.h"

namespace tp {

class StgmCondensation {
 public:
  using UnitMatrix = Eigen::Matrix<double, 30, 30>;
  using UnitVector = Eigen::Matrix<double, 30, 1>;
  using InteriorStep = Eigen::Matrix<double, 18, 1>;

  explicit StgmCondensation(const StgmStructure& structure);

  // Filled by the caller before solve(): per unit its Hessian block and gradient (local order
  // above; rows of a fixed hub left zero), whether the unit is left out (hangs free), and per
  // hub whether it is held (fixed, hanging or without units: its step is zero).
  std::vector<UnitMatrix> hessian;
  std::vector<UnitVector> gradient;
  std::vector<char> unit_skipped;
  std::vector<char> hub_held;

  // Solves (H + damping I) x = -g over the free unknowns. False when that matrix is not
  // positive definite. hub_step: 6 per hub; interior_step: per unit.
  bool solve(double damping, Eigen::VectorXd& hub_step, std::vector<InteriorStep>& interior_step);

 private:
  const StgmStructure& st_;
  // The hub system, its hubs in a fill-reducing order: hub h's unknowns at rows at(h)..+5.
  std::vector<int> position_;
  Eigen::SparseMatrix<double> hubs_;
  // Per unit: value index where column c of hub block (i, j) starts, at 12 i + 6 j + c.
  std::vector<std::array<int, 24>> slots_;
  std::vector<std::array<int, 6>> diagonal_slots_;  // per hub, its 6 diagonal values
  // Upper triangle read in place: no copy or permutation of the matrix per factorisation.
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Upper, Eigen::NaturalOrdering<int>>
      ldlt_;
  Eigen::VectorXd solution_;                                    // in the hub system's order
  std::vector<Eigen::Matrix<double, 18, 18>> factor_;           // L of K_ii = L L^T per unit
  std::vector<Eigen::Matrix<double, 18, 1>> inverse_diagonal_;  // 1 / L_kk per unit
  std::vector<Eigen::Matrix<double, 18, 13>> eliminated_;       // L^-1 [K_ih, g_i] per unit
  Eigen::VectorXd rhs_;

  int at(int h) const;
  int slot(int row, int col) const;
};

}  // namespace tp
