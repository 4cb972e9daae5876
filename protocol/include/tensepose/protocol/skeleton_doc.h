// The skeleton document (protocol/README.md section 3.1): joints by string id, each placed by a
// rest position or by a ray (a click), segments as pairs of ids, and the STGM / weight
// parameters, and the regions painted by hand (the region brush). Reading checks types, finiteness
// and ranges and reports the JSON pointer of the first bad field; whether ids resolve and the
// skeleton fits the mesh is checked by the server.
#pragma once

#include <array>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "tensepose/protocol/error.h"
#include "tensepose/protocol/types.h"

namespace tp::protocol {

inline constexpr std::size_t kMaxIdBytes = 64;

struct JointDoc {
  std::string id;
  std::optional<Vec3> position;  // exactly one of position / ray is set
  std::optional<Ray> ray;
  double alpha = 1.0;                                     // > 0, paper Eqn. 3.1
  double beta = 1.0;                                      // > 0, paper Eqn. 3.2
  std::optional<std::array<std::int32_t, 2>> seed_faces;  // second may be -1
};

// Vertices painted into one joint's region (README 3.1 `regions`); the weights smooth the
// painted regions (core weights.h (III)). Vertex indices are the mesh's, checked by the server.
struct PaintedRegion {
  std::string joint;
  std::vector<std::int32_t> vertices;
};

struct SkeletonDoc {
  std::vector<JointDoc> joints;
  std::vector<std::pair<std::string, std::string>> segments;
  double stiffness = 1.0;              // > 0
  double gamma = 1.5;                  // >= 0
  std::vector<PaintedRegion> regions;  // joints known, each vertex at most once
};

Result<SkeletonDoc> skeleton_from_json(const nlohmann::json& json);
nlohmann::json to_json(const SkeletonDoc& skeleton);
nlohmann::json to_json(const std::vector<PaintedRegion>& regions);

// Index of the joint with this id, or -1.
std::int32_t find_joint(const SkeletonDoc& skeleton, const std::string& id);

}  // namespace tp::protocol
