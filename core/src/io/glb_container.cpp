// read_glb_document and read_gltf_document: GLB chunks, uris, references and the node hierarchy,
// see glb_container.h.
#include "io/glb_container.h"

#include <algorithm>
#include <array>
#include <cstring>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "io/glb_accessors.h"
#include "io/json_reader.h"

namespace tp::detail {
namespace {

constexpr std::uint32_t kJsonChunk = 0x4E4F534A;  // "JSON"
constexpr std::uint32_t kBinChunk = 0x004E4942;   // "BIN\0"
constexpr int kMaxNodeDepth = 64;

// The data: URI kinds a self-contained glTF holds (buffers and images); any other uri names a
// file beside the upload, which a server must not read.
constexpr std::array<std::string_view, 7> kDataUriPrefixes = {
    "data:application/octet-stream;base64,",
    "data:application/gltf-buffer;base64,",
    "data:image/jpeg;base64,",
    "data:image/png;base64,",
    "data:image/bmp;base64,",
    "data:image/gif;base64,",
    "data:text/plain;base64,"};

// `value` is an integer in [0, limit).
bool is_index(const JsonValue& value, std::size_t limit) {
  return value.integer && *value.integer >= 0 && static_cast<std::uint64_t>(*value.integer) < limit;
}

std::uint32_t read_u32(std::span<const std::uint8_t> bytes, std::size_t at) {
  return static_cast<std::uint32_t>(bytes[at]) | static_cast<std::uint32_t>(bytes[at + 1]) << 8 |
         static_cast<std::uint32_t>(bytes[at + 2]) << 16 |
         static_cast<std::uint32_t>(bytes[at + 3]) << 24;
}

}  // namespace

// The 12-byte header, the JSON chunk and, when present, the BIN chunk right after it (where
// glTF 2.0 section 4.4 puts it), all within the length the header declares.
Result<GlbChunks> read_glb_chunks(std::span<const std::uint8_t> bytes) {
  if (bytes.size() < 20 || std::memcmp(bytes.data(), "glTF", 4) != 0) {
    return parse_error("not a GLB file (no 'glTF' header)");
  }
  if (read_u32(bytes, 4) != 2) return unsupported("only glTF 2.0 GLB files are supported");
  const std::uint64_t length = read_u32(bytes, 8);
  const std::uint64_t json_length = read_u32(bytes, 12);
  if (length > bytes.size() || read_u32(bytes, 16) != kJsonChunk || 20 + json_length > length) {
    return parse_error("the GLB file is truncated or has no JSON chunk");
  }
  if (json_length % 4 != 0) {
    return parse_error("the GLB JSON chunk length is not a multiple of 4");
  }
  GlbChunks chunks;
  chunks.json = std::string_view(reinterpret_cast<const char*>(bytes.data()) + 20, json_length);
  const std::uint64_t bin_header = 20 + json_length;
  if (bin_header + 8 <= length && read_u32(bytes, bin_header + 4) == kBinChunk) {
    const std::uint64_t bin_length = read_u32(bytes, bin_header);
    if (bin_header + 8 + bin_length > length) return parse_error("the GLB BIN chunk is truncated");
    chunks.bin = bytes.subspan(bin_header + 8, bin_length);
  }
  return chunks;
}

namespace {

// Every "uri" member anywhere in the document is a base64 data: URI.
Status check_uris(const JsonValue& value) {
  for (std::size_t i = 0; i < value.items.size(); ++i) {
    const JsonValue& item = value.items[i];
    if (value.is_object() && value.keys[i] == "uri") {
      if (item.kind != JsonValue::Kind::kString) return parse_error("a glTF uri is not a string");
      if (std::none_of(kDataUriPrefixes.begin(), kDataUriPrefixes.end(),
                       [&item](std::string_view p) { return item.text.starts_with(p); })) {
        return unsupported("the glTF refers to an external file ('" + item.text.substr(0, 80) +
                           "'); only self-contained files are read (buffers and images as "
                           "base64 data: URIs): pack it as GLB");
      }
    }
    if (Status s = check_uris(item); !s) return s;
  }
  return Status::ok();
}

// Every member `key` holding a number, anywhere inside `value`, is an index below `limit`.
Status check_references(const JsonValue& value, std::string_view key, std::size_t limit,
                        const std::string& what) {
  for (std::size_t i = 0; i < value.items.size(); ++i) {
    const JsonValue& item = value.items[i];
    if (value.is_object() && value.keys[i] == key && item.kind == JsonValue::Kind::kNumber &&
        !is_index(item, limit)) {
      return parse_error("the glTF names a missing " + what + " ('" + std::string(key) +
                         "': " + std::to_string(item.number) + ")");
    }
    if (Status s = check_references(item, key, limit, what); !s) return s;
  }
  return Status::ok();
}

std::size_t array_size(const JsonValue& gltf, std::string_view key) {
  const JsonValue* array = gltf.find(key);
  return array != nullptr && array->is_array() ? array->items.size() : 0;
}

// The index member `key` of `object`, when present, is below `limit`.
Status check_index(const JsonValue& object, std::string_view key, std::size_t limit,
                   const std::string& what) {
  if (object.find(key) == nullptr) return Status::ok();
  const Result<std::uint64_t> index = size_member(object, key, what);
  if (!index) return index.error();
  if (*index >= limit) {
    return parse_error(what + " names a missing " + std::string(key) + " (" +
                       std::to_string(*index) + ")");
  }
  return Status::ok();
}

// Scenes name existing root nodes; nodes name existing meshes and children; every node has at
// most one parent and at most kMaxNodeDepth ancestors (so no cycle): the mesh walk recurses down
// the hierarchy once per scene root. Returns each node's parent.
Result<Parents> check_nodes(const JsonValue& gltf) {
  const Result<std::span<const JsonValue>> nodes = array_member(gltf, "nodes", "glTF");
  if (!nodes) return nodes.error();
  const std::size_t meshes = array_size(gltf, "meshes");
  Parents parent(nodes->size());
  for (std::size_t n = 0; n < nodes->size(); ++n) {
    const std::string what = "glTF node " + std::to_string(n);
    if (Status s = check_index((*nodes)[n], "mesh", meshes, what); !s) return s;
    const Result<std::span<const JsonValue>> children = array_member((*nodes)[n], "children", what);
    if (!children) return children.error();
    for (const JsonValue& child : *children) {
      if (!is_index(child, nodes->size())) {
        return parse_error(what + " names a missing child node");
      }
      const auto c = static_cast<std::size_t>(*child.integer);
      if (parent[c])
        return parse_error("glTF node " + std::to_string(c) + " has more than one parent");
      parent[c] = n;
    }
  }
  for (std::size_t n = 0; n < nodes->size(); ++n) {
    std::optional<std::size_t> up = parent[n];
    for (int depth = 0; up; ++depth, up = parent[*up]) {
      if (depth == kMaxNodeDepth) {
        return parse_error("glTF node " + std::to_string(n) +
                           " is in a cycle or more than 64 levels deep");
      }
    }
  }
  const Result<std::span<const JsonValue>> scenes = array_member(gltf, "scenes", "glTF");
  if (!scenes) return scenes.error();
  for (std::size_t s = 0; s < scenes->size(); ++s) {
    const std::string what = "glTF scene " + std::to_string(s);
    const Result<std::span<const JsonValue>> roots = array_member((*scenes)[s], "nodes", what);
    if (!roots) return roots.error();
    for (const JsonValue& root : *roots) {
      if (!is_index(root, nodes->size())) {
        return parse_error(what + " names a missing node");
      }
    }
  }
  return parent;
}

// Primitives name existing materials, materials existing textures, textures existing images
// and samplers, and nothing names a missing bufferView.
Status check_material_references(const JsonValue& gltf) {
  const JsonValue* meshes = gltf.find("meshes");
  const JsonValue* materials = gltf.find("materials");
  const JsonValue* textures = gltf.find("textures");
  const std::size_t images = array_size(gltf, "images");
  const std::size_t samplers = array_size(gltf, "samplers");
  if (meshes != nullptr) {
    if (Status s = check_references(*meshes, "material", array_size(gltf, "materials"), "material");
        !s) {
      return s;
    }
  }
  if (materials != nullptr) {
    if (Status s = check_references(*materials, "index", array_size(gltf, "textures"), "texture");
        !s) {
      return s;
    }
  }
  if (textures != nullptr) {
    if (Status s = check_references(*textures, "source", images, "image"); !s) return s;
    if (Status s = check_references(*textures, "sampler", samplers, "sampler"); !s) return s;
  }
  return check_references(gltf, "bufferView", array_size(gltf, "bufferViews"), "bufferView");
}

// a + b and a * b, stopping at kSaturated (counts come from the file: no overflow).
constexpr std::uint64_t kSaturated = std::uint64_t{1} << 62;
std::uint64_t saturating_add(std::uint64_t a, std::uint64_t b) {
  return std::min(kSaturated, std::min(a, kSaturated) + std::min(b, kSaturated));
}
std::uint64_t saturating_mul(std::uint64_t a, std::uint64_t b) {
  if (a == 0 || b == 0) return 0;
  return a > kSaturated / b ? kSaturated : a * b;
}

// Triangles and vertices of one glTF mesh as the mesh walk builds them: per primitive, its index
// count / 3, or its POSITION count / 3 when not indexed, and its POSITION count (accessor counts
// were checked by GlbAccessors::read).
struct MeshSize {
  std::uint64_t triangles = 0;
  std::uint64_t vertices = 0;
};
MeshSize mesh_size(const JsonValue& mesh, const JsonValue* accessors) {
  const auto count_of = [accessors](const JsonValue* index) -> std::uint64_t {
    if (index == nullptr || accessors == nullptr || !is_index(*index, accessors->items.size())) {
      return 0;
    }
    const JsonValue* count =
        accessors->items[static_cast<std::size_t>(*index->integer)].find("count");
    return count != nullptr && count->integer && *count->integer > 0
               ? static_cast<std::uint64_t>(*count->integer)
               : 0;
  };
  MeshSize size;
  const JsonValue* primitives = mesh.find("primitives");
  if (primitives == nullptr || !primitives->is_array()) return size;
  for (const JsonValue& primitive : primitives->items) {
    const JsonValue* attributes = primitive.find("attributes");
    const JsonValue* indices = primitive.find("indices");
    const std::uint64_t vertices =
        attributes != nullptr ? count_of(attributes->find("POSITION")) : 0;
    const std::uint64_t corners = indices != nullptr ? count_of(indices) : vertices;
    size.triangles = saturating_add(size.triangles, corners / 3);
    size.vertices = saturating_add(size.vertices, vertices);
  }
  return size;
}

// The walk builds a mesh once per time its node is reached from a scene root, for every scene:
// a few bytes of JSON listing a root many times, or in many scenes, multiply the geometry it
// allocates. The totals are bounded before anything is built: the triangles by the load's face
// limit, the vertices by three per allowed triangle (more than any triangle mesh needs, but
// for unreferenced vertices).
Status check_decoded_size(const JsonValue& gltf, const Parents& parent, std::int64_t max_faces) {
  const JsonValue* meshes = gltf.find("meshes");
  const JsonValue* nodes = gltf.find("nodes");
  const JsonValue* scenes = gltf.find("scenes");
  const JsonValue* accessors = gltf.find("accessors");
  if (accessors != nullptr && !accessors->is_array()) accessors = nullptr;
  std::vector<MeshSize> sizes;
  if (meshes != nullptr && meshes->is_array()) {
    for (const JsonValue& mesh : meshes->items) sizes.push_back(mesh_size(mesh, accessors));
  }
  const std::size_t node_count = parent.size();
  // Visits of each node: roots as often as the scenes list them, children as often as their
  // parent (check_nodes proved a forest, so parents can be walked up).
  std::vector<std::uint64_t> root_visits(node_count, 0);
  if (scenes != nullptr && scenes->is_array()) {
    for (const JsonValue& scene : scenes->items) {
      const JsonValue* roots = scene.find("nodes");
      if (roots == nullptr || !roots->is_array()) continue;
      for (const JsonValue& root : roots->items) {
        if (is_index(root, node_count)) ++root_visits[static_cast<std::size_t>(*root.integer)];
      }
    }
  }
  MeshSize total;
  for (std::size_t n = 0; n < node_count; ++n) {
    const JsonValue* mesh = nodes->items[n].find("mesh");
    if (mesh == nullptr || !is_index(*mesh, sizes.size())) continue;
    std::size_t root = n;
    while (parent[root]) root = *parent[root];
    const MeshSize& size = sizes[static_cast<std::size_t>(*mesh->integer)];
    total.triangles =
        saturating_add(total.triangles, saturating_mul(root_visits[root], size.triangles));
    total.vertices =
        saturating_add(total.vertices, saturating_mul(root_visits[root], size.vertices));
  }
  const auto allowed = static_cast<std::uint64_t>(std::max<std::int64_t>(max_faces, 0));
  if (total.triangles > allowed) {
    return limit_exceeded("the glTF decodes to " + std::to_string(total.triangles) +
                          " triangles (meshes times the scene nodes that place them); at most " +
                          std::to_string(max_faces) + " are allowed");
  }
  if (total.vertices > saturating_mul(3, allowed)) {
    return limit_exceeded("the glTF decodes to " + std::to_string(total.vertices) +
                          " vertices (meshes times the scene nodes that place them); at most " +
                          "3 per allowed triangle (" + std::to_string(max_faces) +
                          " triangles) are allowed");
  }
  return Status::ok();
}

}  // namespace

Result<GlbDocument> read_gltf_document(std::string_view json,
                                       std::optional<std::span<const std::uint8_t>> bin,
                                       std::int64_t max_faces) {
  Result<JsonValue> gltf = read_json(json);
  if (!gltf) return parse_error("the glTF JSON: " + gltf.error().message());
  if (!gltf->is_object()) return parse_error("the glTF JSON is not a JSON object");
  if (Status s = check_uris(*gltf); !s) return s;
  Result<Parents> parents = check_nodes(*gltf);
  if (!parents) return parents.error();
  if (Status s = check_material_references(*gltf); !s) return s;
  Result<GlbAccessors> accessors = GlbAccessors::read(*gltf, bin);
  if (!accessors) return accessors.error();
  if (Status s = check_primitive_attributes(*gltf, *accessors); !s) return s;
  if (Status s = check_decoded_size(*gltf, *parents, max_faces); !s) return s;
  return GlbDocument{std::move(gltf).value(), std::move(accessors).value(),
                     std::move(parents).value()};
}

Result<GlbDocument> read_glb_document(std::span<const std::uint8_t> bytes, std::int64_t max_faces) {
  const Result<GlbChunks> chunks = read_glb_chunks(bytes);
  if (!chunks) return chunks.error();
  return read_gltf_document(chunks->json, chunks->bin, max_faces);
}

}  // namespace tp::detail
