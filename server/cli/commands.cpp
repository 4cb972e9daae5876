// The subcommands of `tensepose` (see commands.h).
#include "commands.h"

#include <chrono>
#include <cstdio>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "tensepose/bridge/error_convert.h"
#include "tensepose/bridge/load_report_json.h"
#include "tensepose/bridge/pose_convert.h"
#include "tensepose/bridge/skeleton_convert.h"
#include "tensepose/core/deformer.h"
#include "tensepose/core/mesh_io.h"
#include "tensepose/core/rig.h"
#include "tensepose/core/tgf.h"
#include "tensepose/protocol/pose_doc.h"
#include "tensepose/protocol/skeleton_doc.h"

namespace tp::cli {
namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

int fail(const std::string& message) {
  std::fprintf(stderr, "tensepose: %s\n", message.c_str());
  return 1;
}

// One positional argument (the mesh) and --name value options; --stats is a flag.
struct Parsed {
  std::string mesh;
  std::map<std::string, std::string> options;
  bool stats = false;
  std::string error;
};

Parsed parse(const Args& args, std::initializer_list<const char*> allowed) {
  Parsed p;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "--stats") {
      p.stats = true;
    } else if (a.rfind("-", 0) == 0) {
      const std::string name = a == "-o" ? "--output" : a;
      bool known = false;
      for (const char* k : allowed) known = known || name == k;
      if (!known) {
        p.error = "unknown option " + a;
        return p;
      }
      if (i + 1 >= args.size()) {
        p.error = "option " + a + " needs a value";
        return p;
      }
      p.options[name] = args[++i];
    } else if (p.mesh.empty()) {
      p.mesh = a;
    } else {
      p.error = "unexpected argument " + a;
      return p;
    }
  }
  if (p.mesh.empty()) p.error = "missing MESH argument";
  return p;
}

std::optional<double> number(const Parsed& p, const std::string& name, std::string& error) {
  auto it = p.options.find(name);
  if (it == p.options.end()) return std::nullopt;
  try {
    std::size_t used = 0;
    const double v = std::stod(it->second, &used);
    if (used == it->second.size() && std::isfinite(v)) return v;
  } catch (const std::exception&) {
  }
  error = name + " expects a number, got '" + it->second + "'";
  return std::nullopt;
}

std::optional<std::string> read_file(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) return std::nullopt;
  std::ostringstream text;
  text << file.rdbuf();
  return text.str();
}

std::string describe(const protocol::Error& e, const std::string& file) {
  return file + ": " + e.message + (e.path.empty() ? "" : " (at " + e.path + ")");
}

// The JSON document in a file; on failure `error` names the file (and the path in it).
std::optional<nlohmann::json> read_json_file(const std::string& path, std::string& error) {
  const std::optional<std::string> text = read_file(path);
  if (!text) {
    error = "cannot read " + path;
    return std::nullopt;
  }
  protocol::Parsed<nlohmann::json> json = protocol::parse_json(*text);
  if (!json) {
    error = describe(json.error(), path);
    return std::nullopt;
  }
  return std::move(json).value();
}

struct LoadedSkeleton {
  Skeleton skeleton;
  double stiffness = 1.0;
  double gamma = 1.5;
};

bool ends_with(const std::string& path, const char* suffix) {
  const std::size_t n = std::char_traits<char>::length(suffix);
  return path.size() > n && path.compare(path.size() - n, n, suffix) == 0;
}

