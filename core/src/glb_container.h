// GLB container check, run before an uploaded GLB reaches Draco's glTF decoder.
//
// A glTF document may name external files ("uri" of buffers and images); the decoder would read
// them relative to the file, so an upload could pull arbitrary server files into its geometry.
// Uploads must therefore be self-contained: the check reads the GLB header and JSON chunk,
// decodes every JSON string (escapes included) and refuses any "uri" that is not a data: URI.
#pragma once

#include <cstdint>
#include <span>

#include "tensepose/core/status.h"

namespace tp::detail {

// kParseError for a malformed container, kUnsupported for an external reference.
Status check_glb_self_contained(std::span<const std::uint8_t> bytes);

}  // namespace tp::detail
