// export_rig: the skinned GLB of rig.h. The JSON chunk is written as text here (core has no JSON
// library): numbers with 17 significant digits for doubles and 9 for float32 values (both round
// trip exactly), strings escaped as RFC 8259 requires.
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

#include "deform/rig_tree.h"
#include "tensepose/core/rig.h"

namespace tp {
namespace {

constexpr int kInfluences = 4;  // JOINTS_0 / WEIGHTS_0 hold four per vertex
constexpr int kFloat = 5126, kUnsignedShort = 5123, kUnsignedInt = 5125;
constexpr int kArrayBuffer = 34962, kElementArrayBuffer = 34963;

std::string number(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.17g", value);
  return text;
}
std::string number(float value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.9g", static_cast<double>(value));
  return text;
}

std::string quoted(std::string_view text) {
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char escape[8];
      std::snprintf(escape, sizeof escape, "\\u%04x", static_cast<unsigned>(c));
      out += escape;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

template <typename T>
std::string list(const T& values) {
  std::string out = "[";
  for (const auto& v : values) out += (out.size() > 1 ? "," : "") + number(v);
  return out + "]";
}

std::string joined(const std::vector<std::string>& items) {
  std::string out = "[";
  for (const std::string& item : items) out += (out.size() > 1 ? "," : "") + item;
  return out + "]";
}

// The BIN chunk and the bufferViews and accessors that describe it.
class Binary {
 public:
  // A tightly packed accessor of `count` elements of `type` over `data`; returns its index.
  template <typename T>
  int add(const std::vector<T>& data, int component_type, std::size_t count, const char* type,
          int target, const std::string& bounds = "") {
    const std::size_t offset = bin_.size();
    bin_.resize(offset + data.size() * sizeof(T));
    std::memcpy(bin_.data() + offset, data.data(), data.size() * sizeof(T));
    bin_.resize((bin_.size() + 3) / 4 * 4, 0);  // the next view starts 4-aligned
    views_.push_back("{\"buffer\":0,\"byteOffset\":" + std::to_string(offset) +
                     ",\"byteLength\":" + std::to_string(data.size() * sizeof(T)) +
                     (target != 0 ? ",\"target\":" + std::to_string(target) : "") + "}");
    accessors_.push_back("{\"bufferView\":" + std::to_string(views_.size() - 1) +
                         ",\"componentType\":" + std::to_string(component_type) + ",\"count\":" +
                         std::to_string(count) + ",\"type\":\"" + type + "\"" + bounds + "}");
    return static_cast<int>(accessors_.size() - 1);
  }

  const std::vector<std::uint8_t>& bin() const { return bin_; }
  const std::vector<std::string>& views() const { return views_; }
  const std::vector<std::string>& accessors() const { return accessors_; }

 private:
  std::vector<std::uint8_t> bin_;
  std::vector<std::string> views_, accessors_;
};

// ",\"min\":[...],\"max\":[...]" of float data with `width` components per element.
std::string bounds(const std::vector<float>& data, std::size_t width) {
  std::vector<float> lo(width, INFINITY), hi(width, -INFINITY);
  for (std::size_t i = 0; i < data.size(); ++i) {
    lo[i % width] = std::min(lo[i % width], data[i]);
    hi[i % width] = std::max(hi[i % width], data[i]);
  }
  return ",\"min\":" + list(lo) + ",\"max\":" + list(hi);
}

// A joint node's local transform: parent world^-1 * world for rigid frames.
struct LocalTrs {
  Eigen::Vector3d translation;
  Eigen::Quaterniond rotation;
};
LocalTrs local_trs(const JointFrame& parent, const JointFrame& world) {
  const Eigen::Matrix3d r = parent.axes.transpose() * world.axes;
  return {parent.axes.transpose() * (world.origin - parent.origin),
          Eigen::Quaterniond(r).normalized()};
}

// The per-frame checks of export_rig.
Status check_frames(const std::vector<JointFrame>& frames, std::size_t joints, const char* what) {
  if (frames.size() != joints) {
    return invalid_argument(std::string(what) + " has " + std::to_string(frames.size()) +
                            " frames for " + std::to_string(joints) + " joints");
  }
  for (const JointFrame& f : frames) {
    if (!f.origin.allFinite() || !f.axes.allFinite())
      return invalid_argument(std::string(what) + " has a non-finite frame");
  }
  return Status::ok();
}

Status check_input(const RigInput& in, std::span<const RigKeyframe> keyframes) {
  if (in.mesh == nullptr || in.skeleton == nullptr || in.weights == nullptr)
    return invalid_argument("the rig needs a mesh, a skeleton and weights");
  const std::size_t joints = in.skeleton->joints.size();
  const SkinWeights& w = *in.weights;
  if (joints == 0 || joints + 1 > 65535)
    return invalid_argument("a rig has 1 to 65534 joints, not " + std::to_string(joints));
  if (w.offsets.size() != static_cast<std::size_t>(in.mesh->num_vertices()) + 1 ||
      w.joint.size() != w.weight.size() ||
      static_cast<std::size_t>(w.offsets.back()) != w.joint.size())
    return invalid_argument("the weights do not match the mesh");
  for (const std::int32_t j : w.joint) {
    if (j < 0 || static_cast<std::size_t>(j) >= joints)
      return invalid_argument("the weights name a joint that does not exist");
  }
  if (Status s = check_frames(in.rest_frames, joints, "the rest pose"); !s) return s;
  if (keyframes.empty()) return invalid_argument("the rig needs at least one pose");
  for (std::size_t k = 0; k < keyframes.size(); ++k) {
    const std::string what = "pose " + std::to_string(k);
    if (Status s = check_frames(keyframes[k].frames, joints, what.c_str()); !s) return s;
    const double t = keyframes[k].time;
    if (!std::isfinite(t) || t < 0 || (k > 0 && !(t > keyframes[k - 1].time)))
      return invalid_argument(what + ": times must be >= 0 and strictly increasing");
  }
  return Status::ok();
}

// JOINTS_0 and WEIGHTS_0: the kInfluences largest weights of each vertex, renormalised; a vertex
// without weights goes to the root joint `root` with weight 1.
void influences(const SkinWeights& w, std::uint16_t root, std::vector<std::uint16_t>& joints,
                std::vector<float>& weights, RigExportStats& stats) {
  const std::size_t n = w.offsets.size() - 1;
  joints.assign(n * kInfluences, 0);
  weights.assign(n * kInfluences, 0.0f);
  std::vector<std::pair<double, std::int32_t>> entries;
  for (std::size_t v = 0; v < n; ++v) {
    entries.clear();
    for (auto e = static_cast<std::size_t>(w.offsets[v]);
         e < static_cast<std::size_t>(w.offsets[v + 1]); ++e) {
      if (w.weight[e] > 0) entries.emplace_back(w.weight[e], w.joint[e]);
    }
    std::sort(entries.begin(), entries.end(), [](const auto& a, const auto& b) {
      return a.first > b.first || (a.first == b.first && a.second < b.second);
    });
    if (entries.empty()) {
      joints[v * kInfluences] = root;
      weights[v * kInfluences] = 1.0f;
      ++stats.unweighted_vertices;
      continue;
    }
    const std::size_t kept = std::min<std::size_t>(entries.size(), kInfluences);
    double total = 0, sum_kept = 0;
    for (std::size_t i = 0; i < entries.size(); ++i) {
      total += entries[i].first;
      if (i < kept) sum_kept += entries[i].first;
    }
    if (entries.size() > kept) {
      ++stats.truncated_vertices;
      stats.max_dropped_weight = std::max(stats.max_dropped_weight, (total - sum_kept) / total);
    }
    double rest = 1.0;  // the first weight takes the float rounding of the others
    for (std::size_t i = kept; i-- > 1;) {
      joints[v * kInfluences + i] = static_cast<std::uint16_t>(entries[i].second);
      weights[v * kInfluences + i] = static_cast<float>(entries[i].first / sum_kept);
      rest -= static_cast<double>(weights[v * kInfluences + i]);
    }
    joints[v * kInfluences] = static_cast<std::uint16_t>(entries[0].second);
    weights[v * kInfluences] = static_cast<float>(rest);
  }
}

// Node 0 is the mesh, node 1 the root, node 2 + k joint k.
std::string node_of(std::size_t joint) { return std::to_string(joint + 2); }

// Joint j's local transform in a keyframe: parent world^-1 * world, the root's world the identity.
LocalTrs joint_local(const detail::JointTree& tree, const RigKeyframe& key, std::size_t j) {
  const std::int32_t p = tree.parent[j];
  return local_trs(p < 0 ? JointFrame{} : key.frames[static_cast<std::size_t>(p)], key.frames[j]);
}

std::string float_list(const Eigen::Vector3d& v) {
  return list(std::array<float, 3>{static_cast<float>(v.x()), static_cast<float>(v.y()),
                                   static_cast<float>(v.z())});
}

// The mesh node, the root node and one node per joint, posed as `key`.
std::vector<std::string> nodes_json(const Skeleton& skeleton, const detail::JointTree& tree,
                                    const RigKeyframe& key) {
  std::vector<std::string> root_children;
  for (const std::int32_t r : tree.roots)
    root_children.push_back(node_of(static_cast<std::size_t>(r)));
  std::vector<std::string> nodes = {
      "{\"name\":\"tensepose mesh\",\"mesh\":0,\"skin\":0}",
      "{\"name\":\"tensepose root\",\"children\":" + joined(root_children) +
          ",\"extras\":{\"tensepose\":{\"role\":\"root\"}}}"};
  for (std::size_t j = 0; j < skeleton.joints.size(); ++j) {
    const Joint& joint = skeleton.joints[j];
    const LocalTrs trs = joint_local(tree, key, j);
    const Eigen::Vector4d q = trs.rotation.coeffs();  // x, y, z, w: glTF's order
    std::string node =
        "{\"name\":" + quoted(joint.name) + ",\"translation\":" + float_list(trs.translation) +
        ",\"rotation\":" +
        list(std::array<float, 4>{static_cast<float>(q.x()), static_cast<float>(q.y()),
                                  static_cast<float>(q.z()), static_cast<float>(q.w())});
    if (!tree.children[j].empty()) {
      std::vector<std::string> children;
      for (const std::int32_t c : tree.children[j])
        children.push_back(node_of(static_cast<std::size_t>(c)));
      node += ",\"children\":" + joined(children);
    }
    node += ",\"extras\":{\"tensepose\":{\"alpha\":" + number(joint.alpha) +
            ",\"beta\":" + number(joint.beta) + ",\"rest\":" +
            list(std::array<double, 3>{joint.rest_position.x(), joint.rest_position.y(),
                                       joint.rest_position.z()}) +
            "}}}";
    nodes.push_back(std::move(node));
  }
  return nodes;
}

std::string skin_json(const Skeleton& skeleton, const detail::JointTree& tree, int ibm_accessor) {
  std::vector<std::string> skin_joints;
  for (std::size_t j = 0; j < skeleton.joints.size(); ++j) skin_joints.push_back(node_of(j));
  skin_joints.push_back("1");
  std::string skin =
      "{\"name\":\"tensepose skeleton\",\"inverseBindMatrices\":" + std::to_string(ibm_accessor) +
      ",\"skeleton\":1,\"joints\":" + joined(skin_joints);
  if (!tree.extra_segments.empty()) {
    std::vector<std::string> pairs;
    for (const Segment& s : tree.extra_segments) {
      pairs.push_back("[" + quoted(skeleton.joints[static_cast<std::size_t>(s.a)].name) + "," +
                      quoted(skeleton.joints[static_cast<std::size_t>(s.b)].name) + "]");
    }
    skin += ",\"extras\":{\"tensepose\":{\"segments\":" + joined(pairs) + "}}";
  }
  return skin + "}";
}

// Inverse bind matrices F_k^-1 = [R^T | -R^T p] (column-major), then the root's identity.
std::vector<float> inverse_bind_matrices(const std::vector<JointFrame>& rest_frames) {
  std::vector<float> ibm;
  for (const JointFrame& f : rest_frames) {
    Eigen::Matrix4d inverse = Eigen::Matrix4d::Identity();
    inverse.topLeftCorner<3, 3>() = f.axes.transpose();
    inverse.topRightCorner<3, 1>() = -f.axes.transpose() * f.origin;
    for (int i = 0; i < 16; ++i) ibm.push_back(static_cast<float>(inverse(i % 4, i / 4)));
  }
  for (int i = 0; i < 16; ++i) ibm.push_back(i % 5 == 0 ? 1.0f : 0.0f);
  return ibm;
}

// ",\"animations\":[...]": one LINEAR translation and rotation channel per joint, one key per
// pose; empty for a single pose.
std::string animation_json(const detail::JointTree& tree, std::span<const RigKeyframe> keyframes,
                           Binary& bin) {
  if (keyframes.size() < 2) return "";
  std::vector<float> times;
  for (const RigKeyframe& key : keyframes) times.push_back(static_cast<float>(key.time));
  const int time_accessor = bin.add(times, kFloat, times.size(), "SCALAR", 0, bounds(times, 1));
  std::vector<std::string> samplers, channels;
  for (std::size_t j = 0; j < tree.parent.size(); ++j) {
    std::vector<float> translation, rotation;
    Eigen::Vector4d previous = Eigen::Vector4d::Zero();
    for (const RigKeyframe& key : keyframes) {
      const LocalTrs trs = joint_local(tree, key, j);
      Eigen::Vector4d q = trs.rotation.coeffs();
      if (q.dot(previous) < 0) q = -q;  // the short way from the previous key
      previous = q;
      for (int c = 0; c < 3; ++c) translation.push_back(static_cast<float>(trs.translation[c]));
      for (int c = 0; c < 4; ++c) rotation.push_back(static_cast<float>(q[c]));
    }
    const std::pair<const char*, int> outputs[] = {
        {"translation", bin.add(translation, kFloat, keyframes.size(), "VEC3", 0)},
        {"rotation", bin.add(rotation, kFloat, keyframes.size(), "VEC4", 0)}};
    for (const auto& [path, accessor] : outputs) {
      channels.push_back("{\"sampler\":" + std::to_string(samplers.size()) +
                         ",\"target\":{\"node\":" + node_of(j) + ",\"path\":\"" + path + "\"}}");
      samplers.push_back("{\"input\":" + std::to_string(time_accessor) + ",\"output\":" +
                         std::to_string(accessor) + ",\"interpolation\":\"LINEAR\"}");
    }
  }
  return ",\"animations\":[{\"name\":\"tensepose poses\",\"samplers\":" + joined(samplers) +
         ",\"channels\":" + joined(channels) + "}]";
}

// GLB: the 12-byte header, the JSON chunk (space padded), the BIN chunk (glTF 2.0 section 4.4).
std::vector<std::uint8_t> glb_bytes(std::string json, const std::vector<std::uint8_t>& bin) {
  json.resize((json.size() + 3) / 4 * 4, ' ');
  std::vector<std::uint8_t> glb;
  const auto u32 = [&glb](std::size_t value) {
    for (int b = 0; b < 4; ++b) glb.push_back(static_cast<std::uint8_t>(value >> (8 * b)));
  };
  glb.insert(glb.end(), {'g', 'l', 'T', 'F'});
  u32(2);
  u32(12 + 8 + json.size() + 8 + bin.size());
  u32(json.size());
  glb.insert(glb.end(), {'J', 'S', 'O', 'N'});
  glb.insert(glb.end(), json.begin(), json.end());
  u32(bin.size());
  glb.insert(glb.end(), {'B', 'I', 'N', '\0'});
  glb.insert(glb.end(), bin.begin(), bin.end());
  return glb;
}

}  // namespace

Result<RigExport> export_rig(const Deformer& deformer, std::span<const RigKeyframe> keyframes) {
  if (!deformer.has_weights()) return invalid_argument("the rig needs weights: compute them first");
  RigInput input;
  input.mesh = &deformer.mesh();
  input.skeleton = &deformer.skeleton();
  input.weights = &deformer.weights()->weights;
  input.rest_frames = deformer.rest_frames();
  return export_rig(input, keyframes);
}

Result<RigExport> export_rig(const RigInput& in, std::span<const RigKeyframe> keyframes) {
  if (Status s = check_input(in, keyframes); !s) return s;
  const Skeleton& skeleton = *in.skeleton;
  const Mesh& mesh = *in.mesh;
  const detail::JointTree tree = detail::spanning_tree(skeleton);
  RigExport out;
  out.stats.vertices = mesh.num_vertices();
  out.stats.extra_segments = static_cast<std::int64_t>(tree.extra_segments.size());

  Binary bin;
  const auto vertices = static_cast<std::size_t>(mesh.num_vertices());
  std::vector<float> positions;
  positions.reserve(vertices * 3);
  for (std::size_t v = 0; v < vertices; ++v) {
    for (int c = 0; c < 3; ++c)
      positions.push_back(static_cast<float>(mesh.positions(static_cast<Eigen::Index>(v), c)));
  }
  const int position_accessor =
      bin.add(positions, kFloat, vertices, "VEC3", kArrayBuffer, bounds(positions, 3));
  std::vector<std::uint16_t> joints;
  std::vector<float> weights;
  influences(*in.weights, static_cast<std::uint16_t>(skeleton.joints.size()), joints, weights,
             out.stats);
  const int joints_accessor = bin.add(joints, kUnsignedShort, vertices, "VEC4", kArrayBuffer);
  const int weights_accessor = bin.add(weights, kFloat, vertices, "VEC4", kArrayBuffer);
  std::vector<std::uint32_t> indices;
  indices.reserve(static_cast<std::size_t>(mesh.faces.size()));
  for (Eigen::Index f = 0; f < mesh.num_faces(); ++f) {
    for (int c = 0; c < 3; ++c) indices.push_back(static_cast<std::uint32_t>(mesh.faces(f, c)));
  }
  const int index_accessor =
      bin.add(indices, kUnsignedInt, indices.size(), "SCALAR", kElementArrayBuffer);
  const int ibm_accessor =
      bin.add(inverse_bind_matrices(in.rest_frames), kFloat, skeleton.joints.size() + 1, "MAT4", 0);
  const std::string animations = animation_json(tree, keyframes, bin);

  const std::string json =
      "{\"asset\":{\"version\":\"2.0\",\"generator\":\"tensepose\"},\"scene\":0,"
      "\"scenes\":[{\"nodes\":[0,1]}],\"nodes\":" +
      joined(nodes_json(skeleton, tree, keyframes[0])) +
      ",\"meshes\":[{\"name\":\"tensepose mesh\",\"primitives\":[{\"attributes\":{\"POSITION\":" +
      std::to_string(position_accessor) + ",\"JOINTS_0\":" + std::to_string(joints_accessor) +
      ",\"WEIGHTS_0\":" + std::to_string(weights_accessor) +
      "},\"indices\":" + std::to_string(index_accessor) + ",\"mode\":4}]}],\"skins\":[" +
      skin_json(skeleton, tree, ibm_accessor) + "]" + animations +
      ",\"accessors\":" + joined(bin.accessors()) + ",\"bufferViews\":" + joined(bin.views()) +
      ",\"buffers\":[{\"byteLength\":" + std::to_string(bin.bin().size()) + "}]}";
  out.glb = glb_bytes(json, bin.bin());
  return out;
}

}  // namespace tp