// A .tgf file, the skin of a skinned .glb (rig.h), or the skeleton JSON document of
// protocol/README.md.
std::optional<LoadedSkeleton> load_skeleton(const std::string& path, const Mesh& mesh,
                                            std::string& error) {
  if (ends_with(path, ".glb")) {
    Result<Skeleton> s = load_rig_skeleton_file(path);
    if (!s) {
      error = s.status().message();
      return std::nullopt;
    }
    return LoadedSkeleton{std::move(s).value()};
  }
  if (ends_with(path, ".tgf")) {
    Result<Skeleton> s = load_tgf_file(path);
    if (!s) {
      error = path + ": " + s.status().message();
      return std::nullopt;
    }
    return LoadedSkeleton{std::move(s).value()};
  }
  const std::optional<nlohmann::json> json = read_json_file(path, error);
  if (!json) return std::nullopt;
  protocol::Parsed<protocol::SkeletonDoc> doc = protocol::skeleton_from_json(*json);
  if (!doc) {
    error = describe(doc.error(), path);
    return std::nullopt;
  }
  protocol::Parsed<Skeleton> skeleton = bridge::to_core(doc.value(), mesh);
  if (!skeleton) {
    error = describe(skeleton.error(), path);
    return std::nullopt;
  }
  return LoadedSkeleton{std::move(skeleton).value(), doc->stiffness, doc->gamma};
}

// Mesh + skeleton + weights, shared by `deform` and `weights`.
struct Session {
  std::shared_ptr<const Mesh> mesh;
  std::optional<Deformer> deformer;
  double weights_ms = 0, build_ms = 0;
};

std::optional<Session> open_session(const Parsed& p, std::string& error) {
  Result<LoadedMesh> loaded = load_mesh_file(p.mesh);
  if (!loaded) {
    error = p.mesh + ": " + loaded.status().message();
    return std::nullopt;
  }
  auto sk = p.options.find("--skeleton");
  if (sk == p.options.end()) {
    error = "missing --skeleton";
    return std::nullopt;
  }
  Session s;
  s.mesh = std::make_shared<const Mesh>(std::move(loaded->mesh));
  std::optional<LoadedSkeleton> skeleton = load_skeleton(sk->second, *s.mesh, error);
  if (!skeleton) return std::nullopt;
  const std::optional<double> gamma = number(p, "--gamma", error);
  const std::optional<double> stiffness = number(p, "--stiffness", error);
  if (!error.empty()) return std::nullopt;

  const auto t0 = Clock::now();
  DeformerOptions options;
  options.stiffness = stiffness.value_or(skeleton->stiffness);
  if (auto blend = p.options.find("--blend"); blend != p.options.end()) {
    if (blend->second != "linear" && blend->second != "dq") {
      error = "--blend expects linear or dq";
      return std::nullopt;
    }
    options.blend = blend->second == "dq" ? BlendMode::kDualQuaternion : BlendMode::kLinear;
  }
  auto topology = std::make_shared<const MeshTopology>(build_topology(*s.mesh));
  Result<Deformer> deformer =
      Deformer::create(s.mesh, topology, std::move(skeleton->skeleton), options);
  if (!deformer) {
    error = sk->second + ": " + deformer.status().message();
    return std::nullopt;
  }
  s.build_ms = ms_since(t0);
  const auto t1 = Clock::now();
  WeightOptions wo;
  wo.gamma = gamma.value_or(skeleton->gamma);
  if (auto smoothing = p.options.find("--smoothing"); smoothing != p.options.end()) {
    if (smoothing->second != "per-joint" && smoothing->second != "global") {
      error = "--smoothing expects per-joint or global";
      return std::nullopt;
    }
    wo.per_joint_radius = smoothing->second == "per-joint";
  }
  if (Status st = deformer->compute_weights(wo); !st) {
    error = "weights: " + st.message();
    return std::nullopt;
  }
  s.weights_ms = ms_since(t1);
  s.deformer = std::move(deformer).value();
  for (std::int32_t j : s.deformer->weights()->regionless_joints) {
    std::fprintf(stderr, "tensepose: warning: joint \"%s\" owns no region and gets no weight\n",
                 s.deformer->skeleton().joints[static_cast<std::size_t>(j)].name.c_str());
  }
  return s;
}

// Names of the joints whose region is empty (weights.h, WeightResult::regionless_joints).
nlohmann::json regionless_names(const Deformer& d) {
  nlohmann::json names = nlohmann::json::array();
  for (std::int32_t j : d.weights()->regionless_joints)
    names.push_back(d.skeleton().joints[static_cast<std::size_t>(j)].name);
  return names;
}

