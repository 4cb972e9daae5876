// Painted regions: document conversion and the PUT /regions edit (painted_regions.h).
#include "tensepose/bridge/painted_regions.h"

#include <algorithm>
#include <string>

namespace tp::bridge {
namespace {

using protocol::Error;
using protocol::ErrorCode;

std::string child(const std::string& path, const std::string& key) { return path + "/" + key; }

// Checks one vertex list: at most vertex_count entries, each a vertex of the mesh, none twice
// (`seen` is shared by the lists of one document).
std::optional<Error> check_vertices(const std::vector<std::int32_t>& vertices,
                                    std::int64_t vertex_count, const std::string& path,
                                    std::vector<char>& seen) {
  if (vertices.size() > static_cast<std::size_t>(vertex_count)) {
    return Error{ErrorCode::kLimitExceeded,
                 "at most " + std::to_string(vertex_count) + " vertices (the mesh's) are allowed",
                 path};
  }
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    const std::int32_t v = vertices[i];
    const std::string at = child(path, std::to_string(i));
    if (v < 0 || v >= vertex_count) {
      return Error{ErrorCode::kInvalidField,
                   "vertex " + std::to_string(v) + " is out of range [0, " +
                       std::to_string(vertex_count) + ")",
                   at};
    }
    if (seen[static_cast<std::size_t>(v)]) {
      return Error{ErrorCode::kInvalidArgument, "vertex " + std::to_string(v) + " is listed twice",
                   at};
    }
    seen[static_cast<std::size_t>(v)] = 1;
  }
  return std::nullopt;
}

protocol::Result<std::int32_t> joint_index(const std::string& id, const Skeleton& skeleton,
                                           const std::string& path) {
  auto k = skeleton.find(id);
  if (!k) return Error{ErrorCode::kUnknownId, "no joint '" + id + "'", path};
  return *k;
}

}  // namespace

protocol::Result<PaintedVertices> painted_from_docs(
    const std::vector<protocol::PaintedRegion>& regions, const Skeleton& skeleton,
    std::int64_t vertex_count, const std::string& path) {
  PaintedVertices painted;
  if (regions.empty()) return painted;
  painted.assign(static_cast<std::size_t>(vertex_count), -1);
  std::vector<char> seen(static_cast<std::size_t>(vertex_count), 0);
  for (std::size_t i = 0; i < regions.size(); ++i) {
    const std::string at = child(path, std::to_string(i));
    auto k = joint_index(regions[i].joint, skeleton, child(at, "joint"));
    if (!k) return k.error();
    if (auto e = check_vertices(regions[i].vertices, vertex_count, child(at, "vertices"), seen)) {
      return *e;
    }
    for (std::int32_t v : regions[i].vertices) painted[static_cast<std::size_t>(v)] = k.value();
  }
  if (painted_count(painted) == 0) painted.clear();
  return painted;
}

std::vector<protocol::PaintedRegion> painted_docs(const PaintedVertices& painted,
                                                  const Skeleton& skeleton) {
  std::vector<protocol::PaintedRegion> by_joint(skeleton.joints.size());
  for (std::size_t v = 0; v < painted.size(); ++v) {
    if (painted[v] >= 0) {
      by_joint[static_cast<std::size_t>(painted[v])].vertices.push_back(
          static_cast<std::int32_t>(v));
    }
  }
  std::vector<protocol::PaintedRegion> out;
  for (std::size_t k = 0; k < by_joint.size(); ++k) {
    if (by_joint[k].vertices.empty()) continue;
    by_joint[k].joint = skeleton.joints[k].name;
    out.push_back(std::move(by_joint[k]));
  }
  return out;
}

protocol::Result<PaintedVertices> painted_after(const PaintedVertices& painted,
                                                const protocol::RegionsRequest& request,
                                                const Skeleton& skeleton,
                                                std::int64_t vertex_count) {
  if (request.replace)
    return painted_from_docs(*request.replace, skeleton, vertex_count, "/regions");
  std::int32_t joint = -1;
  if (request.joint) {
    auto k = joint_index(*request.joint, skeleton, "/joint");
    if (!k) return k.error();
    joint = k.value();
  }
  std::vector<char> seen(static_cast<std::size_t>(vertex_count), 0);
  if (auto e = check_vertices(request.vertices, vertex_count, "/vertices", seen)) return *e;
  PaintedVertices next = painted;
  if (next.empty()) next.assign(static_cast<std::size_t>(vertex_count), -1);
  for (std::int32_t v : request.vertices) next[static_cast<std::size_t>(v)] = joint;
  if (painted_count(next) == 0) next.clear();
  return next;
}

std::int64_t painted_count(const PaintedVertices& painted) {
  return std::count_if(painted.begin(), painted.end(), [](std::int32_t k) { return k >= 0; });
}

}  // namespace tp::bridge
