// `tensepose rig`: a pose or pose sequence solved into a skinned, animated GLB (commands.h).
#include <cstdio>
#include <fstream>

#include "command_line.h"
#include "rigged_mesh.h"
#include "tensepose/bridge/pose_convert.h"
#include "tensepose/core/rig.h"
#include "tensepose/protocol/pose_doc.h"

namespace tp::cli {
namespace {

// One pose of a `rig` pose file, at `time` seconds.
struct TimedPose {
  double time = 0;
  Pose pose;
};

// A pose document, or an array of them (an element may be {"time": seconds, "pose": {...}});
// times default to one second apart. Errors name the file and the path in it.
std::optional<std::vector<TimedPose>> read_pose_sequence(const std::string& path,
                                                         const Skeleton& skeleton,
                                                         std::string& error) {
  const std::optional<nlohmann::json> json = read_json_file(path, error);
  if (!json) return std::nullopt;
  const bool sequence = json->is_array();
  const nlohmann::json items = sequence ? *json : nlohmann::json::array({*json});
  if (items.empty()) error = path + ": the pose array is empty";
  std::vector<TimedPose> poses;
  for (std::size_t i = 0; i < items.size() && error.empty(); ++i) {
    const std::string at = sequence ? "/" + std::to_string(i) : "";
    const nlohmann::json& item = items[i];
    const bool timed = item.is_object() && item.contains("time");
    TimedPose timed_pose;
    timed_pose.time = static_cast<double>(i);
    if (timed && (!item["time"].is_number() || !item.contains("pose") || item.size() != 2)) {
      error = path + ": a timed pose is {\"time\": seconds, \"pose\": {...}} (at " + at + ")";
      break;
    }
    if (timed) timed_pose.time = item["time"].get<double>();
    protocol::Result<protocol::PoseDoc> doc = protocol::pose_from_json(timed ? item["pose"] : item);
    if (!doc) {
      protocol::Error e = doc.error();
      e.path = at + (timed ? "/pose" : "") + e.path;
      error = describe(e, path);
      break;
    }
    protocol::Result<PoseEdit> edit = bridge::to_core(doc.value(), skeleton);
    if (!edit) {
      protocol::Error e = edit.error();
      e.path = at + (timed ? "/pose" : "") + e.path;
      error = describe(e, path);
      break;
    }
    // Each pose of the file starts from rest (no solved state): a joint fixed without a
    // position stays at its rest position.
    Result<Pose> pose = Deformer::edited_pose(Pose::all_free(skeleton), edit.value(), skeleton, {});
    if (!pose.is_ok()) {
      error = path + ": pose " + std::to_string(i) + ": " + pose.error().message();
      break;
    }
    timed_pose.pose = std::move(pose).value();
    poses.push_back(std::move(timed_pose));
  }
  if (!error.empty()) return std::nullopt;
  return poses;
}

}  // namespace

int rig(const Args& args) {
  const CommandLine p = parse(args, {"--skeleton", "--pose", "--output", "--gamma", "--stiffness"});
  if (!p.error.empty()) return fail(p.error);
  if (!p.options.count("--pose")) return fail("missing --pose");
  if (!p.options.count("--output")) return fail("missing -o OUT.glb");
  const std::string out_path = p.options.at("--output");
  if (!ends_with(out_path, ".glb")) return fail(out_path + ": a rig is written as .glb");

  std::string error;
  std::optional<RiggedMesh> s = open_rigged_mesh(p, error);
  if (!s) return fail(error);
  Deformer& d = *s->deformer;
  const std::optional<std::vector<TimedPose>> poses =
      read_pose_sequence(p.options.at("--pose"), d.skeleton(), error);
  if (!poses) return fail(error);
  std::vector<RigKeyframe> keyframes;
  for (std::size_t i = 0; i < poses->size(); ++i) {
    if (Status st = d.set_pose((*poses)[i].pose); !st)
      return fail(p.options.at("--pose") + ": pose " + std::to_string(i) + ": " + st.message());
    if (!d.solve().converged) {
      std::fprintf(stderr, "tensepose: warning: the STGM solver did not converge (pose %zu)\n", i);
    }
    keyframes.push_back({(*poses)[i].time, d.joint_frames()});
  }
  Result<RigExport> rig = export_rig(d, keyframes);
  if (!rig) return fail(p.options.at("--pose") + ": " + rig.error().message());
  std::ofstream out(out_path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(rig->glb.data()),
            static_cast<std::streamsize>(rig->glb.size()));
  if (!out) return fail("cannot write " + out_path);
  if (p.stats) {
    const RigExportStats& st = rig->stats;
    const nlohmann::json stats = {{"vertices", st.vertices},
                                  {"joints", d.skeleton().joints.size()},
                                  {"keyframes", keyframes.size()},
                                  {"bytes", rig->glb.size()},
                                  {"weights_ms", s->weights_ms},
                                  {"truncated_vertices", st.truncated_vertices},
                                  {"max_dropped_weight", st.max_dropped_weight},
                                  {"unweighted_vertices", st.unweighted_vertices},
                                  {"extra_segments", st.extra_segments}};
    std::printf("%s\n", stats.dump().c_str());
  }
  return 0;
}

}  // namespace tp::cli
