// libFuzzer targets for the JSON documents of protocol/: the input is text given to
// tp::protocol::parse_json and then to one *_from_json, chosen at compile time with
// -DTP_FUZZ_DOC=skeleton|pose|ws_message|session|requests (tests/fuzz/build.sh builds one binary
// each). Every input must give a value or an Error: no crash, leak or UB. Values that parse are
// written back with to_json (where there is one) and must parse again.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "tensepose/protocol/error.h"
#include "tensepose/protocol/mesh_codec.h"
#include "tensepose/protocol/messages.h"
#include "tensepose/protocol/pose_doc.h"
#include "tensepose/protocol/session_doc.h"
#include "tensepose/protocol/skeleton_doc.h"

namespace p = tp::protocol;

#define TP_DOC_skeleton 1
#define TP_DOC_pose 2
#define TP_DOC_ws_message 3
#define TP_DOC_session 4
#define TP_DOC_requests 5
#define TP_CAT(a, b) a##b
#define TP_DOC_ID(x) TP_CAT(TP_DOC_, x)

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  auto json = p::parse_json(std::string_view(reinterpret_cast<const char*>(data), size));
  if (!json.is_ok()) return 0;
  const nlohmann::json& j = json.value();
#if TP_DOC_ID(TP_FUZZ_DOC) == TP_DOC_skeleton
  auto doc = p::skeleton_from_json(j);
  if (doc.is_ok() && !p::skeleton_from_json(p::to_json(doc.value())).is_ok()) std::abort();
#elif TP_DOC_ID(TP_FUZZ_DOC) == TP_DOC_pose
  auto doc = p::pose_from_json(j);
  if (doc.is_ok() && !p::pose_from_json(p::to_json(doc.value())).is_ok()) std::abort();
#elif TP_DOC_ID(TP_FUZZ_DOC) == TP_DOC_ws_message
  (void)p::message_seq(j);
  (void)p::client_message_from_json(j);
#elif TP_DOC_ID(TP_FUZZ_DOC) == TP_DOC_session
  auto doc = p::session_from_json(j);
  if (doc.is_ok()) {
    (void)p::decode_draco_mesh(doc.value().mesh_drc);  // what PUT /document does next
    if (!p::session_from_json(p::to_json(doc.value())).is_ok()) std::abort();
  }
#elif TP_DOC_ID(TP_FUZZ_DOC) == TP_DOC_requests
  (void)p::pick_request_from_json(j);
  (void)p::weights_request_from_json(j);
  (void)p::sample_request_from_json(j);
  (void)p::error_from_json(j);
#else
#error unknown TP_FUZZ_DOC
#endif
  return 0;
}
