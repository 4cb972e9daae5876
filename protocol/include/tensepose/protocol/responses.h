// The JSON bodies the server answers HTTP requests with (protocol/README.md section 4), as typed
// values: the server fills them, to_json gives the wire form, so the shape of each response is
// written in one place of the contract.
#pragma once

#include <array>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "tensepose/protocol/pose_doc.h"
#include "tensepose/protocol/quantization.h"
#include "tensepose/protocol/skeleton_doc.h"
#include "tensepose/protocol/types.h"

namespace tp::protocol {

// The skeleton's branches as joint names in chain order, a cycle repeating its first joint: the
// page selects a branch to move it as one.
using Branches = std::vector<std::vector<std::string>>;

// GET /sessions/{id}.
struct SessionSummary {
  std::string id;
  std::uint64_t vertices = 0, faces = 0;
  Box bbox;
  bool skeleton = false;
  std::uint64_t joints = 0;
  Branches branches;
  bool weights = false, weights_running = false;
  std::uint32_t frame = 0, edit_seq = 0;
  std::uint64_t clients = 0;
  QuantizationGrid quantization;
};
nlohmann::json to_json(const SessionSummary& summary);

// POST /sessions/{id}/pick.
struct PickResponse {
  Vec3 position{};
  std::array<std::int32_t, 2> seed_faces = {-1, -1};
  int hits = 0;
};
nlohmann::json to_json(const PickResponse& pick);

// PUT /sessions/{id}/skeleton: the bound skeleton (positions snapped, seed faces filled).
struct SkeletonResponse {
  SkeletonDoc skeleton;
  Branches branches;
  double build_ms = 0.0;
};
nlohmann::json to_json(const SkeletonResponse& response);

// POST /sessions/{id}/weights; `frame` is the first frame that shows the weights.
struct WeightsResponse {
  double ms = 0, seeds_ms = 0, islands_ms = 0, growth_ms = 0, smoothing_ms = 0;
  std::int64_t islands_removed = 0, nonzeros = 0;
  std::vector<std::string> regionless_joints;
  std::int64_t painted_vertices = 0;  // vertices in painted regions (PUT /regions)
  std::uint32_t edit_seq = 0, frame = 0;
};
nlohmann::json to_json(const WeightsResponse& response);

// GET /sessions/{id}/weights: every joint's weights in compressed rows (offsets #V+1), or with
// ?joint= one joint's weight per vertex (`dense`).
struct WeightsDump {
  std::vector<std::string> joints;
  std::vector<std::int32_t> region, offsets, joint;
  std::vector<double> weight;
};
nlohmann::json to_json(const WeightsDump& dump);
struct JointWeightsDump {
  std::string joint;
  std::vector<double> dense;
};
nlohmann::json to_json(const JointWeightsDump& dump);

// GET /sessions/{id}/pose: the target pose and the solved joint states of the latest frame.
struct PoseResponse {
  std::uint32_t frame = 0, edit_seq = 0;
  PoseDoc pose;
  std::vector<JointStateDoc> joints;
};
nlohmann::json to_json(const PoseResponse& response);

}  // namespace tp::protocol
