// Checks of a mesh file against its own header, for what OpenMesh's permissive readers let
// through: a truncated OFF or PLY is read as if complete (missing values become zeros or stale
// corners), and an OBJ vertex line with "nan" or a typo is silently skipped, shifting every
// later vertex. These checks look at the raw bytes; everything else is mesh_repair's job.
#pragma once

#include <cstdint>
#include <span>

#include "tensepose/core/mesh_io.h"

namespace tp::detail {

// Binary STL: 80-byte header, triangle count, 50 bytes per triangle, and nothing else.
bool is_binary_stl(std::span<const std::uint8_t> bytes);

// Before reading: every OBJ "v" line has three finite numbers (kInvalidArgument naming the
// vertex and line otherwise). No-op for the other formats.
Status check_obj_vertex_lines(std::span<const std::uint8_t> bytes);

// Before reading an OFF: the keyword is an OFF variant and the declared counts fit in the
// file (OpenMesh's reader would otherwise spend minutes on garbage), else kParseError; binary
// OFF is kUnsupported (its reader cannot be made safe from outside).
Status check_off_header(std::span<const std::uint8_t> bytes);

// Before reading an OBJ: every face line has three or more valid vertex references (OpenMesh
// aborts on a face without any).
Status check_obj_face_lines(std::span<const std::uint8_t> bytes);

// Before reading an ASCII OFF: the file reads the same way in OpenMesh's token-by-token reader
// as its lines say: counts alone on the line after the keyword, three of them; every declared
// vertex starts with three numbers (six for NOFF); every face is a corner count in [1, #V] and
// exactly that many integers (no face colours). Otherwise OpenMesh would take
// coordinates for counts, or a stray value for a corner count of billions (and allocate it).
Status check_off_elements(std::span<const std::uint8_t> bytes);

// Before reading a PLY: a well-formed header (format, element and property lines, an
// "end_header" line within 64 KiB and that word nowhere before it) whose elements fit in the
// data that follows (OpenMesh crashes or loops on
// malformed headers).
Status check_ply_header(std::span<const std::uint8_t> bytes);

// After reading: the vertex and face counts the reader reported match the OFF / PLY header
// (and an ASCII OFF has a line for each), else kParseError. No-op for OBJ and STL.
Status check_reader_counts(std::span<const std::uint8_t> bytes, MeshFormat format,
                           std::int64_t vertices_read, std::int64_t polygons_read);

}  // namespace tp::detail
