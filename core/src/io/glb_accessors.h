// Bounds of every read Draco's glTF decoder makes from a GLB's binary data, checked beforehand.
//
// Draco 1.5 reads accessor data by pointer arithmetic on tinygltf's buffers and indexes the
// attribute arrays with the file's index values, checking neither: a crafted GLB made it read the
// heap (tests/fuzz/regressions/mesh_glb). This check proves, from the JSON chunk and the bytes,
// that every bufferView lies inside its buffer (buffer 0 without a uri is the BIN chunk; other
// buffers are base64 data: URIs), every accessor inside its bufferView, and that every primitive
// Draco builds from accessors (all but KHR_draco_mesh_compression ones, which Draco decodes
// itself) has attributes of equal count and index values below that count. Sparse accessors
// (which Draco refuses anyway) are refused here.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "io/json_reader.h"
#include "tensepose/core/status.h"

namespace tp::detail {

// `gltf` is the parsed JSON chunk, `bin` the BIN chunk's data when the file has one.
// kParseError naming the accessor, bufferView, buffer or primitive at fault; kUnsupported for
// sparse accessors.
Status check_glb_accessors(const JsonValue& gltf, std::optional<std::span<const std::uint8_t>> bin);

// The components of FLOAT accessor `index`, element after element (the glTF order: column-major
// for matrices), read within the same bounds; kParseError for a missing or non-FLOAT accessor.
Result<std::vector<float>> read_float_accessor(const JsonValue& gltf,
                                               std::optional<std::span<const std::uint8_t>> bin,
                                               std::size_t index);

}  // namespace tp::detail
