// The pose document (protocol/README.md section 3.2) and the solved joint state (3.3).
//
// A pose lists joints by id: fixed (with an optional world position and rotation relative to
// rest) or freed. Missing position/rotation mean "as the joint is now"; `replace` says whether
// unlisted joints become free (a pose file) or stay as they are (a partial update).
// Over HTTP and WebSocket an edit may also name the STGM state it starts from (undo, redo and
// reset; protocol/README.md section 3.2): `save` keeps the state as it is before the edit under
// a name, `restore` goes back to a saved state, `reset` to the rest state; in that order.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "tensepose/protocol/error.h"
#include "tensepose/protocol/types.h"

namespace tp::protocol {

struct JointPoseDoc {
  std::string id;
  bool fixed = true;
  std::optional<Vec3> position;
  std::optional<Quat> rotation;  // unit norm +- 1e-3
};

struct PoseDoc {
  std::vector<JointPoseDoc> joints;  // each id at most once
  bool replace = false;
  std::optional<std::string> save;     // 1..kMaxIdBytes bytes
  std::optional<std::string> restore;  // a name saved before
  bool reset = false;
};

Result<PoseDoc> pose_from_json(const nlohmann::json& json);
nlohmann::json to_json(const PoseDoc& pose);

struct JointStateDoc {
  std::string id;
  Vec3 position{};
  Quat rotation = kIdentityRotation;
  bool fixed = false;
};

nlohmann::json to_json(const JointStateDoc& state);
nlohmann::json to_json(const std::vector<JointStateDoc>& states);

}  // namespace tp::protocol
