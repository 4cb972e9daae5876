// The GLB container and the glTF document (of a GLB's JSON chunk, or of a .gltf text file),
// checked before the mesh walk (mesh_io_glb.cpp) or the rig reader (rig.h) reads any geometry
// from it.
//
// What a hostile file could do, and what is checked against it. A glTF document may name
// external files ("uri" of buffers and images): files must be self-contained, every "uri" a
// base64 data: URI, so nothing beside the file is ever read (a .gltf that names a .bin beside it
// is refused with kUnsupported, saying so). Indices, offsets and counts come
// from the file: every reference is checked to name an existing object (scene and child nodes,
// meshes, materials' textures, images, bufferViews; a node hierarchy without cycles, shared
// children or more than 64 levels, so the walk's recursion is bounded) and every byte range to
// lie inside its buffer (glb_accessors.h). The JSON chunk is read with bounded depth and size
// (json_reader.h). A mesh is built once per scene node that places it, so a small file can ask
// for a huge mesh: the triangles and vertices it would build are counted and bounded first.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include "io/glb_accessors.h"
#include "io/json_reader.h"
#include "tensepose/core/status.h"

namespace tp::detail {

// The chunks of a GLB: the JSON text and, when present, the BIN chunk's data right after it.
// kParseError for a malformed header or chunk layout; kUnsupported for a GLB version other
// than 2.
struct GlbChunks {
  std::string_view json;
  std::optional<std::span<const std::uint8_t>> bin;
};
Result<GlbChunks> read_glb_chunks(std::span<const std::uint8_t> bytes);

// A checked GLB document. `accessors` reads from the bytes it was made from, which must outlive
// it. parent[n] is node n's parent (the nodes form a forest).
using Parents = std::vector<std::optional<std::size_t>>;
struct GlbDocument {
  JsonValue gltf;
  GlbAccessors accessors;
  Parents parent;
};

// kParseError for a malformed container or document, a dangling reference or data out of
// bounds (the message names the object); kUnsupported for an external reference, a GLB version
// other than 2 or a sparse accessor; kLimitExceeded when the scene would place more than
// `max_faces` triangles or more than 3 * `max_faces` vertices.
Result<GlbDocument> read_glb_document(std::span<const std::uint8_t> bytes, std::int64_t max_faces);
// The same checks of a glTF JSON text with the BIN data `bin` (GLB: its BIN chunk; a .gltf file:
// none, every buffer a data: URI).
Result<GlbDocument> read_gltf_document(std::string_view json,
                                       std::optional<std::span<const std::uint8_t>> bin,
                                       std::int64_t max_faces);

}  // namespace tp::detail
