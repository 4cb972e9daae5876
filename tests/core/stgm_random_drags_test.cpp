// Seeded random edit sequences on the STGM solver (issue 10; STGM.md properties 2, 3, 4, 7):
// thousands of edits a user could make -- small drags, turns of a pinned joint up to 180
// degrees, large jumps, pins and unpins, rigid motions of everything pinned -- on a chain, a
// generated branching skeleton and the creature's skeleton. After every edit:
//   - the state is finite and the solve converged;
//   - every unit that hangs free (one side of its segment holds no fixed joint) keeps its
//     shape: its far hub seen from its near hub's frame is within 5% of l of where it is at
//     rest (so the segment keeps its length within 5% and is the right way round);
//   - a rigid motion of all fixed joints moves every joint rigidly (1e-5 of l_s: ten times the
//     precision a solve stops at, kStallStep in stgm_solver.cpp, since the state before the
//     motion is only that close to its equilibrium);
//   - unpinning everything and resetting gives the rest state exactly (1e-9 of l_s), and
//     pinning everything at rest from wherever the edits left it returns to rest too.
// Seeds that failed once are kept in kRegressionSeeds. The sequence of an edit is fully
// determined by its seed, so a failure message names seed and edit number to replay it.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <optional>
#include <random>
#include <sstream>
#include <string>

#include "tensepose/core/shapes.h"
#include "tensepose/core/stgm_solver.h"

namespace tp {
namespace {

constexpr double kPi = std::numbers::pi;

Skeleton chain(int segments) {
  Skeleton s;
  for (int i = 0; i <= segments; ++i)
    s.joints.push_back({"j" + std::to_string(i), {1.0 * i, 0, 0}});
  for (int i = 0; i < segments; ++i) s.segments.push_back({i, i + 1});
  return s;
}

Skeleton creature() { return make_creature({.resolution = 0.3}).skeleton; }

struct DragWorld {
  Skeleton skeleton;
  std::shared_ptr<const StgmStructure> structure;
  StgmSolver solver;
  StgmState state;
  Pose pose;
  double size;  // bounding-box diagonal of the rest skeleton

  explicit DragWorld(Skeleton s)
      : skeleton(std::move(s)),
        structure(std::make_shared<const StgmStructure>(build_stgm(skeleton, 1.0).value())),
        solver(structure, {}),
        state(StgmState::rest(*structure)),
        pose(Pose::all_free(skeleton)) {
    Eigen::AlignedBox3d box;
    for (const Joint& j : skeleton.joints) box.extend(j.rest_position);
    size = box.diagonal().norm();
  }

