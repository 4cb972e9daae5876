// StgmBranches: the parts of the STGM that hang free for a pose, and their exact placement.
//
// A unit whose one side holds no fixed joint carries no load: nothing pulls on the subtree
// beyond it. Its equilibrium is known in closed form -- every member at its rest length, the
// whole subtree moved rigidly with the hub it hangs from -- and it exerts no force on that hub.
// So these units are not solved; they are placed. That is what keeps a free branch's segment
// lengths and orientation exactly (STGM.md property 7) whatever the edit history: a unit has
// other realisations with nearly the same member lengths (a folded tower at a quarter of its
// length turned by ~90 degrees, or one turned inside out), and an unpin that releases a
// stretched or twisted branch can let Newton's method settle into one of them.
//
// Hanging parts are found by leaf pruning of the joint graph: a free joint with at most one
// unit left is removed with that unit, and follows the joint at the other end. A component
// with no fixed joint at all prunes down to one root joint, and is placed by the rigid motion
// of its rest shape that best fits its current hubs (Kabsch), so unpinning everything leaves it
// where it was, undeformed. A part with a loop of segments that hangs by one joint a (a
// component of the structure without a that holds no fixed joint) is not pruned, but it carries
// no load either: it is found by a search around every joint and placed rigidly with a. A
// component with a loop and no fixed joint at all keeps its loop in the solve.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "tensepose/core/stgm_structure.h"

namespace tp {

struct StgmState;

// x -> rotation * x + translation.
struct RigidMap {
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  Eigen::Vector3d operator()(const Eigen::Vector3d& x) const { return rotation * x + translation; }
};

// The proper rigid motion minimising sum |T(from_i) - to_i|^2 (Kabsch); identity when empty.
RigidMap best_fit_rigid(const std::vector<Eigen::Vector3d>& from,
                        const std::vector<Eigen::Vector3d>& to);

struct HangingBranches {
  std::vector<char> unit_hanging;  // per unit
  std::vector<char> hub_hanging;   // per hub (joint)
  // Hanging hubs in an order where each comes after the hub it follows.
  std::vector<std::int32_t> order;
  std::vector<std::int32_t> follows;       // per hub: hub it moves with, -1 for a root
  std::vector<std::int32_t> unit_follows;  // per hanging unit: hub whose motion places it
  bool any() const { return !order.empty(); }
};

// `hub_fixed` has one flag per hub (joint).
HangingBranches find_hanging_branches(const StgmStructure& structure,
                                      const std::vector<char>& hub_fixed);

// Moves every hanging hub and the interior nodes of every hanging unit rigidly with the hub
// they follow, from the rest structure: their members end at their rest lengths exactly.
void place_hanging_branches(const StgmStructure& structure, const HangingBranches& branches,
                            StgmState& state);

}  // namespace tp
