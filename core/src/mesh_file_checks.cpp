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

}  // namespace tp::detail
