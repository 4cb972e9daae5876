// Pose document and joint state codecs (README sections 3.2, 3.3).
#include "tensepose/protocol/pose_doc.h"

#include <set>

#include "json_read.h"

namespace tp::protocol {

using namespace detail;

namespace detail {

// Shared with the WebSocket "pose" message, whose document sits at `path`.
PoseDoc read_pose(const json& value, const std::string& path) {
  object(value, path);
  known_members(value, path, {"joints", "replace", "save", "restore", "reset"});
  PoseDoc doc;
  std::string jpath = child(path, "joints");
  const json& joints = array(required_member(value, "joints", path), jpath);
  std::set<std::string> ids;
  for (std::size_t i = 0; i < joints.size(); ++i) {
    std::string p = child(jpath, i);
    object(joints[i], p);
    known_members(joints[i], p, {"id", "fixed", "position", "rotation"});
    JointPoseDoc joint;
    joint.id = id(required_member(joints[i], "id", p), child(p, "id"));
    if (!ids.insert(joint.id).second) fail(child(p, "id"), "joint '" + joint.id + "' listed twice");
    if (const json* f = optional_member(joints[i], "fixed"))
      joint.fixed = boolean(*f, child(p, "fixed"));
    if (const json* x = optional_member(joints[i], "position")) {
      joint.position = vec3(*x, child(p, "position"));
    }
    if (const json* q = optional_member(joints[i], "rotation")) {
      joint.rotation = unit_quat(*q, child(p, "rotation"));
    }
    doc.joints.push_back(std::move(joint));
  }
  if (const json* r = optional_member(value, "replace"))
    doc.replace = boolean(*r, child(path, "replace"));
  if (const json* r = optional_member(value, "save")) doc.save = id(*r, child(path, "save"));
  if (const json* r = optional_member(value, "restore"))
    doc.restore = id(*r, child(path, "restore"));
  if (const json* r = optional_member(value, "reset"))
    doc.reset = boolean(*r, child(path, "reset"));
  if (doc.reset && doc.restore)
    fail(child(path, "reset"), "an edit restores a saved state or resets, not both");
  return doc;
}

}  // namespace detail

Result<PoseDoc> pose_from_json(const json& value) {
  return guarded<PoseDoc>([&] { return read_pose(value, ""); });
}

json to_json(const PoseDoc& pose) {
  json joints = json::array();
  for (const auto& j : pose.joints) {
    json out = {{"id", j.id}, {"fixed", j.fixed}};
    if (j.position) out["position"] = *j.position;
    if (j.rotation) out["rotation"] = *j.rotation;
    joints.push_back(std::move(out));
  }
  json out = {{"joints", std::move(joints)}};
  if (pose.replace) out["replace"] = true;
  if (pose.save) out["save"] = *pose.save;
  if (pose.restore) out["restore"] = *pose.restore;
  if (pose.reset) out["reset"] = true;
  return out;
}

json to_json(const JointStateDoc& state) {
  return {{"id", state.id},
          {"position", state.position},
          {"rotation", state.rotation},
          {"fixed", state.fixed}};
}

json to_json(const std::vector<JointStateDoc>& states) {
  json out = json::array();
  for (const auto& s : states) out.push_back(to_json(s));
  return out;
}

}  // namespace tp::protocol
