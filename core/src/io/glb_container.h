// GLB container check, run before an uploaded GLB reaches Draco's glTF decoder (tinygltf).
//
// Two things a hostile upload could do there. First, a glTF document may name external files
// ("uri" of buffers and images); the decoder would read them relative to the file, so an upload
// could pull arbitrary server files into its geometry: uploads must be self-contained, every
// "uri" a base64 data: URI of a kind tinygltf decodes (anything else it opens as a file).
// Second, tinygltf and Draco trust the document's indices, offsets and counts: out-of-range ones
// make them read outside their arrays or recurse without end. The check therefore reads the
// header and the JSON chunk (json_reader.h, with bounded depth and size), then checks every
// reference Draco follows (scene and child nodes, meshes, materials' textures, images,
// bufferViews; a node hierarchy without cycles, shared children or more than 64 levels) and every
// byte range it reads (glb_accessors.h). Third, Draco decodes a mesh once per scene node that
// places it, so a small file can ask for a huge mesh: the triangles it would build are counted
// and bounded first.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string_view>

#include "tensepose/core/status.h"

namespace tp::detail {

// kParseError for a malformed container or document, a dangling reference or data out of
// bounds (the message names the object); kUnsupported for an external reference, a GLB
// version other than 2 or a sparse accessor; kLimitExceeded when Draco would build more than
// `max_faces` triangles.
Status check_glb_container(std::span<const std::uint8_t> bytes, std::int64_t max_faces);

// The chunks of a GLB: the JSON text and, when present, the BIN chunk's data right after it.
// kParseError / kUnsupported as check_glb_container for the header and chunk layout.
struct GlbChunks {
  std::string_view json;
  std::optional<std::span<const std::uint8_t>> bin;
};
Result<GlbChunks> read_glb_chunks(std::span<const std::uint8_t> bytes);

}  // namespace tp::detail
