// Session document codec (README section 3.4).
#include "tensepose/protocol/session_doc.h"

#include "json_read.h"
#include "tensepose/common/base64.h"

namespace tp::protocol {

using namespace detail;

Result<SessionDoc> session_from_json(const json& value) {
  return guarded<SessionDoc>([&] {
    object(value, "");
    known_members(value, "", {"format", "version", "mesh", "skeleton", "pose", "weights"});
    if (string(required_member(value, "format", ""), "/format") != kSessionFormat) {
      fail("/format", std::string("expected \"") + kSessionFormat + "\"");
    }
    integer(required_member(value, "version", ""), "/version", kSessionVersion, kSessionVersion);
    SessionDoc doc;
    const json& mesh = object(required_member(value, "mesh", ""), "/mesh");
    known_members(mesh, "/mesh", {"encoding", "data"});
    if (string(required_member(mesh, "encoding", "/mesh"), "/mesh/encoding") != "draco") {
      fail("/mesh/encoding", "expected \"draco\"");
    }
    auto bytes =
        common::base64_decode(string(required_member(mesh, "data", "/mesh"), "/mesh/data"));
    if (!bytes) fail("/mesh/data", "not base64", ErrorCode::kParseError);
    doc.mesh_drc = std::move(*bytes);
    if (const json* s = optional_member(value, "skeleton"); s != nullptr && !s->is_null()) {
      doc.skeleton = read_skeleton(*s, "/skeleton");
    }
    if (const json* p = optional_member(value, "pose")) doc.pose = read_pose(*p, "/pose");
    if (const json* w = optional_member(value, "weights")) doc.weights = boolean(*w, "/weights");
    return doc;
  });
}

json to_json(const SessionDoc& session) {
  return {{"format", kSessionFormat},
          {"version", kSessionVersion},
          {"mesh", {{"encoding", "draco"}, {"data", common::base64_encode(session.mesh_drc)}}},
          {"skeleton", session.skeleton ? to_json(*session.skeleton) : json(nullptr)},
          {"pose", to_json(session.pose)},
          {"weights", session.weights}};
}

}  // namespace tp::protocol
