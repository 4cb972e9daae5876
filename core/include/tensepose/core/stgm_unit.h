// StgmUnit: the topology of one Skeleton TGM unit (paper section 2, Fig. 2; STGM.md section 3).
//
// A unit is a two-stage, three-strut tensegrity tower along one segment: 12 nodes, 6 prestress
// parts (struts, compression) and 27 tensile parts (cables, tension only). Struts never touch
// each other; they meet the rest of the structure only through cables.
//
//   Nodes (angles in the loop plane, normal to the segment, all on radius r):
//     A0 A1 A2  connection loop at the first joint        t = 0     angles   0, 120, 240
//     P0 P1 P2  interior ring                             t = 1/3   angles  60, 180, 300
//     N0 N1 N2  interior ring                             t = 2/3   angles  60, 180, 300
//     B0 B1 B2  connection loop at the second joint       t = 1     angles   0, 120, 240
//
//   Unrolled around the axis (columns are angles, rows are stations along the segment):
//
//        0     60    120   180   240   300   (360 = 0)
//   t=1  B0----------B1----------B2----------B0      B ring: 3 loop cables
//         \ ':      /  \ ':      /  \ ':     /       B_i - N_i, B_i - N_(i+2): 6 cables
//   t=2/3   \ N0------- N1 -------- N2              N ring: 3 cables
//            :  \\        :  \\       :  \\         P_i - N_i: 3 cables  (:)
//   t=1/3    : P0-------- P1 -------- P2             P ring: 3 cables
//           /  \\       /  \\        /  \\          A_i - P_i, A_i - P_(i+2): 6 cables
//   t=0  A0----------A1----------A2----------A0      A ring: 3 loop cables
//
//   Struts (drawn as double lines above, each spanning two stations):
//     A_i - N_i   (from the first loop to the far interior ring)
//     P_i - B_i   (from the near interior ring to the second loop)
//
// Cables: 4 rings x 3 + A_i-P_i, A_i-P_(i+2), B_i-N_i, B_i-N_(i+2), P_i-N_i (3 each) = 27.
// With one loop pinned the unit's rigidity matrix (30 members x 27 coordinates) has full
// column rank, so it has no zero-energy motion (tests/core/stgm_unit_test.cpp). Turning the
// interior rings by 60 degrees matters: aligned rings hide mechanisms (rank 24).
#pragma once

#include <array>
#include <cstdint>

#include "tensepose/core/stgm_structure.h"

namespace tp::stgm_unit {

inline constexpr int kNodes = 12;
// Local node numbering.
inline constexpr int A(int i) { return i % 3; }
inline constexpr int B(int i) { return 3 + i % 3; }
inline constexpr int P(int i) { return 6 + i % 3; }
inline constexpr int N(int i) { return 9 + i % 3; }

struct LocalMember {
  std::uint8_t a, b;
  MemberKind kind;
};

inline constexpr std::array<LocalMember, 33> members() {
  std::array<LocalMember, 33> m{};
  int k = 0;
  auto add = [&](int a, int b, MemberKind kind) {
    m[static_cast<std::size_t>(k++)] = {static_cast<std::uint8_t>(a), static_cast<std::uint8_t>(b),
                                        kind};
  };
  for (int i = 0; i < 3; ++i) add(A(i), N(i), MemberKind::kStrut);
  for (int i = 0; i < 3; ++i) add(P(i), B(i), MemberKind::kStrut);
  for (int i = 0; i < 3; ++i) {
    add(A(i), A(i + 1), MemberKind::kCable);
    add(B(i), B(i + 1), MemberKind::kCable);
    add(P(i), P(i + 1), MemberKind::kCable);
    add(N(i), N(i + 1), MemberKind::kCable);
    add(A(i), P(i), MemberKind::kCable);
    add(A(i), P(i + 2), MemberKind::kCable);
    add(B(i), N(i), MemberKind::kCable);
    add(B(i), N(i + 2), MemberKind::kCable);
    add(P(i), N(i), MemberKind::kCable);
  }
  return m;
}

// Station along the segment (0..1) and angle offset (degrees) of each local node.
inline constexpr double station(int node) {
  return node < 3 ? 0.0 : node < 6 ? 1.0 : node < 9 ? 1.0 / 3.0 : 2.0 / 3.0;
}
inline constexpr double angle_degrees(int node) {
  return 120.0 * (node % 3) + (node >= 6 ? 60.0 : 0.0);
}

}  // namespace tp::stgm_unit