  std::size_t joints() const { return skeleton.joints.size(); }
  bool fixed(std::size_t j) const { return pose.targets[j].has_value(); }
  JointTarget current(std::size_t j) const {
    return {state.hub_position[j], state.hub_rotation[j]};
  }
};

// Joints on the side of segment `s` that holds joint `start`, or empty when the segment is on
// a cycle (both sides are one).
std::vector<std::size_t> side_of(const Skeleton& skeleton, std::size_t s, std::int32_t start,
                                 std::int32_t other) {
  std::vector<char> seen(skeleton.joints.size(), 0);
  std::vector<std::int32_t> stack{start};
  seen[static_cast<std::size_t>(start)] = 1;
  std::vector<std::size_t> side;
  while (!stack.empty()) {
    const std::int32_t j = stack.back();
    stack.pop_back();
    if (j == other) return {};
    side.push_back(static_cast<std::size_t>(j));
    for (std::size_t t = 0; t < skeleton.segments.size(); ++t) {
      if (t == s) continue;
      const Segment& seg = skeleton.segments[t];
      const std::int32_t next = seg.a == j ? seg.b : seg.b == j ? seg.a : -1;
      if (next >= 0 && !seen[static_cast<std::size_t>(next)]) {
        seen[static_cast<std::size_t>(next)] = 1;
        stack.push_back(next);
      }
    }
  }
  return side;
}

// Empty when every free-hanging unit keeps its shape; otherwise what is wrong.
std::string check_free_branches(const DragWorld& w) {
  std::ostringstream problems;
  for (std::size_t s = 0; s < w.skeleton.segments.size(); ++s) {
    const Segment& seg = w.skeleton.segments[s];
    for (const auto& [near, far] : {std::pair{seg.a, seg.b}, std::pair{seg.b, seg.a}}) {
      const std::vector<std::size_t> far_side = side_of(w.skeleton, s, far, near);
      if (far_side.empty()) break;  // a cycle: not a hanging branch
      bool any_fixed = false;
      for (std::size_t j : far_side) any_fixed = any_fixed || w.fixed(j);
      if (any_fixed) continue;
      const auto n = static_cast<std::size_t>(near), f = static_cast<std::size_t>(far);
      const Eigen::Vector3d rest =
          w.skeleton.joints[f].rest_position - w.skeleton.joints[n].rest_position;
      const Eigen::Vector3d now =
          w.state.hub_rotation[n].conjugate() * (w.state.hub_position[f] - w.state.hub_position[n]);
      if ((now - rest).norm() > 0.05 * rest.norm()) {
        problems << "segment " << w.skeleton.joints[n].name << "-" << w.skeleton.joints[f].name
                 << " hangs free but is off its rest shape by " << (now - rest).norm() / rest.norm()
                 << " of its length (length ratio " << now.norm() / rest.norm() << "); ";
      }
      break;
    }
  }
  return problems.str();
}

std::string check_finite(const DragWorld& w) {
  for (const auto& p : w.state.hub_position)
    if (!p.allFinite()) return "a hub position is not finite";
  for (const auto& q : w.state.hub_rotation)
    if (!q.coeffs().allFinite()) return "a hub rotation is not finite";
  for (const auto& p : w.state.interior)
    if (!p.allFinite()) return "an interior node is not finite";
  return {};
}

std::string check_at_rest(const DragWorld& w, double tolerance) {
  const StgmState rest = StgmState::rest(*w.structure);
  const double ls = w.structure->segment_length;
  for (std::size_t j = 0; j < w.joints(); ++j) {
    if ((w.state.hub_position[j] - rest.hub_position[j]).norm() > tolerance * ls ||
        w.state.hub_rotation[j].angularDistance(rest.hub_rotation[j]) > tolerance) {
      return "joint " + w.skeleton.joints[j].name + " is not at rest";
    }
  }
  for (std::size_t i = 0; i < rest.interior.size(); ++i) {
    if ((w.state.interior[i] - rest.interior[i]).norm() > tolerance * ls)
      return "interior node " + std::to_string(i) + " is not at rest";
  }
  return {};
}

Eigen::Quaterniond random_turn(std::mt19937& rng, double max_radians) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::Vector3d axis(u(rng), u(rng), u(rng));
  if (axis.norm() < 1e-3) axis = Eigen::Vector3d::UnitZ();
  return Eigen::Quaterniond(Eigen::AngleAxisd(max_radians * u(rng), axis.normalized()));
}

Eigen::Vector3d random_offset(std::mt19937& rng, double max_length) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  return max_length * Eigen::Vector3d(u(rng), u(rng), u(rng)) / std::sqrt(3.0);
}

// The joints pinned now.
std::vector<std::size_t> pinned(const DragWorld& w) {
  std::vector<std::size_t> fixed;
  for (std::size_t j = 0; j < w.joints(); ++j)
    if (w.fixed(j)) fixed.push_back(j);
  return fixed;
}

// A random pinned joint; when none is pinned, a random joint is pinned where it is first.
std::size_t pick_fixed(DragWorld& w, std::mt19937& rng) {
  std::vector<std::size_t> fixed = pinned(w);
  if (fixed.empty()) {
    const std::size_t j = std::uniform_int_distribution<std::size_t>(0, w.joints() - 1)(rng);
    w.pose.targets[j] = w.current(j);
    fixed.push_back(j);
  }
  return fixed[std::uniform_int_distribution<std::size_t>(0, fixed.size() - 1)(rng)];
}

