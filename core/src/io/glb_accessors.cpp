// check_glb_accessors: buffers, bufferViews, accessors and primitive indices, see glb_accessors.h.
#include "io/glb_accessors.h"

#include "tensepose/common/base64.h"

#include <cstring>
#include <string>
#include <string_view>
#include <vector>

namespace tp::detail {
namespace {

std::uint64_t component_size(std::int64_t component_type) {
  switch (component_type) {
    case 5120:  // BYTE
    case 5121:  // UNSIGNED_BYTE
      return 1;
    case 5122:  // SHORT
    case 5123:  // UNSIGNED_SHORT
      return 2;
    case 5125:  // UNSIGNED_INT
    case 5126:  // FLOAT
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

struct View {
  std::span<const std::uint8_t> data;
  std::uint64_t stride = 0;  // 0: tightly packed
};

struct Accessor {
  std::optional<std::size_t> view;
  std::uint64_t offset = 0;  // within the view
  std::uint64_t stride = 0;  // bytes from one element to the next
  std::uint64_t count = 0;
  std::int64_t component_type = 0;
  std::uint64_t components = 0;
};

class Checker {
 public:
  Checker(const JsonValue& gltf, std::optional<std::span<const std::uint8_t>> bin)
      : gltf_(gltf), bin_(bin) {}

  Status run() {
    if (Status s = read(); !s) return s;
    return check_primitives();
  }

  // Buffers, bufferViews and accessors, each checked to lie inside the next.
  Status read() {
    if (Status s = read_buffers(); !s) return s;
    if (Status s = read_views(); !s) return s;
    return read_accessors();
  }

  // The components of FLOAT accessor `index`, element after element (zeros without a view).
  Result<std::vector<float>> floats(std::size_t index) const {
    const std::string what = "GLB accessor " + std::to_string(index);
    if (index >= accessors_.size()) return parse_error(what + " does not exist");
    const Accessor& a = accessors_[index];
    if (a.component_type != 5126) return parse_error(what + " is not of FLOAT components");
    std::vector<float> out(a.count * a.components, 0.0f);
    if (!a.view) return out;
    const std::span<const std::uint8_t> data = views_[*a.view].data;
    for (std::uint64_t i = 0; i < a.count; ++i) {
      std::memcpy(out.data() + i * a.components, data.data() + a.offset + i * a.stride,
                  a.components * sizeof(float));
    }
    return out;
  }

 private:
  Status read_buffers() {
    const Result<std::span<const JsonValue>> buffers = array_member(gltf_, "buffers", "GLB");
    if (!buffers) return buffers.status();
    for (std::size_t i = 0; i < buffers->size(); ++i) {
      const JsonValue& buffer = (*buffers)[i];
      const std::string what = "GLB buffer " + std::to_string(i);
      const Result<std::uint64_t> length = size_member(buffer, "byteLength", what);
      if (!length) return length.status();
      const JsonValue* uri = buffer.find("uri");
      if (uri == nullptr && i == 0 && bin_) {
        if (*length > bin_->size()) return parse_error(what + " is longer than the BIN chunk");
        buffers_.push_back(bin_->first(*length));
        continue;
      }
      if (uri == nullptr) return parse_error(what + " has no data (no BIN chunk and no uri)");
      // check_glb_container refused every uri but base64 data: URIs.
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

  Status read_views() {
    const Result<std::span<const JsonValue>> views = array_member(gltf_, "bufferViews", "GLB");
    if (!views) return views.status();
    for (std::size_t i = 0; i < views->size(); ++i) {
      const JsonValue& view = (*views)[i];
      const std::string what = "GLB bufferView " + std::to_string(i);
      const Result<std::uint64_t> buffer = size_member(view, "buffer", what);
      if (!buffer) return buffer.status();
      if (*buffer >= buffers_.size()) return parse_error(what + " names a missing buffer");
      const Result<std::uint64_t> offset = size_member(view, "byteOffset", what, 0);
      const Result<std::uint64_t> length = size_member(view, "byteLength", what);
      const Result<std::uint64_t> stride = size_member(view, "byteStride", what, 0);
      for (const auto* r : {&offset, &length, &stride}) {
        if (!*r) return r->status();
      }
      const std::span<const std::uint8_t> data = buffers_[*buffer];
      if (*offset + *length > data.size()) {
        const bool in_bin = *buffer == 0 && bin_ && data.data() == bin_->data();
        return parse_error(what + " lies outside buffer " + std::to_string(*buffer) +
                           (in_bin ? " (the BIN chunk)" : ""));
      }
      // tinygltf's rule: 0 (tightly packed) or a multiple of 4 up to 252.
      if (*stride % 4 != 0 || *stride > 252) {
        return parse_error(what + " has an invalid byteStride");
      }
      views_.push_back({data.subspan(*offset, *length), *stride});
    }
    return Status::ok();
  }

  Status read_accessors() {
    const Result<std::span<const JsonValue>> accessors = array_member(gltf_, "accessors", "GLB");
    if (!accessors) return accessors.status();
    for (std::size_t i = 0; i < accessors->size(); ++i) {
      const JsonValue& json = (*accessors)[i];
      const std::string what = "GLB accessor " + std::to_string(i);
      if (json.find("sparse") != nullptr) {
        return unsupported(what + " is sparse; sparse accessors are not supported");
      }
      Accessor a;
      const Result<std::uint64_t> type = size_member(json, "componentType", what);
      if (!type) return type.status();
      a.component_type = static_cast<std::int64_t>(*type);
      const std::uint64_t size = component_size(a.component_type);
      if (size == 0) return parse_error(what + " has an unsupported componentType");
      const JsonValue* shape = json.find("type");
      a.components = shape == nullptr ? 0 : component_count(shape->text);
      if (a.components == 0) return parse_error(what + " has no valid type");
      const Result<std::uint64_t> count = size_member(json, "count", what);
      const Result<std::uint64_t> offset = size_member(json, "byteOffset", what, 0);
      if (!count) return count.status();
      if (!offset) return offset.status();
      a.count = *count;
      a.offset = *offset;
      const std::uint64_t element = a.components * size;
      a.stride = element;
      if (json.find("bufferView") != nullptr) {
        const Result<std::uint64_t> view = size_member(json, "bufferView", what);
        if (!view) return view.status();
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

  Status check_primitives() const {
    const Result<std::span<const JsonValue>> meshes = array_member(gltf_, "meshes", "GLB");
    if (!meshes) return meshes.status();
    for (std::size_t m = 0; m < meshes->size(); ++m) {
      const std::string what_mesh = "GLB mesh " + std::to_string(m);
      const Result<std::span<const JsonValue>> primitives =
          array_member((*meshes)[m], "primitives", what_mesh);
      if (!primitives) return primitives.status();
      for (std::size_t p = 0; p < primitives->size(); ++p) {
        const std::string what = what_mesh + " primitive " + std::to_string(p);
        if (Status s = check_primitive((*primitives)[p], what); !s) return s;
      }
    }
    return Status::ok();
  }

  // The accessor member `key` of `json` names: nullptr when absent, an error when missing.
  Result<const Accessor*> accessor_member(const JsonValue& json, std::string_view key,
                                          const std::string& what) const {
    if (json.find(key) == nullptr) return static_cast<const Accessor*>(nullptr);
    const Result<std::uint64_t> index = size_member(json, key, what);
    if (!index) return index.status();
    if (*index >= accessors_.size()) {
      return parse_error(what + " names a missing accessor (" + std::to_string(*index) + ")");
    }
    return &accessors_[*index];
  }

  Status check_primitive(const JsonValue& primitive, const std::string& what) const {
    const JsonValue* attributes = primitive.find("attributes");
    if (attributes == nullptr || !attributes->is_object()) {
      return parse_error(what + " has no attributes object");
    }
    std::optional<std::uint64_t> count;
    for (const std::string& name : attributes->keys) {
      const Result<const Accessor*> a = accessor_member(*attributes, name, what + " " + name);
      if (!a) return a.status();
      if (count && (*a)->count != *count) {
        return parse_error(what + " has attributes of different counts (" + name + ": " +
                           std::to_string((*a)->count) + ", others: " + std::to_string(*count) +
                           ")");
      }
      count = (*a)->count;
    }
    const Result<const Accessor*> indices = accessor_member(primitive, "indices", what);
    if (!indices) return indices.status();
    const JsonValue* extensions = primitive.find("extensions");
    const bool compressed =
        extensions != nullptr && extensions->find("KHR_draco_mesh_compression") != nullptr;
    if (compressed || !count || *indices == nullptr) return Status::ok();
    return check_indices(**indices, *count, what);
  }

  // Every index value is below `count`, the number of vertices of the primitive's attributes.
  Status check_indices(const Accessor& indices, std::uint64_t count,
                       const std::string& what) const {
    const std::uint64_t size = component_size(indices.component_type);
    if (indices.components != 1 || indices.component_type == 5120 ||
        indices.component_type == 5122 || indices.component_type == 5126) {
      return parse_error(what + " has indices that are not unsigned integer scalars");
    }
    if (!indices.view) return parse_error(what + " has indices without a bufferView");
    const std::span<const std::uint8_t> data = views_[*indices.view].data;
    for (std::uint64_t i = 0; i < indices.count; ++i) {
      const std::uint64_t at = indices.offset + i * indices.stride;
      std::uint64_t value = 0;
      for (std::uint64_t b = 0; b < size; ++b) value |= std::uint64_t{data[at + b]} << (8 * b);
      if (value >= count) {
        return parse_error(what + " has index " + std::to_string(value) + " (at position " +
                           std::to_string(i) + "), past the " + std::to_string(count) +
                           " vertices of its attributes");
      }
    }
    return Status::ok();
  }

  const JsonValue& gltf_;
  std::optional<std::span<const std::uint8_t>> bin_;
  std::vector<std::vector<std::uint8_t>> decoded_;  // data: URI buffers
  std::vector<std::span<const std::uint8_t>> buffers_;
  std::vector<View> views_;
  std::vector<Accessor> accessors_;
};

}  // namespace

Status check_glb_accessors(const JsonValue& gltf,
                           std::optional<std::span<const std::uint8_t>> bin) {
  return Checker(gltf, bin).run();
}

Result<std::vector<float>> read_float_accessor(const JsonValue& gltf,
                                               std::optional<std::span<const std::uint8_t>> bin,
                                               std::size_t index) {
  Checker checker(gltf, bin);
  if (Status s = checker.read(); !s) return s;
  return checker.floats(index);
}

}  // namespace tp::detail
