// The STGM unit is rigid: no zero-energy motion once one connection loop is pinned
// (STGM.md section 3), and it has the paper's element counts (6 struts, 27 cables).
#include <gtest/gtest.h>

#include <Eigen/SVD>
#include <set>

#include "tensepose/core/stgm_structure.h"
#include "tensepose/core/stgm_unit.h"

namespace tp {
namespace {

Skeleton one_segment() {
  Skeleton s;
  s.joints = {{"a", {0, 0, 0}}, {"b", {1.0, 0.2, -0.1}}};
  s.segments = {{0, 1}};
  return s;
}

TEST(StgmUnit, HasSixStrutsAndTwentySevenCables) {
  int struts = 0, cables = 0;
  for (const auto& m : stgm_unit::members()) (m.kind == MemberKind::kStrut ? struts : cables)++;
  EXPECT_EQ(struts, 6);
  EXPECT_EQ(cables, 27);
}

TEST(StgmUnit, StrutsMeetOtherMembersOnlyThroughCables) {
  std::set<int> strut_nodes;
  for (const auto& m : stgm_unit::members()) {
    if (m.kind != MemberKind::kStrut) continue;
    EXPECT_TRUE(strut_nodes.insert(m.a).second) << "node " << int(m.a) << " carries two struts";
    EXPECT_TRUE(strut_nodes.insert(m.b).second) << "node " << int(m.b) << " carries two struts";
  }
  EXPECT_EQ(strut_nodes.size(), 12u);
}

TEST(StgmUnit, RigidityMatrixWithOneLoopPinnedHasFullColumnRank) {
  Result<StgmStructure> st = build_stgm(one_segment(), 1.0);
  ASSERT_TRUE(st.is_ok()) << st.error().to_string();
  // Unknowns: every node except the pinned loop A (the first joint's hub), 3 coordinates each.
  std::vector<int> column(st->nodes.size(), -1);
  int cols = 0;
  for (std::size_t n = 0; n < st->nodes.size(); ++n) {
    if (st->nodes[n].hub != 0) column[n] = 3 * cols++;
  }
  cols *= 3;
  ASSERT_EQ(cols, 27);
  std::vector<Eigen::RowVectorXd> rows;
  for (const StgmMember& m : st->members) {
    const auto a = static_cast<std::size_t>(m.a), b = static_cast<std::size_t>(m.b);
    if (column[a] < 0 && column[b] < 0) continue;  // a cable of the pinned loop
    const Eigen::Vector3d d = (st->nodes[a].rest - st->nodes[b].rest).normalized();
    Eigen::RowVectorXd row = Eigen::RowVectorXd::Zero(cols);
    if (column[a] >= 0) row.segment<3>(column[a]) = d.transpose();
    if (column[b] >= 0) row.segment<3>(column[b]) = -d.transpose();
    rows.push_back(row);
  }
  ASSERT_EQ(rows.size(), 30u);
  Eigen::MatrixXd R(static_cast<Eigen::Index>(rows.size()), cols);
  for (std::size_t i = 0; i < rows.size(); ++i) R.row(static_cast<Eigen::Index>(i)) = rows[i];
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(R);
  const Eigen::VectorXd sigma = svd.singularValues();
  // Full rank: the smallest singular value is far from zero relative to the largest (a
  // mechanism would give ~1e-16); the checked design has sigma_min / sigma_max ~ 0.03.
  EXPECT_GT(sigma.minCoeff() / sigma.maxCoeff(), 1e-3) << "sigma = " << sigma.transpose();
}

TEST(StgmStructure, RestLengthsAreTheRestGeometry) {
  Result<StgmStructure> st = build_stgm(one_segment(), 1.0);
  ASSERT_TRUE(st.is_ok());
  for (const StgmMember& m : st->members) {
    const double l = (st->nodes[static_cast<std::size_t>(m.a)].rest -
                      st->nodes[static_cast<std::size_t>(m.b)].rest)
                         .norm();
    EXPECT_DOUBLE_EQ(l, m.rest_length);
  }
}

TEST(StgmStructure, LoopRadiusIsStiffnessTimesMeanSegmentLength) {
  Result<StgmStructure> st = build_stgm(one_segment(), 0.5);
  ASSERT_TRUE(st.is_ok());
  const double ls = one_segment().mean_segment_length();
  EXPECT_NEAR(st->loop_radius, 0.5 * ls, 1e-15);
  for (std::int32_t e : st->hubs[0].ends) {
    EXPECT_NEAR((st->nodes[static_cast<std::size_t>(e)].rest - st->hubs[0].rest_center).norm(),
                0.5 * ls, 1e-12);
  }
}

TEST(StgmStructure, StraightChainHasNoBuiltInTwist) {
  Skeleton s;
  for (int i = 0; i < 4; ++i) {
    Joint j;
    j.name = "j";  // built in two steps: GCC 12 warns falsely (-Wrestrict) on "j" + to_string
    j.name += std::to_string(i);
    j.rest_position = {i * 1.0, 0, 0};
    s.joints.push_back(j);
  }
  for (int i = 0; i < 3; ++i) s.segments.push_back({i, i + 1});
  Result<StgmStructure> st = build_stgm(s, 1.0);
  ASSERT_TRUE(st.is_ok());
  // Loop end i of every unit sits at the same angle: its offset from its joint is identical.
  const Eigen::Vector3d first = st->nodes[0].rest - st->hubs[0].rest_center;
  for (int unit = 0; unit < 3; ++unit) {
    const auto n = static_cast<std::size_t>(unit * stgm_unit::kNodes);
    const auto hub = static_cast<std::size_t>(st->nodes[n].hub);
    EXPECT_LT((st->nodes[n].rest - st->hubs[hub].rest_center - first).norm(), 1e-12);
  }
}

TEST(StgmStructure, RefusesNonPositiveStiffness) {
  EXPECT_EQ(build_stgm(one_segment(), 0.0).error().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(build_stgm(one_segment(), -1.0).error().code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace tp
