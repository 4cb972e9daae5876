// A GLB's buffers, bufferViews and accessors, each checked to lie inside the next, and the typed
// reads the mesh walk (glb_mesh.h) and the rig reader make through them.
//
// Buffer 0 without a uri is the BIN chunk; other buffers are base64 data: URIs (glb_container.h
// refused every other uri). Every bufferView lies inside its buffer, every accessor inside its
// bufferView (offset, stride, count and element size from the file, checked before any read), so
// every read below stays inside the file's bytes. Sparse accessors are refused (kUnsupported).
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "io/json_reader.h"
#include "tensepose/core/status.h"

namespace tp::detail {

struct GlbAccessor {
  std::optional<std::size_t> view;  // none: every element is zero (glTF 2.0 section 3.6.2.3)
  std::uint64_t offset = 0;         // within the view
  std::uint64_t stride = 0;         // bytes from one element to the next
  std::uint64_t count = 0;
  std::int64_t component_type = 0;  // 5120 BYTE ... 5126 FLOAT
  std::uint64_t components = 0;     // 1 SCALAR, 3 VEC3, 16 MAT4, ...
};

// Move-only: the buffers of data: URIs are owned here, the views point into them.
class GlbAccessors {
 public:
  // `gltf` is the parsed JSON chunk, `bin` the BIN chunk's data when the file has one (and must
  // outlive the result). kParseError naming the accessor, bufferView or buffer at fault;
  // kUnsupported for sparse accessors.
  static Result<GlbAccessors> read(const JsonValue& gltf,
                                   std::optional<std::span<const std::uint8_t>> bin);

  GlbAccessors(GlbAccessors&&) = default;
  GlbAccessors& operator=(GlbAccessors&&) = default;
  GlbAccessors(const GlbAccessors&) = delete;
  GlbAccessors& operator=(const GlbAccessors&) = delete;

  // The accessor member `key` of `json` names: nullptr when absent; kParseError "<what> names a
  // missing accessor (i)" when it names none.
  Result<const GlbAccessor*> member(const JsonValue& json, std::string_view key,
                                    const std::string& what) const;
  // The components of a FLOAT accessor, element after element (the glTF order: column-major
  // for matrices; zeros without a bufferView); kParseError for a missing or non-FLOAT accessor.
  Result<std::vector<float>> floats(std::size_t index) const;
  std::vector<float> floats(const GlbAccessor& accessor) const;  // `accessor` is FLOAT
  // The values of an index accessor (unsigned integer scalars in a bufferView), each checked to
  // be below `vertex_count`; kParseError "<what> has index v (at position i), past the n vertices
  // of its attributes".
  Result<std::vector<std::int64_t>> indices(const GlbAccessor& accessor, std::uint64_t vertex_count,
                                            const std::string& what) const;
  // The bytes of bufferView `index` (checked to exist by glb_container.h's references).
  std::span<const std::uint8_t> view(std::size_t index) const { return views_[index].data; }
  std::size_t num_views() const { return views_.size(); }

 private:
  struct View {
    std::span<const std::uint8_t> data;
    std::uint64_t stride = 0;  // 0: tightly packed
  };
  GlbAccessors() = default;
  Status read_buffers(const JsonValue& gltf, std::optional<std::span<const std::uint8_t>> bin);
  Status read_views(const JsonValue& gltf, std::optional<std::span<const std::uint8_t>> bin);
  Status read_accessors(const JsonValue& gltf);

  std::vector<std::vector<std::uint8_t>> decoded_;  // data: URI buffers
  std::vector<std::span<const std::uint8_t>> buffers_;
  std::vector<View> views_;
  std::vector<GlbAccessor> accessors_;
};

// Every primitive of every mesh names existing accessors, and its attributes are of equal count
// (glTF 2.0 section 3.7.2.1); kParseError naming the primitive.
Status check_primitive_attributes(const JsonValue& gltf, const GlbAccessors& accessors);

}  // namespace tp::detail
