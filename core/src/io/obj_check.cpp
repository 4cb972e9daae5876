// The OBJ and STL checks and the read-count comparison; see mesh_file_checks.h.
#include <cmath>
#include <cstdlib>
#include <string>

#include "io/mesh_file_checks.h"
#include "io/text_tokens.h"

namespace tp::detail {
namespace {

// The vertex line error, or ok: three numbers strtod reads as OpenMesh's OBJ reader does.
Status check_obj_vertex(std::string_view line, std::size_t start, std::int64_t vertex,
                        std::size_t line_number) {
  const std::string values(line.substr(start + 2));
  const char* cursor = values.c_str();
  for (int k = 0; k < 3; ++k) {
    char* end = nullptr;
    const double x = std::strtod(cursor, &end);
    if (end == cursor || !std::isfinite(x)) {
      return invalid_argument(
          "vertex " + std::to_string(vertex) + " (0-based, line " + std::to_string(line_number) +
          ") does not have three finite coordinates: '" + values.substr(0, 80) + "'");
    }
    cursor = end;
  }
  return Status::ok();
}

bool valid_obj_face(const std::vector<std::string_view>& t) {
  bool good = t.size() >= 4;
  for (std::size_t k = 1; good && k < t.size(); ++k) {
    const std::optional<std::int64_t> v = integer(t[k].substr(0, t[k].find('/')));
    good = v.has_value() && *v != 0;
  }
  return good;
}

}  // namespace

Status check_obj(std::span<const std::uint8_t> bytes) {
  Status vertex_error, face_error;
  std::int64_t vertex = 0;
  for_each_line(as_text(bytes), [&](std::string_view line, std::size_t line_number) {
    line = line.substr(0, line.find('#'));
    const std::size_t start = line.find_first_not_of(" \t");
    if (start != std::string_view::npos && line.size() >= start + 2 && line[start] == 'v' &&
        (line[start + 1] == ' ' || line[start + 1] == '\t')) {
      if (vertex_error) vertex_error = check_obj_vertex(line, start, vertex, line_number);
      ++vertex;
      return vertex_error.is_ok();
    }
    const std::vector<std::string_view> t = tokens(line);
    if (face_error && !t.empty() && t[0] == "f" && !valid_obj_face(t)) {
      face_error = parse_error("OBJ line " + std::to_string(line_number) +
                               ": a face needs three or more vertex indices (1-based, or "
                               "negative): '" +
                               std::string(line.substr(0, 80)) + "'");
    }
    return true;
  });
  return vertex_error ? face_error : vertex_error;
}

bool is_binary_stl(std::span<const std::uint8_t> bytes) {
  if (bytes.size() < 84) return false;
  std::uint32_t triangles = 0;
  for (int i = 3; i >= 0; --i) triangles = triangles << 8 | bytes[80 + static_cast<std::size_t>(i)];
  return bytes.size() == 84 + 50 * static_cast<std::uint64_t>(triangles);
}

Status check_counts_read(const char* format, const DeclaredCounts& declared,
                         std::int64_t vertices_read, std::int64_t polygons_read) {
  const auto mismatch = [&](const char* what, std::int64_t expected, std::int64_t read) {
    return parse_error(std::string("the ") + format + " header declares " +
                       std::to_string(expected) + " " + what + " but " + std::to_string(read) +
                       " could be read: the file is truncated or corrupt");
  };
  if (vertices_read != declared.vertices) {
    return mismatch("vertices", declared.vertices, vertices_read);
  }
  if (polygons_read != declared.faces) return mismatch("faces", declared.faces, polygons_read);
  return Status::ok();
}

}  // namespace tp::detail
