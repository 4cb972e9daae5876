// The ASCII OFF check; see mesh_file_checks.h.
//
// OpenMesh's ASCII OFF reader (9.0) discards the keyword line, reads the three counts with
// operator>>, reads each vertex's 3 coordinates (and 3 normal components for NOFF) with >> and
// drops the rest of its line, then reads every face's corner count and corners with >> (as we
// drive it, it never reads face colours, even for COFF). It knows no comments: '#' is data, and
// a '#' where a number belongs leaves its stream failed and its counts uninitialised. Anything
// it would read differently from the file's evident layout is refused here, so that what it
// reads is what the file says: counts on the keyword line or fewer than three counts (it would
// take vertex coordinates as counts), non-numeric coordinates, and face lines with other than
// exactly their corners (a stray value becomes the next face's corner count: "-9.18" read as an
// unsigned count of four billion corners). Its binary reader loops over whatever counts and
// corner counts the data holds (read in one byte order whatever the file's), so a few bytes make
// it spin for minutes: binary OFF is refused.
#include <string>

#include "io/mesh_file_checks.h"
#include "io/text_tokens.h"

namespace tp::detail {
namespace {

using Line = std::vector<std::string_view>;

// OFF keywords: [ST][C][N][4][n]OFF.
bool off_keyword(std::string_view keyword) {
  if (keyword.size() < 3 || keyword.substr(keyword.size() - 3) != "OFF") return false;
  std::string_view prefix = keyword.substr(0, keyword.size() - 3);
  for (std::string_view part : {"ST", "C", "N", "4", "n"}) {
    if (prefix.substr(0, part.size()) == part) prefix.remove_prefix(part.size());
  }
  return prefix.empty();
}

// The lines as OpenMesh meets them: the first (the keyword's, which it discards) always, then
// every line with a token (>> skips blank ones).
std::vector<Line> off_lines(std::string_view text) {
  std::vector<Line> lines;
  for_each_line(text, [&](std::string_view line, std::size_t line_number) {
    Line t = tokens(line);
    if (!t.empty() || line_number == 1) lines.push_back(std::move(t));
    return true;
  });
  if (lines.empty()) lines.emplace_back();
  return lines;
}

// The n-th token after the keyword, across lines (as >> reads them), or empty.
std::string_view token_after_keyword(const std::vector<Line>& lines, std::size_t n) {
  for (std::size_t row = 0, k = 1; row < lines.size(); ++row, k = 0) {
    for (; k < lines[row].size(); ++k) {
      if (n-- == 0) return lines[row][k];
    }
  }
  return {};
}

Status check_off_elements(const std::vector<Line>& lines, const DeclaredCounts& counts,
                          std::size_t numbers_per_vertex) {
  std::size_t row = 2;
  for (std::int64_t v = 0; v < counts.vertices; ++v, ++row) {
    if (row >= lines.size())
      return parse_error("the OFF file ends after " + std::to_string(v) + " vertices");
    const Line& t = lines[row];
    bool good = t.size() >= numbers_per_vertex;
    for (std::size_t c = 0; good && c < numbers_per_vertex; ++c) good = number(t[c]).has_value();
    if (!good) {
      return parse_error("OFF vertex " + std::to_string(v) + " does not start with " +
                         std::to_string(numbers_per_vertex) + " numbers");
    }
  }
  for (std::int64_t f = 0; f < counts.faces; ++f, ++row) {
    if (row >= lines.size())
      return parse_error("the OFF file ends after " + std::to_string(f) + " faces");
    const Line& t = lines[row];
    const std::optional<std::int64_t> k = integer(t[0]);
    const auto corners = static_cast<std::size_t>(k.value_or(0));
    bool good = k && *k >= 1 && *k <= counts.vertices && t.size() == corners + 1;
    for (std::size_t c = 1; good && c <= corners; ++c) {
      good = integer(t[c]).has_value();  // the range is checked after reading, naming the face
    }
    if (!good) {
      return parse_error("OFF face " + std::to_string(f) + " must give a corner count from 1 to " +
                         std::to_string(counts.vertices) +
                         " and exactly that many vertex indices (face colours are not read)");
    }
  }
  return Status::ok();
}

}  // namespace

Result<DeclaredCounts> check_off(std::span<const std::uint8_t> bytes) {
  const std::vector<Line> lines = off_lines(as_text(bytes));
  if (lines[0].empty() || !off_keyword(lines[0][0])) {
    return parse_error("not an OFF file (the first line must be the OFF keyword)");
  }
  const std::string_view keyword = lines[0][0];
  if (token_after_keyword(lines, 0).substr(0, 6) == "BINARY") {
    return unsupported("binary OFF is not supported; use ASCII OFF, PLY, OBJ, STL, DRC or GLB");
  }
  // The counts, plausible for the file's size (a vertex line takes at least 6 bytes, a face
  // line at least 8), or OpenMesh would loop over data that is not there.
  const std::optional<std::int64_t> nv = integer(token_after_keyword(lines, 0));
  const std::optional<std::int64_t> nf = integer(token_after_keyword(lines, 1));
  if (!nv || !nf || *nv < 0 || *nf < 0) return parse_error("the OFF header has no counts");
  const auto size = static_cast<std::int64_t>(bytes.size());
  if (*nv > size / 6 || *nf > size / 8) {
    return parse_error("the OFF header declares " + std::to_string(*nv) + " vertices and " +
                       std::to_string(*nf) + " faces, more than " + std::to_string(size) +
                       " bytes can hold");
  }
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
  const DeclaredCounts counts{*nv, *nf};
  const std::size_t numbers_per_vertex =
      keyword.find('N') != std::string_view::npos ? 6 : 3;  // NOFF: a normal after the point
  if (Status ok = check_off_elements(lines, counts, numbers_per_vertex); !ok) return ok;
  return counts;
}

}  // namespace tp::detail
