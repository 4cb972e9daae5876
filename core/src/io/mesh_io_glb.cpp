// GLB and glTF text read by our own walk of the document: read_glb_document or
// read_gltf_document (glb_container.h) checks the container, the references and every
// accessor's byte range once, and the walk below builds the mesh from the same tree and
// accessors. No glTF library parses the bytes again. The two formats differ only in where the
// document and its buffers are: a GLB's JSON and BIN chunks, or a .gltf's whole text with every
// buffer a base64 data: URI.
//
// What the walk reads (glTF 2.0 sections 3.5 and 3.7):
// - every scene, each of its root nodes in order, depth first, children in order; a node's
//   world matrix is its parent's times its own (glb_nodes.h);
// - every node that places a mesh adds every primitive of that mesh, positions transformed by
//   the node's world matrix; a mesh placed by several nodes is built once and placed each time;
// - a primitive is mode TRIANGLES (4, the default): other modes (points, lines, strips, fans)
//   are refused (kUnsupported, naming the primitive). Its POSITION is a float32 VEC3 accessor
//   with a bufferView (integer positions, KHR_mesh_quantization, kUnsupported); its indices
//   are unsigned integer scalars below the POSITION count, a multiple of 3 of them; without
//   indices, each three consecutive vertices are a triangle;
// - a KHR_draco_mesh_compression primitive is decoded by draco::Decoder from its bufferView's
//   bytes directly (common::decode_drc), its positions read checked (draco_values.h), point i
//   as vertex i; it must decode to the triangle and vertex counts of its indices and POSITION
//   accessors, which the size bounds were checked against;
// - extensionsRequired may name KHR_draco_mesh_compression and extensions of appearance only
//   (KHR_materials_*, KHR_texture_*), which the engine has no use for; any other is refused
//   (kUnsupported), as section 3.12 asks of a loader that does not support it. Extensions that
//   are only used leave a fallback in the core document, which is what is read.
//
// Vertex identity: vertices are welded by position, across primitives and placing nodes: two
// vertices are one when their transformed positions are exactly equal (+0 and -0 alike),
// numbered by first appearance in the walk (scene, node, primitive, accessor order), unreferenced
// vertices kept as OBJ, OFF, PLY and DRC keep them. glTF exporters split a vertex wherever its
// normal or texture coordinate changes; the engine reads positions only, so an unwelded seam
// would be a crack that the weights see as a boundary and a pose would tear open. Draco's glTF
// decoder merges points only when all their attributes are equal and drops unreferenced ones:
// for a file of positions only the two rules give the same vertices but for the unreferenced
// ones, which the walk keeps.
#include <Eigen/Core>
#include <array>
#include <bit>
#include <cstdint>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "io/glb_container.h"
#include "io/glb_nodes.h"
#include "io/mesh_io_formats.h"
#include "tensepose/common/drc_mesh.h"

