// JSON form of the HTTP response bodies (responses.h).
#include "tensepose/protocol/responses.h"

namespace tp::protocol {

nlohmann::json to_json(const SessionSummary& s) {
  return {{"id", s.id},
          {"vertices", s.vertices},
          {"faces", s.faces},
          {"bbox", {{"min", s.bbox.min}, {"max", s.bbox.max}}},
          {"skeleton", s.skeleton},
          {"joints", s.joints},
          {"branches", s.branches},
          {"weights", s.weights},
          {"weights_running", s.weights_running},
          {"frame", s.frame},
          {"edit_seq", s.edit_seq},
          {"clients", s.clients},
          {"quantization", to_json(s.quantization)}};
}

nlohmann::json to_json(const PickResponse& pick) {
  return {{"position", pick.position}, {"seed_faces", pick.seed_faces}, {"hits", pick.hits}};
}

nlohmann::json to_json(const SkeletonResponse& response) {
  return {{"skeleton", to_json(response.skeleton)},
          {"joints", response.skeleton.joints.size()},
          {"segments", response.skeleton.segments.size()},
          {"branches", response.branches},
          {"build_ms", response.build_ms}};
}

nlohmann::json to_json(const WeightsResponse& r) {
  return {{"ms", r.ms},
          {"seeds_ms", r.seeds_ms},
          {"islands_ms", r.islands_ms},
          {"growth_ms", r.growth_ms},
          {"smoothing_ms", r.smoothing_ms},
          {"islands_removed", r.islands_removed},
          {"nonzeros", r.nonzeros},
          {"regionless_joints", r.regionless_joints},
          {"painted_vertices", r.painted_vertices},
          {"edit_seq", r.edit_seq},
          {"frame", r.frame}};
}

nlohmann::json to_json(const WeightsDump& dump) {
  return {{"joints", dump.joints},
          {"region", dump.region},
          {"offsets", dump.offsets},
          {"joint", dump.joint},
          {"weight", dump.weight}};
}

nlohmann::json to_json(const JointWeightsDump& dump) {
  return {{"joint", dump.joint}, {"weights", dump.dense}};
}

nlohmann::json to_json(const PoseResponse& response) {
  return {{"frame", response.frame},
          {"edit_seq", response.edit_seq},
          {"pose", to_json(response.pose)},
          {"joints", to_json(response.joints)}};
}

}  // namespace tp::protocol
