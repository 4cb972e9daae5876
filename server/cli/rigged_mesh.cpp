// Opening a mesh with its skeleton and weights for the subcommands (rigged_mesh.h).
#include "rigged_mesh.h"

#include <cstdio>

#include "tensepose/bridge/painted_regions.h"
#include "tensepose/bridge/skeleton_convert.h"
#include "tensepose/core/mesh_io.h"
#include "tensepose/core/rig.h"
#include "tensepose/core/tgf.h"
#include "tensepose/protocol/skeleton_doc.h"

namespace tp::cli {
namespace {

struct LoadedSkeleton {
  Skeleton skeleton;
  double stiffness = 1.0;
  double gamma = 1.5;
  std::vector<protocol::PaintedRegion> regions;  // a skeleton document's painted regions
};

// A .tgf file, the skin of a skinned .glb (rig.h), or the skeleton JSON document of
// protocol/README.md.
std::optional<LoadedSkeleton> load_skeleton(const std::string& path, const Mesh& mesh,
                                            std::string& error) {
  if (ends_with(path, ".glb")) {
    Result<Skeleton> s = load_rig_skeleton_file(path);
    if (!s) {
      error = s.error().message();
      return std::nullopt;
    }
    LoadedSkeleton out;
    out.skeleton = std::move(s).value();
    return out;
  }
  if (ends_with(path, ".tgf")) {
    Result<Skeleton> s = load_tgf_file(path);
    if (!s) {
      error = path + ": " + s.error().message();
      return std::nullopt;
    }
    LoadedSkeleton out;
    out.skeleton = std::move(s).value();
    return out;
  }
  const std::optional<nlohmann::json> json = read_json_file(path, error);
  if (!json) return std::nullopt;
  protocol::Result<protocol::SkeletonDoc> doc = protocol::skeleton_from_json(*json);
  if (!doc) {
    error = describe(doc.error(), path);
    return std::nullopt;
  }
  protocol::Result<Skeleton> skeleton = bridge::to_core(doc.value(), mesh);
  if (!skeleton) {
    error = describe(skeleton.error(), path);
    return std::nullopt;
  }
  return LoadedSkeleton{std::move(skeleton).value(), doc->stiffness, doc->gamma,
                        std::move(doc->regions)};
}

}  // namespace

std::optional<RiggedMesh> open_rigged_mesh(const CommandLine& p, std::string& error) {
  Result<LoadedMesh> loaded = load_mesh_file(p.mesh);
  if (!loaded) {
    error = loaded.error().message();  // names the file
    return std::nullopt;
  }
  auto sk = p.options.find("--skeleton");
  if (sk == p.options.end()) {
    error = "missing --skeleton";
    return std::nullopt;
  }
  RiggedMesh s;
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
    error = sk->second + ": " + deformer.error().message();
    return std::nullopt;
  }
  s.build_ms = ms_since(t0);
  const auto t1 = Clock::now();
  WeightOptions wo;
  wo.gamma = gamma.value_or(skeleton->gamma);
  // The document's painted regions, as the server's weights take them (Eqn. 3.3 on them).
  auto painted = bridge::painted_from_docs(skeleton->regions, deformer->skeleton(),
                                           s.mesh->num_vertices(), "/regions");
  if (!painted) {
    error = describe(painted.error(), sk->second);
    return std::nullopt;
  }
  wo.region_overrides = std::move(painted.value());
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

nlohmann::json regionless_names(const Deformer& d) {
  nlohmann::json names = nlohmann::json::array();
  for (std::int32_t j : d.weights()->regionless_joints)
    names.push_back(d.skeleton().joints[static_cast<std::size_t>(j)].name);
  return names;
}

}  // namespace tp::cli