// The solved joint transforms, for other tools to apply the same pose: each maps a rest point x
// to position + rotation * (x - rest_position) (rotation [x,y,z,w], as in pose documents).
nlohmann::json joints_json(const Deformer& d) {
  nlohmann::json joints = nlohmann::json::array();
  for (std::size_t j = 0; j < d.skeleton().joints.size(); ++j) {
    const JointState st = d.joint_state(static_cast<std::int32_t>(j));
    const Eigen::Vector3d& rest = d.skeleton().joints[j].rest_position;
    joints.push_back(
        {{"name", d.skeleton().joints[j].name},
         {"rest_position", {rest.x(), rest.y(), rest.z()}},
         {"position", {st.position.x(), st.position.y(), st.position.z()}},
         {"rotation", {st.rotation.x(), st.rotation.y(), st.rotation.z(), st.rotation.w()}},
         {"fixed", st.fixed}});
  }
  return {{"joints", joints}};
}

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
    protocol::Parsed<protocol::PoseDoc> doc = protocol::pose_from_json(timed ? item["pose"] : item);
    if (!doc) {
      protocol::Error e = doc.error();
      e.path = at + (timed ? "/pose" : "") + e.path;
      error = describe(e, path);
      break;
    }
    protocol::Parsed<Pose> pose = bridge::to_core(doc.value(), skeleton, Pose::all_free(skeleton));
    if (!pose) {
      protocol::Error e = pose.error();
      e.path = at + (timed ? "/pose" : "") + e.path;
      error = describe(e, path);
      break;
    }
    timed_pose.pose = std::move(pose).value();
    poses.push_back(std::move(timed_pose));
  }
  if (!error.empty()) return std::nullopt;
  return poses;
}

}  // namespace

int deform(const Args& args) {
  const Parsed p = parse(args, {"--skeleton", "--pose", "--output", "--gamma", "--stiffness",
                                "--blend", "--smoothing", "--joints-out"});
  if (!p.error.empty()) return fail(p.error);
  if (!p.options.count("--pose")) return fail("missing --pose");
  if (!p.options.count("--output")) return fail("missing -o OUT");
  const std::string out_path = p.options.at("--output");
  if (Result<MeshFormat> f = mesh_format_from_path(out_path); !f)
    return fail(out_path + ": " + f.status().message());

  std::string error;
  std::optional<Session> s = open_session(p, error);
  if (!s) return fail(error);
  Deformer& d = *s->deformer;

  const std::string pose_path = p.options.at("--pose");
  const std::optional<nlohmann::json> json = read_json_file(pose_path, error);
  if (!json) return fail(error);
  protocol::Parsed<protocol::PoseDoc> doc = protocol::pose_from_json(*json);
  if (!doc) return fail(describe(doc.error(), pose_path));
  protocol::Parsed<Pose> pose =
      bridge::to_core(doc.value(), d.skeleton(), Pose::all_free(d.skeleton()));
  if (!pose) return fail(describe(pose.error(), pose_path));
  if (Status st = d.set_pose(pose.value()); !st) return fail(pose_path + ": " + st.message());

  const StgmSolveReport report = d.solve();
  const auto t0 = Clock::now();
  Positions deformed;
  d.deform(deformed);
  const double blend_ms = ms_since(t0);
  std::ofstream joints_out;
  if (auto j = p.options.find("--joints-out"); j != p.options.end()) {
    joints_out.open(j->second);
    if (!joints_out) return fail("cannot write " + j->second);
  }
  if (Status st = save_mesh_file(out_path, d.mesh(), deformed); !st)
    return fail(out_path + ": " + st.message());
  if (joints_out.is_open()) {
    joints_out << joints_json(d).dump(2) << '\n';
    if (!joints_out) return fail("error writing " + p.options.at("--joints-out"));
  }
  if (!report.converged)
    std::fprintf(stderr, "tensepose: warning: the STGM solver did not converge\n");
  if (p.stats) {
    const nlohmann::json stats = {{"vertices", d.mesh().num_vertices()},
                                  {"faces", d.mesh().num_faces()},
                                  {"weights_ms", s->weights_ms},
                                  {"build_ms", s->build_ms},
                                  {"solve_ms", report.solve_ms},
                                  {"blend_ms", blend_ms},
                                  {"solver_iterations", report.iterations},
                                  {"solver_substeps", report.substeps},
                                  {"residual", report.residual},
                                  {"converged", report.converged},
                                  {"regionless_joints", regionless_names(d)}};
    std::printf("%s\n", stats.dump().c_str());
  }
  return 0;
}

