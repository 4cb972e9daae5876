// The condensed solve (core/src/stgm/stgm_condensation.h) is the solve of the full Newton system:
// on a branching skeleton with random positive definite unit blocks, its hub and interior steps
// equal a dense LDL^T of the assembled system over the free unknowns; and it refuses a system
// that is not positive definite.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <random>

#include "../../core/src/stgm/stgm_condensation.h"
#include "tensepose/core/stgm_structure.h"

namespace tp {
namespace {

// Four joints: a chain 0-1-2 and a branch 1-3 (units sharing hub 1, so the hub system couples).
Skeleton branching() {
  Skeleton s;
  s.joints = {{"a", {0, 0, 0}}, {"b", {1, 0, 0}}, {"c", {2, 0.2, 0}}, {"d", {1, 1, 0.1}}};
  s.segments = {{0, 1}, {1, 2}, {1, 3}};
  return s;
}

// Per unit, a random symmetric positive definite 30 x 30 block (A^T A + I) and gradient, with
// the rows and columns of held hubs zero as the solver leaves them.
void fill_random_units(StgmCondensation& c, const StgmStructure& st, std::mt19937& rng) {
  std::normal_distribution<double> normal;
  for (std::size_t u = 0; u < c.hessian.size(); ++u) {
    StgmCondensation::UnitMatrix a;
    for (int i = 0; i < a.size(); ++i) a.data()[i] = normal(rng);
    c.hessian[u] = a.transpose() * a + StgmCondensation::UnitMatrix::Identity();
    for (int i = 0; i < c.gradient[u].size(); ++i) c.gradient[u][i] = normal(rng);
    for (int end = 0; end < 2; ++end) {
      if (!c.hub_held[static_cast<std::size_t>(st.unit_hubs[u][end])]) continue;
      c.hessian[u].middleRows<6>(6 * end).setZero();
      c.hessian[u].middleCols<6>(6 * end).setZero();
      c.gradient[u].segment<6>(6 * end).setZero();
    }
  }
}

TEST(StgmCondensation, StepsEqualADenseSolveOfTheFullSystem) {
  Result<StgmStructure> st = build_stgm(branching(), 1.0);
  ASSERT_TRUE(st.is_ok()) << st.error().to_string();
  StgmCondensation c(*st);
  c.hub_held[0] = 1;  // a fixed end, as in a drag
  std::mt19937 rng(7);
  fill_random_units(c, *st, rng);
  const double damping = 0.3;
  Eigen::VectorXd hub_step;
  std::vector<StgmCondensation::InteriorStep> interior_step;
  ASSERT_TRUE(c.solve(damping, hub_step, interior_step));

  // Full system: 6 per hub, then 18 per unit; held hubs pinned to a zero step.
  const auto hubs = static_cast<int>(st->hubs.size()), units = st->num_units;
  const int n = 6 * hubs + 18 * units;
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
  Eigen::VectorXd g = Eigen::VectorXd::Zero(n);
  for (int u = 0; u < units; ++u) {
    const auto& [a, b] = st->unit_hubs[static_cast<std::size_t>(u)];
    const int at[3] = {6 * a, 6 * b, 6 * hubs + 18 * u};
    const int width[3] = {6, 6, 18}, local[3] = {0, 6, 12};
    for (int i = 0; i < 3; ++i) {
      g.segment(at[i], width[i]) +=
          c.gradient[static_cast<std::size_t>(u)].segment(local[i], width[i]);
      for (int j = 0; j < 3; ++j) {
        H.block(at[i], at[j], width[i], width[j]) +=
            c.hessian[static_cast<std::size_t>(u)].block(local[i], local[j], width[i], width[j]);
      }
    }
  }
  H.diagonal().array() += damping;
  for (int h = 0; h < hubs; ++h) {
    if (!c.hub_held[static_cast<std::size_t>(h)]) continue;
    H.middleRows(6 * h, 6).setZero();
    H.middleCols(6 * h, 6).setZero();
    H.block(6 * h, 6 * h, 6, 6).setIdentity();
    g.segment(6 * h, 6).setZero();
  }
  const Eigen::VectorXd x = H.ldlt().solve(-g);

  // Tolerance: both are backward stable solves of a well conditioned system (each unit block
  // A^T A + I has eigenvalues between 1 and about 150): they agree to ~1e-13 of the step.
  const double scale = x.cwiseAbs().maxCoeff();
  EXPECT_LT((hub_step - x.head(6 * hubs)).cwiseAbs().maxCoeff(), 1e-9 * scale);
  for (int u = 0; u < units; ++u) {
    EXPECT_LT((interior_step[static_cast<std::size_t>(u)] - x.segment<18>(6 * hubs + 18 * u))
                  .cwiseAbs()
                  .maxCoeff(),
              1e-9 * scale)
        << "unit " << u;
  }
}

TEST(StgmCondensation, RefusesAnIndefiniteInteriorBlock) {
  Result<StgmStructure> st = build_stgm(branching(), 1.0);
  ASSERT_TRUE(st.is_ok()) << st.error().to_string();
  StgmCondensation c(*st);
  std::mt19937 rng(11);
  fill_random_units(c, *st, rng);
  c.hessian[1](20, 20) = -1e6;  // one interior direction with negative curvature
  Eigen::VectorXd hub_step;
  std::vector<StgmCondensation::InteriorStep> interior_step;
  EXPECT_FALSE(c.solve(0.0, hub_step, interior_step));
}

}  // namespace
}  // namespace tp
