// Request bodies and WebSocket messages (README sections 4, 5).
#include "tensepose/protocol/messages.h"

#include <limits>

#include "json_read.h"
#include "tensepose/protocol/frame_codec.h"
#include "tensepose/protocol/version.h"

namespace tp::protocol {

using namespace detail;

Result<Ray> pick_request_from_json(const json& value) {
  return guarded<Ray>([&] {
    object(value, "");
    known_members(value, "", {"origin", "direction"});
    Ray ray;
    ray.origin = vec3(required_member(value, "origin", ""), "/origin");
    ray.direction = vec3(required_member(value, "direction", ""), "/direction");
    if (ray.direction[0] == 0.0 && ray.direction[1] == 0.0 && ray.direction[2] == 0.0) {
      fail("/direction", "the direction must not be zero");
    }
    return ray;
  });
}

Result<WeightsRequest> weights_request_from_json(const json& value) {
  return guarded<WeightsRequest>([&] {
    object(value, "");
    known_members(value, "", {"gamma", "joints"});
    WeightsRequest request;
    if (const json* g = optional_member(value, "gamma")) request.gamma = non_negative(*g, "/gamma");
    if (const json* joints = optional_member(value, "joints")) {
      array(*joints, "/joints");
      for (std::size_t i = 0; i < joints->size(); ++i) {
        std::string p = child("/joints", i);
        const json& j = object((*joints)[i], p);
        known_members(j, p, {"id", "alpha", "beta"});
        JointWeightParams params;
        params.id = id(required_member(j, "id", p), child(p, "id"));
        if (const json* a = optional_member(j, "alpha"))
          params.alpha = positive(*a, child(p, "alpha"));
        if (const json* b = optional_member(j, "beta"))
          params.beta = positive(*b, child(p, "beta"));
        request.joints.push_back(std::move(params));
      }
    }
    return request;
  });
}

Result<RegionsRequest> regions_request_from_json(const json& value) {
  return guarded<RegionsRequest>([&] {
    object(value, "");
    known_members(value, "", {"joint", "vertices", "regions"});
    RegionsRequest request;
    const json* regions = optional_member(value, "regions");
    const json* joint = optional_member(value, "joint");
    if (regions != nullptr) {
      if (joint != nullptr || optional_member(value, "vertices") != nullptr) {
        fail("/regions", "give either 'regions' or 'joint' and 'vertices', not both");
      }
      // Joint ids resolve against the session's skeleton, on the server.
      request.replace = read_painted_regions(*regions, "/regions", nullptr);
      return request;
    }
    if (joint == nullptr) fail("/joint", "give 'joint' (an id, or null to erase) or 'regions'");
    if (!joint->is_null()) request.joint = id(*joint, "/joint");
    request.vertices = vertex_list(required_member(value, "vertices", ""), "/vertices");
    return request;
  });
}

Result<std::string> sample_request_from_json(const json& value) {
  return guarded<std::string>([&] {
    object(value, "");
    known_members(value, "", {"sample"});
    return id(required_member(value, "sample", ""), "/sample");
  });
}

Result<ClientMessage> client_message_from_json(const json& value) {
  return guarded<ClientMessage>([&]() -> ClientMessage {
    object(value, "");
    std::string type = string(required_member(value, "type", ""), "/type");
    if (type == "hello") {
      known_members(value, "", {"type", "protocol"});
      HelloMessage hello;
      hello.protocol = integer(required_member(value, "protocol", ""), "/protocol",
                               std::numeric_limits<std::int64_t>::min(),
                               std::numeric_limits<std::int64_t>::max());
      return hello;
    }
    if (type == "pose") {
      known_members(value, "", {"type", "seq", "pose"});
      PoseMessage pose;
      pose.seq = static_cast<std::uint32_t>(integer(required_member(value, "seq", ""), "/seq", 1,
                                                    std::numeric_limits<std::uint32_t>::max()));
      pose.pose = read_pose(required_member(value, "pose", ""), "/pose");
      return pose;
    }
    fail("/type", "unknown message type '" + type + "'");
  });
}

std::optional<std::uint32_t> message_seq(const json& value) {
  if (!value.is_object()) return std::nullopt;
  auto it = value.find("seq");
  if (it == value.end() || !it->is_number_unsigned()) return std::nullopt;
  auto seq = it->get<std::uint64_t>();
  if (seq < 1 || seq > std::numeric_limits<std::uint32_t>::max()) return std::nullopt;
  return static_cast<std::uint32_t>(seq);
}

json to_json(const WelcomeMessage& m) {
  return {{"type", "welcome"},
          {"protocol", kProtocolVersion},
          {"session", m.session},
          {"vertices", m.vertices},
          {"faces", m.faces},
          {"codec", kCodecDracoSkinPredicted},
          {"frame", m.frame},
          {"edit_seq", m.edit_seq},
          {"skeleton", m.skeleton},
          {"weights", m.weights},
          {"quantization", to_json(m.grid)}};
}

json progress_message(const std::string& task, double fraction) {
  return {{"type", "progress"}, {"task", task}, {"fraction", fraction}};
}

json error_message(const Error& error, std::optional<std::uint32_t> seq) {
  json out = to_json(error);
  out["type"] = "error";
  if (seq) out["seq"] = *seq;
  return out;
}

json skeleton_message(const json& skeleton_doc) {
  return {{"type", "skeleton"}, {"skeleton", skeleton_doc}};
}

json to_json(const StatsMessage& m) {
  return {{"type", "stats"},          {"frames", m.frames},
          {"sent", m.sent},           {"dropped", m.dropped},
          {"edits", m.edits},         {"coalesced", m.coalesced},
          {"solve_ms", m.solve_ms},   {"blend_ms", m.blend_ms},
          {"encode_ms", m.encode_ms}, {"edit_to_frame_ms", m.edit_to_frame_ms}};
}

}  // namespace tp::protocol
