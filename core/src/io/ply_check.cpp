// The PLY check: the header parsed once, then the data walked record by record against it;
// see mesh_file_checks.h.
#include <map>
#include <string>

#include "io/mesh_file_checks.h"
#include "io/text_tokens.h"

namespace tp::detail {
namespace {

struct PlyProperty {
  bool list = false;
  int count_bytes = 0;  // list count type size
  bool count_signed = false, count_float = false;
  int item_bytes = 0;  // scalar or list item type size
};
struct PlyElement {
  std::string name;
  std::int64_t count = 0;
  std::vector<PlyProperty> properties;
};
struct PlyHeader {
  bool binary = false, big_endian = false, format_seen = false;
  std::vector<PlyElement> elements;
  // Smallest size of the data the elements need: a list's count alone (binary) or one digit
  // and a space (ASCII) per property.
  std::int64_t min_data_bytes() const;
};

const std::map<std::string_view, int>& type_bytes() {
  static const std::map<std::string_view, int> kTypeBytes = {
      {"char", 1},  {"uchar", 1},   {"int8", 1},   {"uint8", 1},  {"short", 2}, {"ushort", 2},
      {"int16", 2}, {"uint16", 2},  {"int", 4},    {"uint", 4},   {"int32", 4}, {"uint32", 4},
      {"float", 4}, {"float32", 4}, {"double", 8}, {"float64", 8}};
  return kTypeBytes;
}

std::int64_t PlyHeader::min_data_bytes() const {
  std::int64_t bytes = 0;
  for (const PlyElement& element : elements) {
    std::int64_t record = 0;
    for (const PlyProperty& p : element.properties) {
      record += binary ? (p.list ? p.count_bytes : p.item_bytes) : 2;
    }
    bytes += element.count * record;
  }
  return bytes;
}

// Offset of the first line reading "end_header" (surrounding blanks and '\r' allowed), or npos.
std::size_t end_header_line(std::string_view text) {
  std::size_t found = std::string_view::npos, begin = 0;
  for_each_line(text, [&](std::string_view line, std::size_t) {
    const std::vector<std::string_view> t = tokens(line);
    if (t.size() == 1 && t[0] == "end_header") found = begin;
    begin += line.size() + 1;
    return found == std::string_view::npos && begin <= 65536;
  });
  return found;
}

// One header line after the first ("ply"), added to `header`; kParseError naming the line.
Status read_ply_header_line(const std::vector<std::string_view>& t, const std::string& where,
                            PlyHeader& header) {
  if (t.empty() || t[0] == "comment" || t[0] == "obj_info") return Status::ok();
  if (t[0] == "format") {
    if (t.size() != 3 ||
        (t[1] != "ascii" && t[1] != "binary_little_endian" && t[1] != "binary_big_endian") ||
        t[2] != "1.0") {
      return parse_error(where +
                         ": expected 'format ascii|binary_little_endian|binary_big_endian 1.0'");
    }
    header.binary = t[1] != "ascii";
    header.big_endian = t[1] == "binary_big_endian";
    header.format_seen = true;
  } else if (t[0] == "element") {
    const std::optional<std::int64_t> count = t.size() == 3 ? integer(t[2]) : std::nullopt;
    if (!count || *count < 0) return parse_error(where + ": expected 'element NAME COUNT'");
    header.elements.push_back({std::string(t[1]), *count, {}});
  } else if (t[0] == "property") {
    // OpenMesh's header reader crashes on a property that belongs to no element.
    if (header.elements.empty()) return parse_error(where + ": a property before any element");
    const auto& types = type_bytes();
    const bool list = t.size() == 5 && t[1] == "list";
    if (list ? !(types.count(t[2]) && types.count(t[3])) : !(t.size() == 3 && types.count(t[1]))) {
      return parse_error(where +
                         ": expected 'property TYPE NAME' or 'property list TYPE TYPE NAME'");
    }
    PlyProperty property;
    property.list = list;
    property.count_bytes = list ? types.at(t[2]) : 0;
    property.count_signed = list && (t[2][0] != 'u');
    property.count_float = list && (t[2][0] == 'f' || t[2][0] == 'd');
    property.item_bytes = types.at(list ? t[3] : t[1]);
    header.elements.back().properties.push_back(property);
  } else {
    return parse_error(where + ": unknown keyword '" + std::string(t[0].substr(0, 40)) + "'");
  }
  return Status::ok();
}

Status ply_short(const PlyElement& element, std::int64_t record) {
  return parse_error("the PLY data ends or is malformed at " + element.name + " " +
                     std::to_string(record) + " (of " + std::to_string(element.count) + ")");
}

// ASCII data as OpenMesh reads it, value by value with >>: every record on its own line, its
// scalars numbers, each list a count and that many numbers, nothing else on the line (a stray
// value would shift every later record; a shifted "-3" becomes a list of billions).
Status check_ply_ascii_body(std::string_view data, const std::vector<PlyElement>& elements) {
  std::size_t begin = 0;
  const auto next_line = [&]() -> std::optional<std::vector<std::string_view>> {
    while (begin < data.size()) {
      std::size_t end = data.find('\n', begin);
      if (end == std::string_view::npos) end = data.size();
      std::vector<std::string_view> t = tokens(data.substr(begin, end - begin));
      begin = end + 1;
      if (!t.empty()) return t;
    }
    return std::nullopt;
  };
  for (const PlyElement& element : elements) {
    for (std::int64_t r = 0; r < element.count; ++r) {
      const std::optional<std::vector<std::string_view>> t = next_line();
      if (!t) return ply_short(element, r);
      std::size_t at = 0;
      for (const PlyProperty& property : element.properties) {
        std::int64_t values = 1;
        if (property.list) {
          const std::optional<std::int64_t> n = at < t->size() ? integer((*t)[at]) : std::nullopt;
          if (!n || *n < 0) return ply_short(element, r);
          values = *n;
          ++at;
        }
        for (std::int64_t v = 0; v < values; ++v, ++at) {
          if (at >= t->size() || !number((*t)[at])) return ply_short(element, r);
        }
      }
      if (at != t->size()) return ply_short(element, r);
    }
  }
  return Status::ok();
}

// Binary data walked record by record: every list count readable, non-negative and within the
// bytes left, so the reader never runs past the data or allocates from a garbage count.
Status check_ply_binary_body(std::span<const std::uint8_t> data,
                             const std::vector<PlyElement>& elements, bool big_endian) {
  std::size_t at = 0;
  const auto read_count = [&](const PlyProperty& p) -> std::optional<std::int64_t> {
    if (p.count_float || at + static_cast<std::size_t>(p.count_bytes) > data.size()) {
      return std::nullopt;
    }
    std::uint64_t raw = 0;
    for (int i = 0; i < p.count_bytes; ++i) {
      const std::size_t byte =
          at + static_cast<std::size_t>(big_endian ? i : p.count_bytes - 1 - i);
      raw = (raw << 8) | data[byte];
    }
    at += static_cast<std::size_t>(p.count_bytes);
    const int bits = 8 * p.count_bytes;
    if (p.count_signed && (raw >> (bits - 1)) != 0) return std::nullopt;  // negative
    return static_cast<std::int64_t>(raw);
  };
  for (const PlyElement& element : elements) {
    for (std::int64_t r = 0; r < element.count; ++r) {
      for (const PlyProperty& property : element.properties) {
        std::int64_t values = 1;
        if (property.list) {
          const std::optional<std::int64_t> n = read_count(property);
          if (!n) return ply_short(element, r);
          values = *n;
        }
        const auto left = static_cast<std::int64_t>(data.size() - at);
        if (values > left / property.item_bytes) return ply_short(element, r);
        at += static_cast<std::size_t>(values * property.item_bytes);
      }
    }
  }
  return Status::ok();
}

}  // namespace

Result<DeclaredCounts> check_ply(std::span<const std::uint8_t> bytes) {
  const std::string_view text = as_text(bytes);
  // The header ends at the first line that is "end_header"; that text anywhere before it (in a
  // name or comment) is refused, so readers that look for the word and readers that look for
  // the line agree on where the data starts.
  const std::size_t header_end = end_header_line(text);
  if (text.substr(0, 3) != "ply" || header_end == std::string_view::npos || header_end > 65536 ||
      text.substr(0, header_end).find("end_header") != std::string_view::npos) {
    return parse_error("not a PLY file (no 'ply' ... 'end_header' header)");
  }
  PlyHeader header;
  Status status;
  for_each_line(text.substr(0, header_end), [&](std::string_view line, std::size_t number) {
    if (number > 1) {
      status =
          read_ply_header_line(tokens(line), "PLY header line " + std::to_string(number), header);
    }
    return status.is_ok();
  });
  if (!status) return status;
  if (!header.format_seen) return parse_error("the PLY header has no format line");
  DeclaredCounts counts;
  bool vertex_element_seen = false;
  for (const PlyElement& element : header.elements) {
    if (element.name == "vertex") counts.vertices = element.count;
    if (element.name == "face") counts.faces = element.count;
    vertex_element_seen = vertex_element_seen || element.name == "vertex";
  }
  if (!vertex_element_seen) return parse_error("the PLY header has no 'element vertex' line");
  const std::size_t body = text.find('\n', header_end);
  const std::string_view data = body == std::string_view::npos ? "" : text.substr(body + 1);
  if (header.min_data_bytes() > static_cast<std::int64_t>(data.size())) {
    return parse_error("the PLY header declares more elements than its " +
                       std::to_string(data.size()) + " bytes of data can hold");
  }
  const Status body_status =
      header.binary
          ? check_ply_binary_body({reinterpret_cast<const std::uint8_t*>(data.data()), data.size()},
                                  header.elements, header.big_endian)
          : check_ply_ascii_body(data, header.elements);
  if (!body_status) return body_status;
  return counts;
}

}  // namespace tp::detail
