// StgmStructure: the Skeleton TGM built along a skeleton (paper section 2, 3.2, Fig. 4).
//
// One unit per segment (stgm_unit.h gives its 12 nodes, 6 struts and 27 cables). A unit's two
// connection loops sit on circles of radius r = c * l_s around its joints, in the planes normal
// to the segment. All loops at a joint form that joint's hub, which moves rigidly: the hub's
// rigid transform is the joint's transform. Loop orientations are propagated along the skeleton
// by parallel transport, so a straight chain has no built-in twist.
//
// Every member's rest length is its length in this rest structure, so the rest skeleton is an
// exact, zero-energy equilibrium.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

#include "tensepose/core/skeleton.h"
#include "tensepose/core/status.h"

namespace tp {

enum class MemberKind : std::uint8_t { kStrut, kCable };

// A node is either a loop end owned by a hub (hub >= 0, moves with it) or an interior node of
// a unit (hub == -1, a free unknown of the solver).
struct StgmNode {
  Eigen::Vector3d rest = Eigen::Vector3d::Zero();
  std::int32_t hub = -1;
  std::int32_t interior = -1;  // index among interior nodes, or -1 for loop ends
};

struct StgmMember {
  std::int32_t a = -1, b = -1;  // node indices
  MemberKind kind = MemberKind::kCable;
  double rest_length = 0.0;
  bool active = true;  // false for loop cables: both ends on one rigid hub, length constant
};

struct StgmHub {
  std::int32_t joint = -1;
  Eigen::Vector3d rest_center = Eigen::Vector3d::Zero();  // = the joint's rest position
  std::vector<std::int32_t> ends;                         // nodes owned by this hub
  // Two ends that define the joint frame (Eqns. 3.5-3.7). Isolated joints have no loop: their
  // frame ends are synthetic points (centre + r x, centre + r y), not nodes.
  Eigen::Vector3d rest_frame_end1 = Eigen::Vector3d::Zero();
  Eigen::Vector3d rest_frame_end2 = Eigen::Vector3d::Zero();
};

struct StgmStructure {
  double segment_length = 0.0;  // l_s
  double loop_radius = 0.0;     // r = c * l_s
  std::vector<StgmNode> nodes;
  std::vector<StgmMember> members;
  std::vector<StgmHub> hubs;  // hubs[j] belongs to joint j
  // The two hubs (joints) of every unit, in unit order: unit u owns nodes 12u .. 12u + 11.
  std::vector<std::array<std::int32_t, 2>> unit_hubs;
  std::int32_t num_interior = 0;
  std::int32_t num_units = 0;
};

// c = stiffness (> 0). The skeleton must be valid (validate_skeleton).
Result<StgmStructure> build_stgm(const Skeleton& skeleton, double stiffness);

}  // namespace tp