namespace tp::detail {
namespace {

constexpr std::string_view kDraco = "KHR_draco_mesh_compression";
constexpr std::int64_t kTrianglesMode = 4;
constexpr std::int64_t kFloatComponents = 5126;

Status check_required_extensions(const JsonValue& gltf) {
  const Result<std::span<const JsonValue>> required =
      array_member(gltf, "extensionsRequired", "glTF");
  if (!required) return required.error();
  for (const JsonValue& name : *required) {
    if (name.kind != JsonValue::Kind::kString) {
      return parse_error("the glTF's extensionsRequired holds something other than a name");
    }
    const std::string& n = name.text;
    if (n == kDraco || n.starts_with("KHR_materials_") || n.starts_with("KHR_texture_")) continue;
    return unsupported("the glTF requires the extension '" + n.substr(0, 80) +
                       "'; the mesh reader supports KHR_draco_mesh_compression and ignores "
                       "materials, nothing else");
  }
  return Status::ok();
}

// Appends `part`'s vertices and triangles to `mesh`, checking that each corner names one of
// `part`'s vertices.
Status append(const PolygonSoup& part, const std::string& what, PolygonSoup& mesh) {
  const auto base = static_cast<std::int64_t>(mesh.positions.size());
  const auto count = static_cast<std::int64_t>(part.positions.size());
  mesh.positions.insert(mesh.positions.end(), part.positions.begin(), part.positions.end());
  for (std::size_t c = 0; c + 2 < part.corners.size(); c += 3) {
    const std::int64_t a = part.corners[c], b = part.corners[c + 1], d = part.corners[c + 2];
    for (const std::int64_t v : {a, b, d}) {
      if (v < 0 || v >= count) {
        return parse_error(what + " has a triangle naming vertex " + std::to_string(v) +
                           " of its " + std::to_string(count));
      }
    }
    mesh.add_polygon({base + a, base + b, base + d});
  }
  return Status::ok();
}

// A KHR_draco_mesh_compression primitive: its bufferView decoded by draco::Decoder.
Result<PolygonSoup> draco_primitive(const GlbDocument& document, const JsonValue& primitive,
                                    const JsonValue& extension, const std::string& what) {
  const Result<std::uint64_t> view =
      size_member(extension, "bufferView", what + " " + std::string(kDraco));
  if (!view) return view.error();
  if (*view >= document.accessors.num_views()) {
    return parse_error(what + " names a missing bufferView");
  }
  const common::DrcDecoded decoded = common::decode_drc(document.accessors.view(*view));
  if (!decoded.mesh) {
    return parse_error(what + ": could not decode its Draco data: " + decoded.error);
  }
  Result<PolygonSoup> soup = soup_from_draco(*decoded.mesh, what + " Draco");
  if (!soup) return soup;
  const Result<const GlbAccessor*> indices = document.accessors.member(primitive, "indices", what);
  if (!indices) return indices.error();
  const auto triangles = static_cast<std::uint64_t>(soup->num_polygons());
  if (*indices != nullptr && (*indices)->count != 3 * triangles) {
    return parse_error(what + " decodes to " + std::to_string(triangles) + " triangles, not the " +
                       std::to_string((*indices)->count / 3) + " its indices accessor declares");
  }
  const Result<const GlbAccessor*> position =
      document.accessors.member(*primitive.find("attributes"), "POSITION", what + " POSITION");
  if (!position) return position.error();
  if (*position != nullptr && (*position)->count != soup->positions.size()) {
    return parse_error(what + " decodes to " + std::to_string(soup->positions.size()) +
                       " vertices, not the " + std::to_string((*position)->count) +
                       " its POSITION accessor declares");
  }
  return soup;
}

// A primitive of plain accessors: POSITION and, when present, indices.
Result<PolygonSoup> accessor_primitive(const GlbAccessors& accessors, const JsonValue& primitive,
                                       const std::string& what) {
  const JsonValue& attributes = *primitive.find("attributes");  // checked: an object
  const Result<const GlbAccessor*> position =
      accessors.member(attributes, "POSITION", what + " POSITION");
  if (!position) return position.error();
  if (*position == nullptr) return parse_error(what + " has no POSITION attribute");
  const GlbAccessor& p = **position;
  if (p.components != 3) return parse_error(what + " has a POSITION that is not VEC3");
  if (p.component_type != kFloatComponents) {
    return unsupported(what +
                       " has integer positions (KHR_mesh_quantization); only float32 "
                       "positions are supported");
  }
  // Without a bufferView every position would be zero (sparse accessors, the only use of that,
  // are refused): nothing to read, and a count that no bytes bound.
  if (!p.view) return parse_error(what + " has a POSITION accessor without a bufferView");
  PolygonSoup soup;
  const std::vector<float> xyz = accessors.floats(p);
  soup.positions.resize(p.count);
  for (std::size_t v = 0; v < soup.positions.size(); ++v) {
    soup.positions[v] = {xyz[3 * v], xyz[3 * v + 1], xyz[3 * v + 2]};
  }
  const Result<const GlbAccessor*> index_accessor = accessors.member(primitive, "indices", what);
  if (!index_accessor) return index_accessor.error();
  std::vector<std::int64_t> corners;
  if (*index_accessor != nullptr) {
    Result<std::vector<std::int64_t>> read = accessors.indices(**index_accessor, p.count, what);
    if (!read) return read.error();
    corners = std::move(read).value();
  } else {
    corners.resize(p.count);
    for (std::size_t c = 0; c < corners.size(); ++c) corners[c] = static_cast<std::int64_t>(c);
  }
  if (corners.size() % 3 != 0) {
    return parse_error(what + " has " + std::to_string(corners.size()) +
                       " corners, not a multiple of 3 (mode TRIANGLES)");
  }
  soup.corners = std::move(corners);
  soup.polygon_offsets.clear();
  for (std::size_t c = 0; c <= soup.corners.size(); c += 3) {
    soup.polygon_offsets.push_back(static_cast<std::int64_t>(c));
  }
  return soup;
}

// glTF mesh `index` in its own coordinates: its primitives' vertices one after the other.
Result<PolygonSoup> build_mesh(const GlbDocument& document, std::size_t index) {
  const std::string what_mesh = "glTF mesh " + std::to_string(index);
  const JsonValue& mesh = document.gltf.find("meshes")->items[index];  // checked by the node
  const Result<std::span<const JsonValue>> primitives = array_member(mesh, "primitives", what_mesh);
  if (!primitives) return primitives.error();
  PolygonSoup out;
  for (std::size_t p = 0; p < primitives->size(); ++p) {
    const JsonValue& primitive = (*primitives)[p];
    const std::string what = what_mesh + " primitive " + std::to_string(p);
    const Result<std::uint64_t> mode =
        size_member(primitive, "mode", what, static_cast<std::uint64_t>(kTrianglesMode));
    if (!mode) return mode.error();
    if (*mode != kTrianglesMode) {
      return unsupported(what + " has mode " + std::to_string(*mode) +
                         "; only triangles (mode 4) are supported");
    }
    const JsonValue* extensions = primitive.find("extensions");
    const JsonValue* draco = extensions == nullptr ? nullptr : extensions->find(kDraco);
    Result<PolygonSoup> part = draco != nullptr
                                   ? draco_primitive(document, primitive, *draco, what)
                                   : accessor_primitive(document.accessors, primitive, what);
    if (!part) return part.error();
    if (Status s = append(*part, what, out); !s) return s;
  }
  return out;
}

// The welded mesh of every placement, see the top of the file.
class Walk {
 public:
  explicit Walk(const GlbDocument& document) : document_(document), meshes_(array_size("meshes")) {}

