// One check per text-or-STL mesh format, run on the raw bytes before OpenMesh's reader sees them
// (io/README.md says why the readers stay OpenMesh's). OpenMesh's readers trust their input: a
// truncated OFF or PLY is read as if complete (missing values become zeros or stale corners),
// malformed headers make them crash, loop or allocate from garbage counts, and an OBJ vertex
// line with "nan" or a typo is silently skipped, shifting every later vertex. Each check walks
// its format once, as OpenMesh will read it, and returns what the header declares so that the
// counts the reader reports can be compared with it afterwards; everything else is mesh_repair's
// job.
#pragma once

#include <cstdint>
#include <span>

#include "tensepose/core/mesh_io.h"

namespace tp::detail {

// The vertex and face counts a header declares.
struct DeclaredCounts {
  std::int64_t vertices = 0;
  std::int64_t faces = 0;
};

// OBJ ('#' starts a comment): every "v" line has three finite numbers (kInvalidArgument naming
// the vertex and line), and every "f" line three or more valid vertex references (kParseError;
// OpenMesh aborts on a face without any). A bad vertex line is reported before a bad face line.
Status check_obj(std::span<const std::uint8_t> bytes);

// ASCII OFF, as OpenMesh 9.0's reader reads it (see off_check.cpp): kParseError unless the file
// reads the same token by token as its lines say, kUnsupported for binary, 4D and n-dimensional
// OFF. Returns the header's counts.
Result<DeclaredCounts> check_off(std::span<const std::uint8_t> bytes);

// PLY: a well-formed header (format, element and property lines, an "end_header" line within
// 64 KiB and that word nowhere before it) whose elements fit in the data that follows, record by
// record (kParseError otherwise). Returns the last "vertex" and "face" elements' counts.
Result<DeclaredCounts> check_ply(std::span<const std::uint8_t> bytes);

// Binary STL: 80-byte header, triangle count, 50 bytes per triangle, and nothing else.
bool is_binary_stl(std::span<const std::uint8_t> bytes);

// After reading: the counts the reader reported are those declared, else kParseError ("the
// `format` header declares ... : the file is truncated or corrupt").
Status check_counts_read(const char* format, const DeclaredCounts& declared,
                         std::int64_t vertices_read, std::int64_t polygons_read);

}  // namespace tp::detail
