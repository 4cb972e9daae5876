// check_glb_self_contained: GLB header and JSON chunk walk, see glb_container.h.
#include "glb_container.h"

#include <cstring>
#include <optional>
#include <string>
#include <string_view>

namespace tp::detail {
namespace {

std::uint32_t read_u32(std::span<const std::uint8_t> bytes, std::size_t at) {
  return static_cast<std::uint32_t>(bytes[at]) | static_cast<std::uint32_t>(bytes[at + 1]) << 8 |
         static_cast<std::uint32_t>(bytes[at + 2]) << 16 |
         static_cast<std::uint32_t>(bytes[at + 3]) << 24;
}

int hex_digit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

// Decodes the JSON string starting after the opening quote at `pos`; leaves `pos` after the
// closing quote. Code points above ASCII are kept only as a marker: "uri" and "data:" are ASCII.
std::optional<std::string> decode_string(std::string_view json, std::size_t& pos) {
  std::string out;
  while (pos < json.size()) {
    const char c = json[pos++];
    if (c == '"') return out;
    if (c != '\\') {
      out.push_back(c);
      continue;
    }
    if (pos >= json.size()) return std::nullopt;
    const char e = json[pos++];
    switch (e) {
      case 'u': {
        if (pos + 4 > json.size()) return std::nullopt;
        int code = 0;
        for (int i = 0; i < 4; ++i) {
          const int d = hex_digit(json[pos++]);
          if (d < 0) return std::nullopt;
          code = code * 16 + d;
        }
        out.push_back(code < 0x80 ? static_cast<char>(code) : '\x80');
        break;
      }
      case 'b':
        out.push_back('\b');
        break;
      case 'f':
        out.push_back('\f');
        break;
      case 'n':
        out.push_back('\n');
        break;
      case 'r':
        out.push_back('\r');
        break;
      case 't':
        out.push_back('\t');
        break;
      default:
        out.push_back(e);
        break;
    }
  }
  return std::nullopt;
}

}  // namespace

Status check_glb_self_contained(std::span<const std::uint8_t> bytes) {
  constexpr std::uint32_t kJsonChunk = 0x4E4F534A;  // "JSON"
  if (bytes.size() < 20 || std::memcmp(bytes.data(), "glTF", 4) != 0) {
    return parse_error("not a GLB file (no 'glTF' header)");
  }
  if (read_u32(bytes, 4) != 2) return unsupported("only glTF 2.0 GLB files are supported");
  const std::uint32_t json_length = read_u32(bytes, 12);
  if (read_u32(bytes, 16) != kJsonChunk || json_length > bytes.size() - 20) {
    return parse_error("the GLB file is truncated or has no JSON chunk");
  }
  const std::string_view json(reinterpret_cast<const char*>(bytes.data()) + 20, json_length);
  const auto skip_space = [&json](std::size_t& pos) {
    while (pos < json.size() && std::strchr(" \t\r\n", json[pos]) != nullptr) ++pos;
  };
  for (std::size_t pos = 0; pos < json.size();) {
    if (json[pos++] != '"') continue;
    const std::optional<std::string> key = decode_string(json, pos);
    if (!key) return parse_error("the GLB JSON chunk has an unterminated string");
    if (*key != "uri") continue;
    skip_space(pos);
    if (pos >= json.size() || json[pos] != ':') continue;  // "uri" was a value, not a key
    ++pos;
    skip_space(pos);
    if (pos >= json.size() || json[pos] != '"') continue;
    ++pos;
    const std::optional<std::string> uri = decode_string(json, pos);
    if (!uri) return parse_error("the GLB JSON chunk has an unterminated string");
    if (uri->rfind("data:", 0) != 0) {
      return unsupported("the GLB refers to an external file ('" + uri->substr(0, 80) +
                         "'); only self-contained GLB files are accepted");
    }
  }
  return Status::ok();
}

}  // namespace tp::detail