  Status scenes() {
    const Result<std::span<const JsonValue>> scenes =
        array_member(document_.gltf, "scenes", "glTF");
    if (!scenes) return scenes.error();
    for (const JsonValue& scene : *scenes) {
      for (const JsonValue& root : scene.find("nodes") == nullptr ? std::span<const JsonValue>()
                                                                  : scene.find("nodes")->items) {
        // check_nodes proved each root an index of an existing node
        const auto node = static_cast<std::size_t>(*root.integer);
        if (Status s = visit(node, Eigen::Matrix4d::Identity()); !s) return s;
      }
    }
    return Status::ok();
  }

  PolygonSoup& mesh() { return out_; }

 private:
  std::size_t array_size(std::string_view key) const {
    const JsonValue* array = document_.gltf.find(key);
    return array != nullptr && array->is_array() ? array->items.size() : 0;
  }

  // Depth first; the node forest has at most 64 levels (glb_container.h).
  Status visit(std::size_t n, const Eigen::Matrix4d& parent_world) {
    const JsonValue& node = document_.gltf.find("nodes")->items[n];
    const Result<Eigen::Matrix4d> local = local_matrix(node, "glTF node " + std::to_string(n));
    if (!local) return local.error();
    const Eigen::Matrix4d world = parent_world * *local;
    if (const JsonValue* mesh = node.find("mesh"); mesh != nullptr) {
      const auto m = static_cast<std::size_t>(*mesh->integer);  // checked by check_nodes
      if (!meshes_[m]) {
        Result<PolygonSoup> built = build_mesh(document_, m);
        if (!built) return built.error();
        meshes_[m] = std::move(built).value();
      }
      place(*meshes_[m], world);
    }
    const JsonValue* children = node.find("children");
    for (const JsonValue& child : children == nullptr
                                      ? std::span<const JsonValue>()
                                      : std::span<const JsonValue>(children->items)) {
      if (Status s = visit(static_cast<std::size_t>(*child.integer), world); !s) return s;
    }
    return Status::ok();
  }

