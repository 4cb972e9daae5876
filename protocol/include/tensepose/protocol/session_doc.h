// The session document (README section 3.4): a whole session in one JSON file, for save/load
// and for persistence. The mesh is a base64 Draco mesh (mesh_codec.h, float32 positions).
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <vector>

#include "tensepose/protocol/error.h"
#include "tensepose/protocol/pose_doc.h"
#include "tensepose/protocol/skeleton_doc.h"

namespace tp::protocol {

inline constexpr const char* kSessionFormat = "tensepose-session";
inline constexpr int kSessionVersion = 1;

struct SessionDoc {
  std::vector<std::uint8_t> mesh_drc;  // Draco mesh bytes (not yet validated as a mesh)
  std::optional<SkeletonDoc> skeleton;
  PoseDoc pose;          // fixed joints only
  bool weights = false;  // recompute weights on load
};

Result<SessionDoc> session_from_json(const nlohmann::json& json);
nlohmann::json to_json(const SessionDoc& session);

}  // namespace tp::protocol
