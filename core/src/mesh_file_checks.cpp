// Header and line checks for OFF, PLY, OBJ and STL bytes; see mesh_file_checks.h.
#include "mesh_file_checks.h"

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>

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

std::uint32_t big_endian_u32(const std::uint8_t* p) {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) |
         std::uint32_t{p[3]};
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
  std::size_t pos = 0;
  // Leading blank and comment lines.
  while (pos < text.size()) {
    const std::size_t next = text.find_first_not_of(" \t\r\n\f\v", pos);
    if (next == std::string_view::npos || text[next] != '#') {
      pos = next == std::string_view::npos ? text.size() : next;
      break;
    }
    pos = text.find('\n', next);
    if (pos == std::string_view::npos) pos = text.size();
  }
  const std::size_t end = std::min(text.find_first_of(" \t\r\n", pos), text.size());
  if (!off_keyword(text.substr(pos, end - pos))) {
    return parse_error("not an OFF file (no OFF keyword at the start)");
  }
  const std::size_t after = text.find_first_not_of(" \t\r\n", end);
  const auto size = static_cast<std::int64_t>(bytes.size());
  if (after != std::string_view::npos && text.substr(after, 6) == "BINARY") {
    // Vertex, face and edge counts as 32-bit integers after the header line; every vertex
    // takes at least 12 bytes and every face at least 4.
    const std::size_t data = text.find('\n', after);
    if (data == std::string_view::npos || data + 13 > text.size()) {
      return parse_error("the binary OFF header is truncated");
    }
    const std::uint8_t* p = bytes.data() + data + 1;
    const std::uint32_t nv = big_endian_u32(p), nf = big_endian_u32(p + 4);
    const std::uint32_t nv_le = __builtin_bswap32(nv), nf_le = __builtin_bswap32(nf);
    auto fits = [&](std::uint64_t v, std::uint64_t f) {
      return v * 12 + f * 4 <= static_cast<std::uint64_t>(size);
    };
    if (!fits(nv, nf) && !fits(nv_le, nf_le)) {
      return parse_error("the binary OFF header declares more elements than the file can hold");
    }
    return Status::ok();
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

}  // namespace tp::detail
