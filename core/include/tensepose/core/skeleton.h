// Skeleton: joints linked by segments (paper section 3.2, Fig. 3), as plain data.
//
// Joints are addressed by their index in `joints` inside core; names are the user's string ids
// (unique, non-empty) and are what every document and wire message uses. A segment is an
// unordered pair of distinct joints. The graph may be anything: trees, several components,
// cycles ("loops of segments"), isolated joints.
//
// Branches (STGM.md section 1) are derived, never stored: a branch is a maximal chain of
// segments between joints whose degree is not 2 (ends and junctions); a cycle made only of
// degree-2 joints is one branch that starts and ends at its first joint.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "tensepose/core/mesh.h"
#include "tensepose/core/status.h"

namespace tp {

struct Joint {
  std::string name;
  Eigen::Vector3d rest_position = Eigen::Vector3d::Zero();  // world units, inside the shape
  double alpha = 1.0;  // seed range coefficient, Eqn. 3.1 (e_i = alpha_i * r_i), > 0
  double beta = 1.0;   // growth power coefficient, Eqn. 3.2 (g_i = beta_i * l_s), > 0
  // The two faces the joint was picked between (paper 3.3.1 step 1); -1 when not known yet.
  // bind_skeleton() fills them for joints given by position.
  std::array<std::int32_t, 2> seed_faces = {-1, -1};
};

struct Segment {
  std::int32_t a = -1;
  std::int32_t b = -1;
};

struct Skeleton {
  std::vector<Joint> joints;
  std::vector<Segment> segments;

  std::optional<std::int32_t> find(std::string_view name) const;
  // l_s: average length of all segments at rest (0 when there are none).
  double mean_segment_length() const;
  // For each joint, the indices of the segments that meet there.
  std::vector<std::vector<std::int32_t>> incident_segments() const;
};

struct Branch {
  std::vector<std::int32_t> joints;  // in chain order; a cycle repeats its first joint at the end
};

std::vector<Branch> branches(const Skeleton& skeleton);

// Structural checks, independent of any mesh: names unique and non-empty, finite positions,
// alpha and beta finite and > 0, segment ends valid and distinct, no duplicate segment,
// no zero-length segment (shorter than 1e-9 of the skeleton's extent, or exactly zero).
Status validate_skeleton(const Skeleton& skeleton);

}  // namespace tp