// Changes w.pose by the edit `kind` selects (a draw in [0, 0.97)) and returns the edit's name;
// a rigid motion of everything pinned also returns the motion in `rigid`.
std::string change_pose(DragWorld& w, std::mt19937& rng, double kind,
                        std::optional<Eigen::Isometry3d>& rigid) {
  const double ls = w.structure->segment_length;
  std::uniform_int_distribution<std::size_t> any_joint(0, w.joints() - 1);
  if (kind < 0.55) {  // a drag step: a small move and turn of one pinned joint
    const std::size_t j = pick_fixed(w, rng);
    w.pose.targets[j]->position += random_offset(rng, 0.3 * ls);
    w.pose.targets[j]->rotation = random_turn(rng, kPi / 36) * w.pose.targets[j]->rotation;
    return "drag";
  }
  if (kind < 0.65) {  // pin a joint where it is
    const std::size_t j = any_joint(rng);
    w.pose.targets[j] = w.current(j);
    return "pin";
  }
  if (kind < 0.75) {  // unpin one
    if (!pinned(w).empty()) w.pose.targets[pick_fixed(w, rng)].reset();
    return "unpin";
  }
  if (kind < 0.83) {  // turn a pinned joint by up to 180 degrees about itself
    const std::size_t j = pick_fixed(w, rng);
    w.pose.targets[j]->rotation = random_turn(rng, kPi) * w.pose.targets[j]->rotation;
    return "turn";
  }
  if (kind < 0.90) {  // a large jump: up to the skeleton's size
    const std::size_t j = pick_fixed(w, rng);
    w.pose.targets[j]->position += random_offset(rng, w.size);
    return "jump";
  }
  // one rigid motion of everything pinned
  pick_fixed(w, rng);
  Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();
  motion.linear() = random_turn(rng, kPi).toRotationMatrix();
  motion.translation() = random_offset(rng, w.size);
  const Eigen::Quaterniond q(motion.linear());
  for (auto& target : w.pose.targets) {
    if (!target) continue;
    target->position = motion * target->position;
    target->rotation = q * target->rotation;
  }
  rigid = motion;
  return "rigid motion";
}

// Unpins all and resets, then pins all at rest and solves from where the edits left the state:
// both give the rest state. Leaves every joint free.
std::string check_reset_and_pin_all(DragWorld& w) {
  w.pose = Pose::all_free(w.skeleton);
  const StgmState where = w.state;
  w.state = StgmState::rest(*w.structure);
  if (!w.solver.solve(w.state, w.pose).converged) return "reset: no convergence";
  if (std::string e = check_at_rest(w, 1e-9); !e.empty()) return "unpin all + reset: " + e;
  w.state = where;
  w.pose = Pose::all_fixed_at_rest(w.skeleton);
  if (!w.solver.solve(w.state, w.pose).converged) return "pin all at rest: no convergence";
  if (std::string e = check_at_rest(w, 1e-9); !e.empty()) return "pin all at rest: " + e;
  w.pose = Pose::all_free(w.skeleton);
  return {};
}

// Empty when every joint of w.state is `rigid` applied to `before`; otherwise which is not.
std::string check_moved_rigidly(const DragWorld& w, const StgmState& before,
                                const Eigen::Isometry3d& rigid, int substeps) {
  const double ls = w.structure->segment_length;
  const Eigen::Quaterniond q(rigid.linear());
  for (std::size_t j = 0; j < w.joints(); ++j) {
    const double moved_off = (w.state.hub_position[j] - rigid * before.hub_position[j]).norm();
    const double turned_off = w.state.hub_rotation[j].angularDistance(q * before.hub_rotation[j]);
    if (moved_off > 1e-5 * ls || turned_off > 1e-5) {
      return "joint " + w.skeleton.joints[j].name + " did not move rigidly (off by " +
             std::to_string(moved_off / ls) + " l_s, " + std::to_string(turned_off) + " rad; " +
             std::to_string(substeps) + " substeps)";
    }
  }
  return {};
}