  // Adds `part` transformed by `world`, each vertex welded to an earlier one of equal position.
  void place(const PolygonSoup& part, const Eigen::Matrix4d& world) {
    const bool identity = world == Eigen::Matrix4d::Identity();  // keeps the file's bits
    std::vector<std::int64_t> vertex(part.positions.size());
    for (std::size_t v = 0; v < part.positions.size(); ++v) {
      std::array<double, 3> p = part.positions[v];
      if (!identity) {
        const Eigen::Vector4d moved = world * Eigen::Vector4d(p[0], p[1], p[2], 1.0);
        p = {moved[0], moved[1], moved[2]};
      }
      const Key key = {std::bit_cast<std::uint64_t>(p[0] + 0.0),
                       std::bit_cast<std::uint64_t>(p[1] + 0.0),
                       std::bit_cast<std::uint64_t>(p[2] + 0.0)};
      const auto [it, inserted] =
          welded_.emplace(key, static_cast<std::int64_t>(out_.positions.size()));
      if (inserted) out_.positions.push_back(p);
      vertex[v] = it->second;
    }
    for (std::size_t c = 0; c + 2 < part.corners.size(); c += 3) {
      out_.add_polygon({vertex[static_cast<std::size_t>(part.corners[c])],
                        vertex[static_cast<std::size_t>(part.corners[c + 1])],
                        vertex[static_cast<std::size_t>(part.corners[c + 2])]});
    }
  }

  // A position by the bits of its coordinates (+0 for -0): equal keys, equal positions.
  using Key = std::array<std::uint64_t, 3>;
  struct KeyHash {
    std::size_t operator()(const Key& k) const {
      std::uint64_t h = k[0];
      for (const std::uint64_t x : {k[1], k[2]}) h = (h ^ x) * 0x100000001B3ull + (h >> 29);
      return static_cast<std::size_t>(h);
    }
  };

  const GlbDocument& document_;
  std::vector<std::optional<PolygonSoup>> meshes_;  // built on their first placement
  std::unordered_map<Key, std::int64_t, KeyHash> welded_;
  PolygonSoup out_;
};

}  // namespace

namespace {

Result<PolygonSoup> walk_document(const Result<GlbDocument>& document) {
  if (!document) return document.error();
  if (Status s = check_required_extensions(document->gltf); !s) return s;
  Walk walk(*document);
  if (Status s = walk.scenes(); !s) return s;
  if (walk.mesh().positions.empty()) {
    return parse_error("the glTF has no mesh placed by a scene node");
  }
  return std::move(walk.mesh());
}

}  // namespace

Result<PolygonSoup> read_glb(std::span<const std::uint8_t> bytes, std::int64_t max_faces) {
  return walk_document(read_glb_document(bytes, max_faces));
}

Result<PolygonSoup> read_gltf(std::span<const std::uint8_t> bytes, std::int64_t max_faces) {
  const std::string_view json(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  return walk_document(read_gltf_document(json, std::nullopt, max_faces));
}

}  // namespace tp::detail