int weights(const Args& args) {
  const Parsed p = parse(args, {"--skeleton", "--output", "--gamma", "--smoothing"});
  if (!p.error.empty()) return fail(p.error);
  if (!p.options.count("--output")) return fail("missing -o W.csv");
  std::string error;
  std::optional<Session> s = open_session(p, error);
  if (!s) return fail(error);
  const std::string out_path = p.options.at("--output");
  std::ofstream out(out_path);
  if (!out) return fail("cannot write " + out_path);
  const SkinWeights& w = s->deformer->weights()->weights;
  const Skeleton& skeleton = s->deformer->skeleton();
  out << "vertex,joint,weight\n";
  char number_text[32];
  for (std::size_t v = 0; v + 1 < w.offsets.size(); ++v) {
    for (auto e = static_cast<std::size_t>(w.offsets[v]);
         e < static_cast<std::size_t>(w.offsets[v + 1]); ++e) {
      std::snprintf(number_text, sizeof number_text, "%.9g", w.weight[e]);
      out << v << ',' << skeleton.joints[static_cast<std::size_t>(w.joint[e])].name << ','
          << number_text << '\n';
    }
  }
  if (!out) return fail("error writing " + out_path);
  if (p.stats) {
    const nlohmann::json stats = {{"vertices", s->deformer->mesh().num_vertices()},
                                  {"faces", s->deformer->mesh().num_faces()},
                                  {"weights_ms", s->weights_ms},
                                  {"nonzeros", w.nonzeros()},
                                  {"regionless_joints", regionless_names(*s->deformer)}};
    std::printf("%s\n", stats.dump().c_str());
  }
  return 0;
}

int info(const Args& args) {
  const Parsed p = parse(args, {});
  if (!p.error.empty()) return fail(p.error);
  Result<LoadedMesh> loaded = load_mesh_file(p.mesh);
  if (!loaded) return fail(p.mesh + ": " + loaded.status().message());
  const Mesh& mesh = loaded->mesh;
  const MeshTopology topology = build_topology(mesh);
  const BoundingBox box = bounding_box(mesh);
  const LoadReport& r = loaded->report;
  const nlohmann::json report = {{"file", p.mesh},
                                 {"vertices", mesh.num_vertices()},
                                 {"faces", mesh.num_faces()},
                                 {"bbox",
                                  {{"min", {box.min.x(), box.min.y(), box.min.z()}},
                                   {"max", {box.max.x(), box.max.y(), box.max.z()}}}},
                                 {"diagonal", box.diagonal()},
                                 {"components", topology.num_components},
                                 {"boundary_edges", topology.boundary_edges},
                                 {"mean_edge_length", topology.mean_edge_length},
                                 {"area", topology.total_area},
                                 {"load_report", bridge::to_json(r)}};
  std::printf("%s\n", report.dump(2).c_str());
  return 0;
}

int rig(const Args& args) {
  const Parsed p = parse(args, {"--skeleton", "--pose", "--output", "--gamma", "--stiffness"});
  if (!p.error.empty()) return fail(p.error);
  if (!p.options.count("--pose")) return fail("missing --pose");
  if (!p.options.count("--output")) return fail("missing -o OUT.glb");
  const std::string out_path = p.options.at("--output");
  if (!ends_with(out_path, ".glb")) return fail(out_path + ": a rig is written as .glb");

  std::string error;
  std::optional<Session> s = open_session(p, error);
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
  if (!rig) return fail(p.options.at("--pose") + ": " + rig.status().message());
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
