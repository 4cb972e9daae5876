// Request bodies other than documents, and the WebSocket messages (README sections 4 and 5).
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "tensepose/protocol/error.h"
#include "tensepose/protocol/pose_doc.h"
#include "tensepose/protocol/quantization.h"
#include "tensepose/protocol/skeleton_doc.h"
#include "tensepose/protocol/types.h"

namespace tp::protocol {

// POST /sessions/{id}/pick: {"origin","direction"}; direction non-zero.
Result<Ray> pick_request_from_json(const nlohmann::json& json);

// POST /sessions/{id}/weights: optional overrides of gamma and per-joint alpha/beta.
struct JointWeightParams {
  std::string id;
  std::optional<double> alpha;
  std::optional<double> beta;
};
struct WeightsRequest {
  std::optional<double> gamma;
  std::vector<JointWeightParams> joints;
};
Result<WeightsRequest> weights_request_from_json(const nlohmann::json& json);

// PUT /sessions/{id}/regions (README section 4): paint `vertices` into `joint`'s region
// {"joint": ID, "vertices": [...]}, erase them back to automatic {"joint": null, ...}, or
// replace every painted region {"regions": [...]} (undo and redo send the whole set).
struct RegionsRequest {
  std::optional<std::vector<PaintedRegion>> replace;
  std::optional<std::string> joint;  // paint into it; unset with `vertices`: erase
  std::vector<std::int32_t> vertices;
};
Result<RegionsRequest> regions_request_from_json(const nlohmann::json& json);

// POST /sessions {"sample": NAME}.
Result<std::string> sample_request_from_json(const nlohmann::json& json);

// WebSocket, client -> server.
struct HelloMessage {
  std::int64_t protocol = 0;  // any integer; the server answers a mismatch with an error
};
struct PoseMessage {
  std::uint32_t seq = 0;  // >= 1
  PoseDoc pose;
};
using ClientMessage = std::variant<HelloMessage, PoseMessage>;

// Paths in errors point into the whole message ("/pose/joints/0/id").
Result<ClientMessage> client_message_from_json(const nlohmann::json& json);
// The message's "seq" when it is a valid one, to echo in an error.
std::optional<std::uint32_t> message_seq(const nlohmann::json& json);

// WebSocket, server -> client.
struct WelcomeMessage {
  std::string session;
  std::uint32_t vertices = 0;
  std::uint32_t faces = 0;
  std::uint32_t frame = 0;
  std::uint32_t edit_seq = 0;
  bool skeleton = false;
  bool weights = false;
  QuantizationGrid grid;
};
nlohmann::json to_json(const WelcomeMessage& message);

nlohmann::json progress_message(const std::string& task, double fraction);
nlohmann::json error_message(const Error& error, std::optional<std::uint32_t> seq);
nlohmann::json skeleton_message(const nlohmann::json& skeleton_doc);

struct StatsMessage {
  std::uint64_t frames = 0, sent = 0, dropped = 0, edits = 0, coalesced = 0;
  double solve_ms = 0, blend_ms = 0, encode_ms = 0, edit_to_frame_ms = 0;
};
nlohmann::json to_json(const StatsMessage& message);

}  // namespace tp::protocol
