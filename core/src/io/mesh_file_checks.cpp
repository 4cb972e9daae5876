// Header and line checks for OFF, PLY, OBJ and STL bytes; see mesh_file_checks.h.
#include "io/mesh_file_checks.h"

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

namespace tp::detail {
namespace {

std::string_view as_text(std::span<const std::uint8_t> bytes) {
  return {reinterpret_cast<const char*>(bytes.data()), bytes.size()};
}

// Calls `line_fn(line, line_number)` for every line with its comment ('#...') removed.
template <typename Fn>
void for_each_line(std::string_view text, Fn&& line_fn) {
  std::size_t line_number = 0;
  for (std::size_t begin = 0; begin < text.size();) {
    std::size_t end = text.find('\n', begin);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(begin, end - begin);
    line = line.substr(0, line.find('#'));
    if (!line_fn(line, ++line_number)) return;
    begin = end + 1;
  }
}

bool blank(std::string_view line) {
  return line.find_first_not_of(" \t\r\f\v") == std::string_view::npos;
}

Status count_mismatch(const char* format, const char* what, std::int64_t declared,
                      std::int64_t read) {
  return parse_error(std::string("the ") + format + " header declares " + std::to_string(declared) +
                     " " + what + " but " + std::to_string(read) +
                     " could be read: the file is truncated or corrupt");
}

// OFF keywords: [ST][C][N][4][n]OFF, optionally followed by BINARY.
bool off_keyword(std::string_view keyword) {
  if (keyword.size() < 3 || keyword.substr(keyword.size() - 3) != "OFF") return false;
  std::string_view prefix = keyword.substr(0, keyword.size() - 3);
  for (std::string_view part : {"ST", "C", "N", "4", "n"}) {
    if (prefix.substr(0, part.size()) == part) prefix.remove_prefix(part.size());
  }
  return prefix.empty();
}

Status check_off(std::string_view text, std::int64_t vertices_read, std::int64_t polygons_read) {
  // Header: a keyword ending in "OFF", then the vertex, face and edge counts.
  std::istringstream header{std::string(text.substr(0, std::min<std::size_t>(text.size(), 4096)))};
  std::string keyword;
  header >> keyword;
  if (keyword.size() < 3 || keyword.compare(keyword.size() - 3, 3, "OFF") != 0 ||
      keyword.find('n') != std::string::npos) {
    return Status::ok();  // OpenMesh accepted an OFF variant this check does not know
  }
  std::string token;
  header >> token;
  if (token == "BINARY") return Status::ok();
  std::int64_t nv = 0;
  std::int64_t nf = 0;
  std::istringstream counts(token);
  if (!(counts >> nv) || !(header >> nf)) return parse_error("the OFF header has no counts");
  if (vertices_read != nv) return count_mismatch("OFF", "vertices", nv, vertices_read);
  if (polygons_read != nf) return count_mismatch("OFF", "faces", nf, polygons_read);
  // OpenMesh repeats the last values when lines are missing: every element needs its own line.
  std::int64_t content_lines = 0;
  bool counts_seen = false;
  for_each_line(text, [&](std::string_view line, std::size_t) {
    if (blank(line)) return true;
    if (counts_seen) {
      ++content_lines;
    } else {
      counts_seen = line.find_first_of("0123456789") != std::string_view::npos;
    }
    return true;
  });
  if (content_lines < nv + nf) {
    return parse_error("the OFF file has " + std::to_string(content_lines) +
                       " vertex and face lines but its header declares " + std::to_string(nv + nf) +
                       ": the file is truncated");
  }
  return Status::ok();
}

Status check_ply(std::string_view text, std::int64_t vertices_read, std::int64_t polygons_read) {
  std::optional<std::int64_t> nv;
  std::int64_t nf = 0;
  for_each_line(text, [&](std::string_view line, std::size_t) {
    std::istringstream words{std::string(line)};
    std::string first;
    std::string element;
    std::int64_t count = 0;
    words >> first;
    if (first == "end_header") return false;
    if (first == "element" && words >> element >> count) {
      if (element == "vertex") nv = count;
      if (element == "face") nf = count;
    }
    return true;
  });
  if (!nv) return Status::ok();
  if (vertices_read != *nv) return count_mismatch("PLY", "vertices", *nv, vertices_read);
  if (polygons_read != nf) return count_mismatch("PLY", "faces", nf, polygons_read);
  return Status::ok();
}

}  // namespace

bool is_binary_stl(std::span<const std::uint8_t> bytes) {
  if (bytes.size() < 84) return false;
  std::uint32_t triangles = 0;
  for (int i = 3; i >= 0; --i) triangles = triangles << 8 | bytes[80 + static_cast<std::size_t>(i)];
  return bytes.size() == 84 + 50 * static_cast<std::uint64_t>(triangles);
}

Status check_obj_vertex_lines(std::span<const std::uint8_t> bytes) {
  Status status;
  std::int64_t vertex = 0;
  for_each_line(as_text(bytes), [&](std::string_view line, std::size_t line_number) {
    const std::size_t start = line.find_first_not_of(" \t");
    if (start == std::string_view::npos || line.size() < start + 2 || line[start] != 'v' ||
        (line[start + 1] != ' ' && line[start + 1] != '\t')) {
      return true;
    }
    const std::string values(line.substr(start + 2));
    const char* cursor = values.c_str();
    for (int k = 0; k < 3; ++k) {
      char* end = nullptr;
      const double x = std::strtod(cursor, &end);
      if (end == cursor || !std::isfinite(x)) {
        status = invalid_argument(
            "vertex " + std::to_string(vertex) + " (0-based, line " + std::to_string(line_number) +
            ") does not have three finite coordinates: '" + values.substr(0, 80) + "'");
        return false;
      }
      cursor = end;
    }
    ++vertex;
    return true;
  });
  return status;
}

Status check_reader_counts(std::span<const std::uint8_t> bytes, MeshFormat format,
                           std::int64_t vertices_read, std::int64_t polygons_read) {
  if (format == MeshFormat::kOff) return check_off(as_text(bytes), vertices_read, polygons_read);
  if (format == MeshFormat::kPly) return check_ply(as_text(bytes), vertices_read, polygons_read);
  return Status::ok();
}

Status check_off_header(std::span<const std::uint8_t> bytes) {
  const std::string_view text = as_text(bytes);
  // The keyword on the first line (OpenMesh discards that line whatever it holds).
  const std::size_t pos = std::min(text.find_first_not_of(" \t\r\f\v"), text.size());
  const std::size_t end = std::min(text.find_first_of(" \t\r\n", pos), text.size());
  if (!off_keyword(text.substr(pos, end - pos))) {
    return parse_error("not an OFF file (the first line must be the OFF keyword)");
  }
  const std::size_t after = text.find_first_not_of(" \t\r\n", end);
  const auto size = static_cast<std::int64_t>(bytes.size());
  if (after != std::string_view::npos && text.substr(after, 6) == "BINARY") {
    // OpenMesh's binary OFF reader loops over whatever counts and corner counts the data holds
    // (read in one byte order whatever the file's), so a few bytes make it spin for minutes.
    return unsupported("binary OFF is not supported; use ASCII OFF, PLY, OBJ, STL, DRC or GLB");
  }
  // ASCII: the counts must be plausible for the file's size (a vertex line takes at least
  // 6 bytes, a face line at least 8), or OpenMesh would loop over data that is not there.
  std::istringstream counts{
      std::string(text.substr(end, std::min<std::size_t>(text.size() - end, 256)))};
  std::int64_t nv = -1, nf = -1;
  if (!(counts >> nv >> nf) || nv < 0 || nf < 0) return parse_error("the OFF header has no counts");
  if (nv > size / 6 || nf > size / 8) {
    return parse_error("the OFF header declares " + std::to_string(nv) + " vertices and " +
                       std::to_string(nf) + " faces, more than " + std::to_string(size) +
                       " bytes can hold");
  }
  return Status::ok();
}

namespace {

// Whitespace-separated tokens of a line.
std::vector<std::string_view> tokens(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t pos = 0;
  while (true) {
    pos = line.find_first_not_of(" \t\r\f\v", pos);
    if (pos == std::string_view::npos) return out;
    const std::size_t end = std::min(line.find_first_of(" \t\r\f\v", pos), line.size());
    out.push_back(line.substr(pos, end - pos));
    pos = end;
  }
}

std::optional<std::int64_t> integer(std::string_view token) {
  if (token.empty() || token.size() > 18) return std::nullopt;
  std::int64_t value = 0;
  std::size_t i = token[0] == '-' || token[0] == '+' ? 1 : 0;
  if (i == token.size()) return std::nullopt;
  for (; i < token.size(); ++i) {
    if (token[i] < '0' || token[i] > '9') return std::nullopt;
    value = value * 10 + (token[i] - '0');
  }
  return token[0] == '-' ? -value : value;
}

// A token read as a number in full: an optional sign, then digits, point and exponent, or
// "inf" / "nan" (OpenMesh reads those too; the non-finite value is refused after reading,
// naming the vertex).
std::optional<double> number(std::string_view token) {
  if (!token.empty() && token[0] == '+') token.remove_prefix(1);
  if (token.empty() || token[0] == '+') return std::nullopt;
  double value = 0;
  const auto [end, error] = std::from_chars(token.data(), token.data() + token.size(), value);
  if (error != std::errc() || end != token.data() + token.size()) return std::nullopt;
  return value;
}

}  // namespace

Status check_obj_face_lines(std::span<const std::uint8_t> bytes) {
  Status status;
  for_each_line(as_text(bytes), [&](std::string_view line, std::size_t line_number) {
    const std::vector<std::string_view> t = tokens(line);
    if (t.empty() || t[0] != "f") return true;
    bool good = t.size() >= 4;
    for (std::size_t k = 1; good && k < t.size(); ++k) {
      const std::optional<std::int64_t> v = integer(t[k].substr(0, t[k].find('/')));
      good = v.has_value() && *v != 0;
    }
    if (!good) {
      status = parse_error("OBJ line " + std::to_string(line_number) +
                           ": a face needs three or more vertex indices (1-based, or negative): '" +
                           std::string(line.substr(0, 80)) + "'");
    }
    return good;
  });
  return status;
}

// OpenMesh's ASCII OFF reader (9.0) discards the keyword line, reads the three counts with
// operator>>, reads each vertex's 3 coordinates (and 3 normal components for NOFF) with >>
// and drops the rest of its line, then reads every face's corner count and corners with >>
// (as we drive it, it never reads face colours, even for COFF). Anything it would read
// differently from the file's evident layout is refused here, so that what it reads is what the
// file says: counts on the keyword line or fewer than three counts (it would take vertex
// coordinates as counts), non-numeric coordinates, and face lines with other than exactly their
// corners (a stray value becomes the next face's corner count: "-9.18" read as an unsigned
// count of four billion corners).
Status check_off_elements(std::span<const std::uint8_t> bytes) {
  const std::string_view text = as_text(bytes);
  // Lines as OpenMesh meets them: the keyword must be the very first line (it discards exactly
  // one line), blank lines are skipped (>> skips them) and '#' is data (it knows no comments:
  // a comment where a number belongs leaves its stream failed and its counts uninitialised).
  std::vector<std::vector<std::string_view>> lines;
  for (std::size_t begin = 0; begin < text.size();) {
    std::size_t end = text.find('\n', begin);
    if (end == std::string_view::npos) end = text.size();
    std::vector<std::string_view> t = tokens(text.substr(begin, end - begin));
    if (!t.empty() || begin == 0) lines.push_back(std::move(t));
    begin = end + 1;
  }
  if (lines.empty() || lines[0].empty() || !off_keyword(lines[0][0])) {
    return parse_error("not an OFF file (the first line must be the OFF keyword)");
  }
  const std::string_view keyword = lines[0][0];
  if (keyword.find_first_of("4n") != std::string_view::npos) {
    // OpenMesh has no reader for them (its own check refuses them) but reads them as 3D if told.
    return unsupported("OFF files with 4D or n-dimensional vertices ('" + std::string(keyword) +
                       "') are not supported");
  }
  if (lines[0].size() > 1) {
    return parse_error("the OFF counts must be on their own line after the '" +
                       std::string(keyword) + "' keyword");
  }
  if (lines.size() < 2 || lines[1].size() != 3 || !integer(lines[1][2]))
    return parse_error("the OFF header needs a line of three counts: vertices, faces, edges");
  const std::optional<std::int64_t> nv = integer(lines[1][0]), nf = integer(lines[1][1]);
  if (!nv || !nf || *nv < 0 || *nf < 0) return parse_error("the OFF header has no counts");
  const std::size_t numbers_per_vertex =
      keyword.find('N') != std::string_view::npos ? 6 : 3;  // NOFF: a normal after the point
  std::size_t row = 2;
  for (std::int64_t v = 0; v < *nv; ++v, ++row) {
    if (row >= lines.size())
      return parse_error("the OFF file ends after " + std::to_string(v) + " vertices");
    const auto& t = lines[row];
    bool good = t.size() >= numbers_per_vertex;
    for (std::size_t c = 0; good && c < numbers_per_vertex; ++c) good = number(t[c]).has_value();
    if (!good) {
      return parse_error("OFF vertex " + std::to_string(v) + " does not start with " +
                         std::to_string(numbers_per_vertex) + " numbers");
    }
  }
  for (std::int64_t f = 0; f < *nf; ++f, ++row) {
    if (row >= lines.size())
      return parse_error("the OFF file ends after " + std::to_string(f) + " faces");
    const auto& t = lines[row];
    const std::optional<std::int64_t> k = integer(t[0]);
    const auto corners = static_cast<std::size_t>(k.value_or(0));
    bool good = k && *k >= 1 && *k <= *nv && t.size() == corners + 1;
    for (std::size_t c = 1; good && c <= corners; ++c) {
      good = integer(t[c]).has_value();  // the range is checked after reading, naming the face
    }
    if (!good) {
      return parse_error("OFF face " + std::to_string(f) + " must give a corner count from 1 to " +
                         std::to_string(*nv) +
                         " and exactly that many vertex indices (face colours are not read)");
    }
  }
  return Status::ok();
}

namespace {

// Offset of the first line reading "end_header" (surrounding blanks and '\r' allowed), or npos.
std::size_t end_header_line(std::string_view text) {
  for (std::size_t begin = 0; begin < text.size() && begin <= 65536;) {
    std::size_t end = text.find('\n', begin);
    if (end == std::string_view::npos) end = text.size();
    const std::vector<std::string_view> t = tokens(text.substr(begin, end - begin));
    if (t.size() == 1 && t[0] == "end_header") return begin;
    begin = end + 1;
  }
  return std::string_view::npos;
}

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

std::span<const std::uint8_t> as_bytes(std::string_view text) {
  return {reinterpret_cast<const std::uint8_t*>(text.data()), text.size()};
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

Status check_ply_header(std::span<const std::uint8_t> bytes) {
  const std::string_view text = as_text(bytes);
  // The header ends at the first line that is "end_header"; that text anywhere before it (in a
  // name or comment) is refused, so readers that look for the word and readers that look for
  // the line agree on where the data starts.
  const std::size_t header_end = end_header_line(text);
  if (text.substr(0, 3) != "ply" || header_end == std::string_view::npos || header_end > 65536 ||
      text.substr(0, header_end).find("end_header") != std::string_view::npos) {
    return parse_error("not a PLY file (no 'ply' ... 'end_header' header)");
  }
  const std::size_t body = text.find('\n', header_end);
  const std::int64_t body_bytes =
      body == std::string_view::npos ? 0 : static_cast<std::int64_t>(text.size() - body - 1);
  static const std::map<std::string_view, int> kTypeBytes = {
      {"char", 1},  {"uchar", 1},   {"int8", 1},   {"uint8", 1},  {"short", 2}, {"ushort", 2},
      {"int16", 2}, {"uint16", 2},  {"int", 4},    {"uint", 4},   {"int32", 4}, {"uint32", 4},
      {"float", 4}, {"float32", 4}, {"double", 8}, {"float64", 8}};
  bool binary = false, big_endian = false, format_seen = false, in_element = false,
       vertex_element_seen = false;
  std::int64_t elements_bytes = 0, element_count = 0, element_record = 0;
  std::vector<PlyElement> elements;
  Status status;
  std::size_t line_number = 0;
  for (std::size_t begin = 0; begin < header_end;) {
    std::size_t end = text.find('\n', begin);
    if (end == std::string_view::npos || end > header_end) end = header_end;
    const std::vector<std::string_view> t = tokens(text.substr(begin, end - begin));
    begin = end + 1;
    if (++line_number == 1 || t.empty() || t[0] == "comment" || t[0] == "obj_info") continue;
    const std::string where = "PLY header line " + std::to_string(line_number);
    if (t[0] == "format") {
      if (t.size() != 3 ||
          (t[1] != "ascii" && t[1] != "binary_little_endian" && t[1] != "binary_big_endian") ||
          t[2] != "1.0") {
        return parse_error(where +
                           ": expected 'format ascii|binary_little_endian|binary_big_endian 1.0'");
      }
      binary = t[1] != "ascii";
      big_endian = t[1] == "binary_big_endian";
      format_seen = true;
    } else if (t[0] == "element") {
      const std::optional<std::int64_t> count = t.size() == 3 ? integer(t[2]) : std::nullopt;
      if (!count || *count < 0) return parse_error(where + ": expected 'element NAME COUNT'");
      vertex_element_seen = vertex_element_seen || t[1] == "vertex";
      in_element = true;
      elements_bytes += element_count * element_record;
      element_count = *count;
      element_record = 0;
      elements.push_back({std::string(t[1]), *count, {}});
    } else if (t[0] == "property") {
      // OpenMesh's header reader crashes on a property that belongs to no element.
      if (!in_element) return parse_error(where + ": a property before any element");
      const bool list = t.size() == 5 && t[1] == "list";
      if (list ? !(kTypeBytes.count(t[2]) && kTypeBytes.count(t[3]))
               : !(t.size() == 3 && kTypeBytes.count(t[1]))) {
        return parse_error(where +
                           ": expected 'property TYPE NAME' or 'property list TYPE TYPE NAME'");
      }
      // Smallest record: the list's count alone (binary) or one digit and a space (ASCII).
      element_record += binary ? kTypeBytes.at(list ? t[2] : t[1]) : 2;
      PlyProperty property;
      property.list = list;
      property.count_bytes = list ? kTypeBytes.at(t[2]) : 0;
      property.count_signed = list && (t[2][0] != 'u');
      property.count_float = list && (t[2][0] == 'f' || t[2][0] == 'd');
      property.item_bytes = kTypeBytes.at(list ? t[3] : t[1]);
      elements.back().properties.push_back(property);
    } else {
      return parse_error(where + ": unknown keyword '" + std::string(t[0].substr(0, 40)) + "'");
    }
  }
  if (!format_seen) return parse_error("the PLY header has no format line");
  if (!vertex_element_seen) return parse_error("the PLY header has no 'element vertex' line");
  elements_bytes += element_count * element_record;
  if (elements_bytes > body_bytes) {
    return parse_error("the PLY header declares more elements than its " +
                       std::to_string(body_bytes) + " bytes of data can hold");
  }
  if (!status) return status;
  const std::string_view data = body == std::string_view::npos ? "" : text.substr(body + 1);
  return binary ? check_ply_binary_body(as_bytes(data), elements, big_endian)
                : check_ply_ascii_body(data, elements);
}

}  // namespace tp::detail