// One random edit and its checks; returns what failed, empty if nothing.
std::string random_edit(DragWorld& w, std::mt19937& rng) {
  const double kind = std::uniform_real_distribution<double>(0.0, 1.0)(rng);
  if (kind >= 0.97) return check_reset_and_pin_all(w);
  const StgmState before = w.state;
  std::optional<Eigen::Isometry3d> rigid;
  const std::string what = change_pose(w, rng, kind, rigid);
  const StgmSolveReport report = w.solver.solve(w.state, w.pose);
  if (std::string e = check_finite(w); !e.empty()) return what + ": " + e;
  if (!report.converged) return what + ": the solve did not converge";
  if (std::string e = check_free_branches(w); !e.empty()) return what + ": " + e;
  if (rigid) {
    if (std::string e = check_moved_rigidly(w, before, *rigid, report.substeps); !e.empty())
      return what + ": " + e;
  }
  return {};
}

// Runs `edits` random edits from rest with `seed`; the first failure ends the run.
void run_sequence(Skeleton skeleton, std::uint32_t seed, int edits) {
  DragWorld w(std::move(skeleton));
  std::mt19937 rng(seed);
  for (int e = 0; e < edits; ++e) {
    const std::string failure = random_edit(w, rng);
    ASSERT_TRUE(failure.empty()) << "seed " << seed << ", edit " << e << ": " << failure;
  }
}

// Seeds that found a fold or a failure once (replayed first, in every run).
constexpr std::uint32_t kRegressionSeeds[] = {1u};

TEST(StgmRandomDrags, ChainKeepsFreeBranchesAndRigidMotions) {
  for (std::uint32_t seed : kRegressionSeeds) run_sequence(chain(6), seed, 300);
  for (std::uint32_t seed = 100; seed < 110; ++seed) run_sequence(chain(6), seed, 400);
}

TEST(StgmRandomDrags, BranchingSkeletonKeepsFreeBranchesAndRigidMotions) {
  for (std::uint32_t seed : kRegressionSeeds) run_sequence(make_branching_skeleton(), seed, 300);
  for (std::uint32_t seed = 200; seed < 210; ++seed)
    run_sequence(make_branching_skeleton(), seed, 300);
}

TEST(StgmRandomDrags, CreatureKeepsFreeBranchesAndRigidMotions) {
  for (std::uint32_t seed : kRegressionSeeds) run_sequence(creature(), seed, 300);
  for (std::uint32_t seed = 300; seed < 310; ++seed) run_sequence(creature(), seed, 300);
}

// The issue-10 repro: pelvis and chest pinned at rest, the head pulled far down and out, then
// released. The neck and head hang free from the chest: they must return to their rest shape
// (the code before the hub spacing springs left the chest-neck segment at 26% of its length).
TEST(StgmRandomDrags, CreatureHeadReleasedAfterALargePullReturnsToRest) {
  DragWorld w(creature());
  auto index = [&](const std::string& name) {
    for (std::size_t j = 0; j < w.joints(); ++j)
      if (w.skeleton.joints[j].name == name) return j;
    ADD_FAILURE() << "no joint " << name;
    return std::size_t{0};
  };
  const Eigen::Quaterniond id = Eigen::Quaterniond::Identity();
  w.pose.targets[index("pelvis")] = JointTarget{{-0.8, 0, 0}, id};
  w.pose.targets[index("chest")] = JointTarget{{0.8, 0, 0}, id};
  w.pose.targets[index("head")] = JointTarget{{2.296, -1.146, 0.382}, id};
  ASSERT_TRUE(w.solver.solve(w.state, w.pose).converged);
  w.pose.targets[index("head")].reset();
  ASSERT_TRUE(w.solver.solve(w.state, w.pose).converged);
  EXPECT_EQ(check_free_branches(w), "");
  // Pelvis and chest at rest and the rest hanging free: the rest state is the equilibrium.
  EXPECT_EQ(check_at_rest(w, 1e-6), "");
}

}  // namespace
}  // namespace tp
