// Skeleton queries, branch extraction and structural validation (see skeleton.h).
#include "tensepose/core/skeleton.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <unordered_set>
#include <utility>

namespace tp {

std::optional<std::int32_t> Skeleton::find(std::string_view name) const {
  for (std::size_t i = 0; i < joints.size(); ++i) {
    if (joints[i].name == name) return static_cast<std::int32_t>(i);
  }
  return std::nullopt;
}

double Skeleton::mean_segment_length() const {
  if (segments.empty()) return 0.0;
  double sum = 0.0;
  for (const Segment& s : segments) {
    sum += (joints[static_cast<std::size_t>(s.a)].rest_position -
            joints[static_cast<std::size_t>(s.b)].rest_position)
               .norm();
  }
  return sum / static_cast<double>(segments.size());
}

std::vector<std::vector<std::int32_t>> Skeleton::incident_segments() const {
  std::vector<std::vector<std::int32_t>> incident(joints.size());
  for (std::size_t s = 0; s < segments.size(); ++s) {
    incident[static_cast<std::size_t>(segments[s].a)].push_back(static_cast<std::int32_t>(s));
    incident[static_cast<std::size_t>(segments[s].b)].push_back(static_cast<std::int32_t>(s));
  }
  return incident;
}

std::vector<Branch> branches(const Skeleton& skeleton) {
  const auto incident = skeleton.incident_segments();
  std::vector<bool> used(skeleton.segments.size(), false);
  std::vector<Branch> result;
  auto other = [&](std::int32_t s, std::int32_t j) {
    const Segment& seg = skeleton.segments[static_cast<std::size_t>(s)];
    return seg.a == j ? seg.b : seg.a;
  };
  auto walk = [&](std::int32_t start, std::int32_t first_segment) {
    Branch branch{{start}};
    std::int32_t joint = start, segment = first_segment;
    while (true) {
      used[static_cast<std::size_t>(segment)] = true;
      joint = other(segment, joint);
      branch.joints.push_back(joint);
      const auto& around = incident[static_cast<std::size_t>(joint)];
      if (around.size() != 2 || joint == start) break;
      segment = around[0] == segment ? around[1] : around[0];
      if (used[static_cast<std::size_t>(segment)]) break;
    }
    result.push_back(std::move(branch));
  };
  // Chains start at ends and junctions ...
  for (std::size_t j = 0; j < skeleton.joints.size(); ++j) {
    if (incident[j].size() == 2) continue;
    for (std::int32_t s : incident[j]) {
      if (!used[static_cast<std::size_t>(s)]) walk(static_cast<std::int32_t>(j), s);
    }
  }
  // ... what is left are cycles of degree-2 joints.
  for (std::size_t s = 0; s < skeleton.segments.size(); ++s) {
    if (!used[s]) walk(skeleton.segments[s].a, static_cast<std::int32_t>(s));
  }
  return result;
}

Status validate_skeleton(const Skeleton& skeleton) {
  std::unordered_set<std::string> names;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = -lo;
  for (std::size_t i = 0; i < skeleton.joints.size(); ++i) {
    const Joint& j = skeleton.joints[i];
    const std::string where = "joint " + std::to_string(i) + " (\"" + j.name + "\")";
    if (j.name.empty()) return invalid_argument("joint " + std::to_string(i) + " has an empty id");
    if (!names.insert(j.name).second)
      return invalid_argument("duplicate joint id \"" + j.name + "\"");
    if (!j.rest_position.allFinite()) return invalid_argument(where + ": position is not finite");
    if (!std::isfinite(j.alpha) || j.alpha <= 0)
      return invalid_argument(where + ": alpha must be > 0");
    if (!std::isfinite(j.beta) || j.beta <= 0)
      return invalid_argument(where + ": beta must be > 0");
    lo = lo.cwiseMin(j.rest_position);
    hi = hi.cwiseMax(j.rest_position);
  }
  const double extent = skeleton.joints.empty() ? 0.0 : (hi - lo).norm();
  std::set<std::pair<std::int32_t, std::int32_t>> seen;
  const auto n = static_cast<std::int32_t>(skeleton.joints.size());
  for (std::size_t s = 0; s < skeleton.segments.size(); ++s) {
    const Segment& seg = skeleton.segments[s];
    const std::string where = "segment " + std::to_string(s);
    if (seg.a < 0 || seg.a >= n || seg.b < 0 || seg.b >= n) {
      return invalid_argument(where + " refers to a joint that does not exist");
    }
    if (seg.a == seg.b) return invalid_argument(where + " links a joint to itself");
    if (!seen.insert(std::minmax(seg.a, seg.b)).second) {
      return invalid_argument(where + " duplicates another segment");
    }
    const double length = (skeleton.joints[static_cast<std::size_t>(seg.a)].rest_position -
                           skeleton.joints[static_cast<std::size_t>(seg.b)].rest_position)
                              .norm();
    if (length == 0.0 || length < 1e-9 * extent) {
      return invalid_argument(
          where + " (\"" + skeleton.joints[static_cast<std::size_t>(seg.a)].name + "\", \"" +
          skeleton.joints[static_cast<std::size_t>(seg.b)].name + "\") has zero length");
    }
  }
  return Status::ok();
}

}  // namespace tp
