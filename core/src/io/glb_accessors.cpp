// GlbAccessors: buffers, bufferViews and accessors checked one inside the next, see
// glb_accessors.h.
#include "io/glb_accessors.h"

#include <cstring>
#include <string>
#include <string_view>
#include <vector>

#include "tensepose/common/base64.h"

namespace tp::detail {
namespace {

constexpr std::int64_t kUnsignedByte = 5121;
constexpr std::int64_t kUnsignedShort = 5123;
constexpr std::int64_t kUnsignedInt = 5125;
constexpr std::int64_t kFloat = 5126;

std::uint64_t component_size(std::int64_t component_type) {
  switch (component_type) {
    case 5120:  // BYTE
    case kUnsignedByte:
      return 1;
    case 5122:  // SHORT
    case kUnsignedShort:
      return 2;
    case kUnsignedInt:
    case kFloat:
      return 4;
    default:
      return 0;
  }
}

std::uint64_t component_count(std::string_view type) {
  if (type == "SCALAR") return 1;
  if (type == "VEC2") return 2;
  if (type == "VEC3") return 3;
  if (type == "VEC4" || type == "MAT2") return 4;
  if (type == "MAT3") return 9;
  if (type == "MAT4") return 16;
  return 0;
}

}  // namespace

Result<GlbAccessors> GlbAccessors::read(const JsonValue& gltf,
                                        std::optional<std::span<const std::uint8_t>> bin) {
  GlbAccessors out;
  if (Status s = out.read_buffers(gltf, bin); !s) return s;
  if (Status s = out.read_views(gltf, bin); !s) return s;
  if (Status s = out.read_accessors(gltf); !s) return s;
  return out;
}

Status GlbAccessors::read_buffers(const JsonValue& gltf,
                                  std::optional<std::span<const std::uint8_t>> bin) {
  const Result<std::span<const JsonValue>> buffers = array_member(gltf, "buffers", "glTF");
  if (!buffers) return buffers.error();
  for (std::size_t i = 0; i < buffers->size(); ++i) {
    const JsonValue& buffer = (*buffers)[i];
    const std::string what = "glTF buffer " + std::to_string(i);
    const Result<std::uint64_t> length = size_member(buffer, "byteLength", what);
    if (!length) return length.error();
    const JsonValue* uri = buffer.find("uri");
    if (uri == nullptr && i == 0 && bin) {
      if (*length > bin->size()) return parse_error(what + " is longer than the BIN chunk");
      buffers_.push_back(bin->first(*length));
      continue;
    }
    if (uri == nullptr) return parse_error(what + " has no data (no BIN chunk and no uri)");
    // read_glb_document refused every uri but base64 data: URIs.
    const std::size_t comma = uri->text.find(',');
    std::optional<std::vector<std::uint8_t>> data =
        common::base64_decode(std::string_view(uri->text).substr(comma + 1));
    if (!data) return parse_error(what + " has a data: URI that is not valid base64");
    if (data->size() != *length) {
      return parse_error(what + "'s data: URI holds " + std::to_string(data->size()) +
                         " bytes, not its byteLength " + std::to_string(*length));
    }
    decoded_.push_back(std::move(*data));
    buffers_.push_back(decoded_.back());
  }
  return Status::ok();
}

Status GlbAccessors::read_views(const JsonValue& gltf,
                                std::optional<std::span<const std::uint8_t>> bin) {
  const Result<std::span<const JsonValue>> views = array_member(gltf, "bufferViews", "glTF");
  if (!views) return views.error();
  for (std::size_t i = 0; i < views->size(); ++i) {
    const JsonValue& view = (*views)[i];
    const std::string what = "glTF bufferView " + std::to_string(i);
    const Result<std::uint64_t> buffer = size_member(view, "buffer", what);
    if (!buffer) return buffer.error();
    if (*buffer >= buffers_.size()) return parse_error(what + " names a missing buffer");
    const Result<std::uint64_t> offset = size_member(view, "byteOffset", what, 0);
    const Result<std::uint64_t> length = size_member(view, "byteLength", what);
    const Result<std::uint64_t> stride = size_member(view, "byteStride", what, 0);
    for (const auto* r : {&offset, &length, &stride}) {
      if (!*r) return r->error();
    }
    const std::span<const std::uint8_t> data = buffers_[*buffer];
    if (*offset + *length > data.size()) {
      const bool in_bin = *buffer == 0 && bin && data.data() == bin->data();
      return parse_error(what + " lies outside buffer " + std::to_string(*buffer) +
                         (in_bin ? " (the BIN chunk)" : ""));
    }
    // glTF 2.0 section 3.6.1.2: 0 (tightly packed) or a multiple of 4 from 4 to 252.
    if (*stride % 4 != 0 || *stride > 252) {
      return parse_error(what + " has an invalid byteStride");
    }
    views_.push_back({data.subspan(*offset, *length), *stride});
  }
  return Status::ok();
}

Status GlbAccessors::read_accessors(const JsonValue& gltf) {
  const Result<std::span<const JsonValue>> accessors = array_member(gltf, "accessors", "glTF");
  if (!accessors) return accessors.error();
  for (std::size_t i = 0; i < accessors->size(); ++i) {
    const JsonValue& json = (*accessors)[i];
    const std::string what = "glTF accessor " + std::to_string(i);
    if (json.find("sparse") != nullptr) {
      return unsupported(what + " is sparse; sparse accessors are not supported");
    }
    GlbAccessor a;
    const Result<std::uint64_t> type = size_member(json, "componentType", what);
    if (!type) return type.error();
    a.component_type = static_cast<std::int64_t>(*type);
    const std::uint64_t size = component_size(a.component_type);
    if (size == 0) return parse_error(what + " has an unsupported componentType");
    const JsonValue* shape = json.find("type");
    a.components = shape == nullptr ? 0 : component_count(shape->text);
    if (a.components == 0) return parse_error(what + " has no valid type");
    const Result<std::uint64_t> count = size_member(json, "count", what);
    const Result<std::uint64_t> offset = size_member(json, "byteOffset", what, 0);
    if (!count) return count.error();
    if (!offset) return offset.error();
    a.count = *count;
    a.offset = *offset;
    const std::uint64_t element = a.components * size;
    a.stride = element;
    if (json.find("bufferView") != nullptr) {
      const Result<std::uint64_t> view = size_member(json, "bufferView", what);
      if (!view) return view.error();
      if (*view >= views_.size()) return parse_error(what + " names a missing bufferView");
      a.view = *view;
      const View& v = views_[*view];
      if (v.stride != 0) {
        if (v.stride < element) {
          return parse_error(what + "'s elements are larger than its bufferView's byteStride");
        }
        a.stride = v.stride;
      }
      if (a.count > 0 && a.offset + (a.count - 1) * a.stride + element > v.data.size()) {
        return parse_error(what + " reads past its bufferView");
      }
    }
    accessors_.push_back(a);
  }
  return Status::ok();
}

Result<const GlbAccessor*> GlbAccessors::member(const JsonValue& json, std::string_view key,
                                                const std::string& what) const {
  if (json.find(key) == nullptr) return static_cast<const GlbAccessor*>(nullptr);
  const Result<std::uint64_t> index = size_member(json, key, what);
  if (!index) return index.error();
  if (*index >= accessors_.size()) {
    return parse_error(what + " names a missing accessor (" + std::to_string(*index) + ")");
  }
  return &accessors_[*index];
}

Result<std::vector<float>> GlbAccessors::floats(std::size_t index) const {
  const std::string what = "glTF accessor " + std::to_string(index);
  if (index >= accessors_.size()) return parse_error(what + " does not exist");
  const GlbAccessor& a = accessors_[index];
  if (a.component_type != kFloat) return parse_error(what + " is not of FLOAT components");
  return floats(a);
}

std::vector<float> GlbAccessors::floats(const GlbAccessor& a) const {
  std::vector<float> out(a.count * a.components, 0.0f);
  if (!a.view || a.component_type != kFloat) return out;
  const std::span<const std::uint8_t> data = views_[*a.view].data;
  for (std::uint64_t i = 0; i < a.count; ++i) {
    std::memcpy(out.data() + i * a.components, data.data() + a.offset + i * a.stride,
                a.components * sizeof(float));
  }
  return out;
}

Result<std::vector<std::int64_t>> GlbAccessors::indices(const GlbAccessor& accessor,
                                                        std::uint64_t vertex_count,
                                                        const std::string& what) const {
  const std::int64_t type = accessor.component_type;
  if (accessor.components != 1 ||
      (type != kUnsignedByte && type != kUnsignedShort && type != kUnsignedInt)) {
    return parse_error(what + " has indices that are not unsigned integer scalars");
  }
  if (!accessor.view) return parse_error(what + " has indices without a bufferView");
  const std::uint64_t size = component_size(type);
  const std::span<const std::uint8_t> data = views_[*accessor.view].data;
  std::vector<std::int64_t> out(accessor.count);
  for (std::uint64_t i = 0; i < accessor.count; ++i) {
    const std::uint64_t at = accessor.offset + i * accessor.stride;
    std::uint64_t value = 0;
    for (std::uint64_t b = 0; b < size; ++b) value |= std::uint64_t{data[at + b]} << (8 * b);
    if (value >= vertex_count) {
      return parse_error(what + " has index " + std::to_string(value) + " (at position " +
                         std::to_string(i) + "), past the " + std::to_string(vertex_count) +
                         " vertices of its attributes");
    }
    out[i] = static_cast<std::int64_t>(value);
  }
  return out;
}

Status check_primitive_attributes(const JsonValue& gltf, const GlbAccessors& accessors) {
  const Result<std::span<const JsonValue>> meshes = array_member(gltf, "meshes", "glTF");
  if (!meshes) return meshes.error();
  for (std::size_t m = 0; m < meshes->size(); ++m) {
    const std::string what_mesh = "glTF mesh " + std::to_string(m);
    const Result<std::span<const JsonValue>> primitives =
        array_member((*meshes)[m], "primitives", what_mesh);
    if (!primitives) return primitives.error();
    for (std::size_t p = 0; p < primitives->size(); ++p) {
      const JsonValue& primitive = (*primitives)[p];
      const std::string what = what_mesh + " primitive " + std::to_string(p);
      const JsonValue* attributes = primitive.find("attributes");
      if (attributes == nullptr || !attributes->is_object()) {
        return parse_error(what + " has no attributes object");
      }
      std::optional<std::uint64_t> count;
      for (const std::string& name : attributes->keys) {
        const Result<const GlbAccessor*> a = accessors.member(*attributes, name, what + " " + name);
        if (!a) return a.error();
        if (count && (*a)->count != *count) {
          return parse_error(what + " has attributes of different counts (" + name + ": " +
                             std::to_string((*a)->count) + ", others: " + std::to_string(*count) +
                             ")");
        }
        count = (*a)->count;
      }
      if (const Result<const GlbAccessor*> i = accessors.member(primitive, "indices", what); !i) {
        return i.error();
      }
    }
  }
  return Status::ok();
}

}  // namespace tp::detail
