// Skeleton document codec (README section 3.1).
#include "tensepose/protocol/skeleton_doc.h"

#include <limits>
#include <set>

#include "json_read.h"

namespace tp::protocol {
namespace {

using namespace detail;

JointDoc read_joint(const json& value, const std::string& path) {
  object(value, path);
  known_members(value, path, {"id", "position", "ray", "alpha", "beta", "seed_faces"});
  JointDoc joint;
  joint.id = id(required_member(value, "id", path), child(path, "id"));
  const json* position = optional_member(value, "position");
  const json* ray = optional_member(value, "ray");
  if (position != nullptr && ray != nullptr) {
    fail(child(path, "ray"), "give either 'position' or 'ray', not both");
  }
  if (position == nullptr && ray == nullptr) fail(path, "a joint needs 'position' or 'ray'");
  if (position != nullptr) joint.position = vec3(*position, child(path, "position"));
  if (ray != nullptr) {
    std::string rpath = child(path, "ray");
    object(*ray, rpath);
    known_members(*ray, rpath, {"origin", "direction"});
    Ray r;
    r.origin = vec3(required_member(*ray, "origin", rpath), child(rpath, "origin"));
    r.direction = vec3(required_member(*ray, "direction", rpath), child(rpath, "direction"));
    if (r.direction[0] == 0.0 && r.direction[1] == 0.0 && r.direction[2] == 0.0) {
      fail(child(rpath, "direction"), "the direction must not be zero");
    }
    joint.ray = r;
  }
  if (const json* a = optional_member(value, "alpha"))
    joint.alpha = positive(*a, child(path, "alpha"));
  if (const json* b = optional_member(value, "beta"))
    joint.beta = positive(*b, child(path, "beta"));
  if (const json* s = optional_member(value, "seed_faces")) {
    std::string spath = child(path, "seed_faces");
    if (!s->is_array() || s->size() != 2) fail(spath, "expected [face, face]");
    constexpr std::int64_t kMax = std::numeric_limits<std::int32_t>::max();
    auto first = integer((*s)[0], child(spath, 0), 0, kMax);
    auto second = integer((*s)[1], child(spath, 1), -1, kMax);
    joint.seed_faces = std::array<std::int32_t, 2>{static_cast<std::int32_t>(first),
                                                   static_cast<std::int32_t>(second)};
  }
  return joint;
}

}  // namespace

namespace detail {

std::vector<PaintedRegion> read_painted_regions(const json& value, const std::string& path,
                                                const std::set<std::string>* joint_ids) {
  const json& list = array(value, path);
  std::vector<PaintedRegion> regions;
  std::set<std::string> painted;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string rpath = child(path, i);
    object(list[i], rpath);
    known_members(list[i], rpath, {"joint", "vertices"});
    PaintedRegion region;
    region.joint = id(required_member(list[i], "joint", rpath), child(rpath, "joint"));
    if (joint_ids != nullptr && !joint_ids->contains(region.joint)) {
      fail(child(rpath, "joint"), "no joint '" + region.joint + "'", ErrorCode::kUnknownId);
    }
    if (!painted.insert(region.joint).second) {
      fail(child(rpath, "joint"), "joint '" + region.joint + "' has a region listed already",
           ErrorCode::kInvalidArgument);
    }
    region.vertices =
        vertex_list(required_member(list[i], "vertices", rpath), child(rpath, "vertices"));
    regions.push_back(std::move(region));
  }
  return regions;
}

std::vector<std::int32_t> vertex_list(const json& value, const std::string& path) {
  const json& list = array(value, path);
  std::vector<std::int32_t> vertices;
  vertices.reserve(list.size());
  constexpr std::int64_t kMax = std::numeric_limits<std::int32_t>::max();
  for (std::size_t i = 0; i < list.size(); ++i) {
    vertices.push_back(static_cast<std::int32_t>(integer(list[i], child(path, i), 0, kMax)));
  }
  return vertices;
}

SkeletonDoc read_skeleton(const json& value, const std::string& root) {
  object(value, root);
  known_members(value, root, {"joints", "segments", "stiffness", "gamma", "regions"});
  SkeletonDoc doc;
  const std::string jpath = child(root, "joints");
  const std::string spath_root = child(root, "segments");
  const json& joints = array(required_member(value, "joints", root), jpath);
  if (joints.empty()) fail(jpath, "a skeleton needs at least one joint");
  std::set<std::string> ids;
  for (std::size_t i = 0; i < joints.size(); ++i) {
    doc.joints.push_back(read_joint(joints[i], child(jpath, i)));
    if (!ids.insert(doc.joints.back().id).second) {
      fail(child(child(jpath, i), "id"), "duplicate joint id '" + doc.joints.back().id + "'",
           ErrorCode::kInvalidArgument);
    }
  }
  const json& segments = array(required_member(value, "segments", root), spath_root);
  for (std::size_t i = 0; i < segments.size(); ++i) {
    std::string spath = child(spath_root, i);
    if (!segments[i].is_array() || segments[i].size() != 2) fail(spath, "expected [id, id]");
    std::string a = id(segments[i][0], child(spath, 0));
    std::string b = id(segments[i][1], child(spath, 1));
    if (!ids.contains(a)) fail(child(spath, 0), "no joint '" + a + "'", ErrorCode::kUnknownId);
    if (!ids.contains(b)) fail(child(spath, 1), "no joint '" + b + "'", ErrorCode::kUnknownId);
    if (a == b) fail(spath, "a segment joins two different joints", ErrorCode::kInvalidArgument);
    doc.segments.emplace_back(std::move(a), std::move(b));
  }
  if (const json* c = optional_member(value, "stiffness"))
    doc.stiffness = positive(*c, child(root, "stiffness"));
  if (const json* g = optional_member(value, "gamma"))
    doc.gamma = non_negative(*g, child(root, "gamma"));
  if (const json* r = optional_member(value, "regions")) {
    doc.regions = read_painted_regions(*r, child(root, "regions"), &ids);
  }
  return doc;
}

}  // namespace detail

Result<SkeletonDoc> skeleton_from_json(const json& value) {
  return guarded<SkeletonDoc>([&] { return read_skeleton(value, ""); });
}

json to_json(const SkeletonDoc& skeleton) {
  json joints = json::array();
  for (const auto& j : skeleton.joints) {
    json out = {{"id", j.id}, {"alpha", j.alpha}, {"beta", j.beta}};
    if (j.position) out["position"] = *j.position;
    if (j.ray) out["ray"] = {{"origin", j.ray->origin}, {"direction", j.ray->direction}};
    if (j.seed_faces) out["seed_faces"] = *j.seed_faces;
    joints.push_back(std::move(out));
  }
  json segments = json::array();
  for (const auto& [a, b] : skeleton.segments) segments.push_back({a, b});
  json out = {{"joints", std::move(joints)},
              {"segments", std::move(segments)},
              {"stiffness", skeleton.stiffness},
              {"gamma", skeleton.gamma}};
  if (!skeleton.regions.empty()) out["regions"] = to_json(skeleton.regions);
  return out;
}

json to_json(const std::vector<PaintedRegion>& regions) {
  json out = json::array();
  for (const PaintedRegion& r : regions) {
    out.push_back({{"joint", r.joint}, {"vertices", r.vertices}});
  }
  return out;
}

std::int32_t find_joint(const SkeletonDoc& skeleton, const std::string& joint_id) {
  for (std::size_t i = 0; i < skeleton.joints.size(); ++i) {
    if (skeleton.joints[i].id == joint_id) return static_cast<std::int32_t>(i);
  }
  return -1;
}

}  // namespace tp::protocol
