// read_rig_skeleton: the skeleton of a skinned GLB, see rig.h. The file is first checked as an
// upload is (glb_container.h: chunks, references, accessor bounds, a node forest), then the skin
// is read from the same JSON tree and accessors, node transforms by glb_nodes.h.
#include <Eigen/Geometry>
#include <algorithm>
#include <fstream>
#include <iterator>
#include <limits>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "io/glb_container.h"
#include "io/glb_nodes.h"
#include "io/json_reader.h"
#include "tensepose/core/rig.h"

namespace tp {
namespace {

using detail::JsonValue;

constexpr std::size_t kMaxNameBytes = 64;  // the skeleton document's id limit

// object.extras.tensepose, what export_rig writes there; nullptr when absent.
const JsonValue* tensepose_extras(const JsonValue& object) {
  const JsonValue* extras = object.find("extras");
  return extras == nullptr ? nullptr : extras->find("tensepose");
}

// World matrices of every node (the checked forest: at most 64 levels).
Result<std::vector<Eigen::Matrix4d>> world_matrices(std::span<const JsonValue> nodes,
                                                    const std::vector<std::int64_t>& parent) {
  std::vector<Eigen::Matrix4d> local(nodes.size());
  for (std::size_t n = 0; n < nodes.size(); ++n) {
    Result<Eigen::Matrix4d> m = detail::local_matrix(nodes[n], "GLB node " + std::to_string(n));
    if (!m) return m.error();
    local[n] = *m;
  }
  std::vector<Eigen::Matrix4d> world(nodes.size());
  for (std::size_t n = 0; n < nodes.size(); ++n) {
    world[n] = local[n];
    for (std::int64_t up = parent[n]; up >= 0; up = parent[static_cast<std::size_t>(up)]) {
      world[n] = local[static_cast<std::size_t>(up)] * world[n];
    }
  }
  return world;
}

// The rest world position of each skin joint (rig.h), refined by the exact one export_rig keeps
// in extras where the two agree to float32 precision.
Result<std::vector<Eigen::Vector3d>> rest_positions(const detail::GlbAccessors& accessors,
                                                    const JsonValue& skin,
                                                    const std::vector<std::size_t>& joint_nodes,
                                                    std::span<const JsonValue> nodes,
                                                    const std::vector<Eigen::Matrix4d>& world) {
  Eigen::Matrix4d mesh_world = Eigen::Matrix4d::Identity();
  for (std::size_t n = 0; n < nodes.size(); ++n) {
    const JsonValue* s = nodes[n].find("skin");
    if (s != nullptr && s->integer && *s->integer == 0 && nodes[n].find("mesh") != nullptr) {
      mesh_world = world[n];
      break;
    }
  }
  std::optional<std::vector<float>> ibm;
  if (skin.find("inverseBindMatrices") != nullptr) {
    const Result<std::uint64_t> index =
        detail::size_member(skin, "inverseBindMatrices", "GLB skin 0");
    if (!index) return index.error();
    Result<std::vector<float>> values = accessors.floats(*index);
    if (!values) return values.error();
    if (values->size() < joint_nodes.size() * 16) {
      return parse_error("GLB skin 0 has fewer inverse bind matrices than joints");
    }
    ibm = std::move(values).value();
  }
  std::vector<Eigen::Vector3d> rest;
  for (std::size_t j = 0; j < joint_nodes.size(); ++j) {
    Eigen::Vector3d p = world[joint_nodes[j]].topRightCorner<3, 1>();
    if (ibm) {
      Eigen::Matrix4d m;
      for (int i = 0; i < 16; ++i) m(i % 4, i / 4) = (*ibm)[j * 16 + static_cast<std::size_t>(i)];
      const Eigen::FullPivLU<Eigen::Matrix4d> lu(m);
      if (!lu.isInvertible() || !m.allFinite()) {
        return parse_error("GLB skin 0: the inverse bind matrix of joint " + std::to_string(j) +
                           " is not invertible");
      }
      p = (mesh_world * lu.inverse()).topRightCorner<3, 1>();
    }
    const JsonValue* extras = tensepose_extras(nodes[joint_nodes[j]]);
    if (extras != nullptr) {
      const auto exact = detail::numbers_member(*extras, "rest", 3, "GLB node extras");
      if (exact && *exact) {
        const Eigen::Vector3d e((**exact)[0], (**exact)[1], (**exact)[2]);
        // float32 rounding of the matrix: a few ulps of the position's magnitude
        if ((e - p).norm() <= 1e-5 * (1.0 + e.norm())) p = e;
      }
    }
    rest.push_back(p);
  }
  return rest;
}

double extras_number(const JsonValue* extras, std::string_view key, double fallback) {
  const JsonValue* v = extras == nullptr ? nullptr : extras->find(key);
  return v != nullptr && v->kind == JsonValue::Kind::kNumber ? v->number : fallback;
}

// A segment from each joint to its nearest joint ancestor, then the extra segments export_rig
// keeps in the skin's extras (by joint name; unknown names are skipped).
void link_segments(const std::vector<std::int64_t>& parent,
                   const std::vector<std::int32_t>& skeleton_joint, const JsonValue& skin,
                   Skeleton& skeleton) {
  std::set<std::pair<std::int32_t, std::int32_t>> seen;
  const auto add_segment = [&](std::int32_t a, std::int32_t b) {
    if (a < 0 || b < 0 || a == b || !seen.insert({std::min(a, b), std::max(a, b)}).second) return;
    skeleton.segments.push_back({a, b});
  };
  for (std::size_t n = 0; n < parent.size(); ++n) {
    if (skeleton_joint[n] < 0) continue;
    std::int64_t up = parent[n];
    while (up >= 0 && skeleton_joint[static_cast<std::size_t>(up)] < 0)
      up = parent[static_cast<std::size_t>(up)];
    if (up >= 0) add_segment(skeleton_joint[static_cast<std::size_t>(up)], skeleton_joint[n]);
  }
  if (const JsonValue* extras = tensepose_extras(skin)) {
    const JsonValue* pairs = extras->find("segments");
    for (const JsonValue& pair : pairs != nullptr ? pairs->items : std::vector<JsonValue>()) {
      if (!pair.is_array() || pair.items.size() != 2) continue;
      const std::optional<std::int32_t> a = skeleton.find(pair.items[0].text);
      const std::optional<std::int32_t> b = skeleton.find(pair.items[1].text);
      if (a && b) add_segment(*a, *b);
    }
  }
}

}  // namespace

Result<Skeleton> read_rig_skeleton(std::span<const std::uint8_t> glb) {
  // The skeleton reader decodes no geometry: no face bound applies here.
  const Result<detail::GlbDocument> document =
      detail::read_glb_document(glb, std::numeric_limits<std::int64_t>::max());
  if (!document) return document.error();
  const JsonValue& gltf = document->gltf;
  const Result<std::span<const JsonValue>> skins = detail::array_member(gltf, "skins", "GLB");
  if (!skins) return skins.error();
  if (skins->empty()) return not_found("the GLB has no skin (no skeleton to take)");
  const JsonValue& skin = (*skins)[0];
  const Result<std::span<const JsonValue>> nodes = detail::array_member(gltf, "nodes", "GLB");
  const Result<std::span<const JsonValue>> joints =
      detail::array_member(skin, "joints", "GLB skin 0");
  if (!nodes) return nodes.error();
  if (!joints) return joints.error();

  std::vector<std::int64_t> parent(nodes->size(), -1);
  for (std::size_t n = 0; n < nodes->size(); ++n) {
    const JsonValue* children = (*nodes)[n].find("children");
    if (children == nullptr) continue;
    for (const JsonValue& c : children->items)
      parent[static_cast<std::size_t>(*c.integer)] = static_cast<std::int64_t>(n);
  }
  std::vector<std::size_t> joint_nodes;
  std::vector<std::int64_t> joint_of_node(nodes->size(), -1);
  for (const JsonValue& j : *joints) {
    if (!j.integer || *j.integer < 0 || static_cast<std::size_t>(*j.integer) >= nodes->size() ||
        joint_of_node[static_cast<std::size_t>(*j.integer)] >= 0) {
      return parse_error("GLB skin 0 names a missing or repeated joint node");
    }
    joint_of_node[static_cast<std::size_t>(*j.integer)] =
        static_cast<std::int64_t>(joint_nodes.size());
    joint_nodes.push_back(static_cast<std::size_t>(*j.integer));
  }
  if (joint_nodes.empty()) return parse_error("GLB skin 0 has no joints");
  const Result<std::vector<Eigen::Matrix4d>> world = world_matrices(*nodes, parent);
  if (!world) return world.error();
  const Result<std::vector<Eigen::Vector3d>> rest =
      rest_positions(document->accessors, skin, joint_nodes, *nodes, *world);
  if (!rest) return rest.error();

  // Skin joints become skeleton joints, but for export_rig's root.
  Skeleton skeleton;
  std::vector<std::int32_t> skeleton_joint(nodes->size(), -1);
  std::set<std::string> names;
  for (std::size_t j = 0; j < joint_nodes.size(); ++j) {
    const JsonValue& node = (*nodes)[joint_nodes[j]];
    const JsonValue* extras = tensepose_extras(node);
    const JsonValue* role = extras == nullptr ? nullptr : extras->find("role");
    if (role != nullptr && role->text == "root") continue;
    const JsonValue* name = node.find("name");
    std::string id = name != nullptr && name->kind == JsonValue::Kind::kString &&
                             !name->text.empty() && name->text.size() <= kMaxNameBytes
                         ? name->text
                         : "joint" + std::to_string(j);
    if (names.count(id)) id = id.substr(0, kMaxNameBytes - 8) + "_" + std::to_string(j);
    names.insert(id);
    skeleton_joint[joint_nodes[j]] = static_cast<std::int32_t>(skeleton.joints.size());
    Joint joint;
    joint.name = id;
    joint.rest_position = (*rest)[j];
    joint.alpha = extras_number(extras, "alpha", 1.0);
    joint.beta = extras_number(extras, "beta", 1.0);
    skeleton.joints.push_back(std::move(joint));
  }
  if (skeleton.joints.empty()) return parse_error("GLB skin 0 has no joints");
  link_segments(parent, skeleton_joint, skin, skeleton);
  if (Status s = validate_skeleton(skeleton); !s) return s;
  return skeleton;
}

Result<Skeleton> load_rig_skeleton_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return not_found("cannot open '" + path + "'");
  const std::vector<std::uint8_t> bytes{std::istreambuf_iterator<char>(in),
                                        std::istreambuf_iterator<char>()};
  Result<Skeleton> skeleton = read_rig_skeleton(bytes);
  if (!skeleton) return Status(skeleton.error().code(), path + ": " + skeleton.error().message());
  return skeleton;
}

}  // namespace tp
