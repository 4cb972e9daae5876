// Mesh files in and out: OBJ, OFF, PLY, STL (through OpenMesh), DRC (Draco), GLB and glTF text
// (our own walk of the document, Draco-compressed primitives through draco::Decoder); for GLB
// and glTF every triangle primitive of every mesh node merged, node transforms applied. glTF
// text must be self-contained (buffers as base64 data: URIs), from memory and from a file alike;
// it is written so (one file, nothing beside it).
//
// Loading validates and either repairs (with a count in the LoadReport) or refuses with a
// clear Status. The input vertex order is kept: vertex i of the result is the i-th vertex of the
// file (repairs that must add vertices append them after the input's). The decisions:
// - refused: no vertices found (kParseError), no faces, a non-finite coordinate (names the
//   vertex), an out-of-range index (names the face) (kInvalidArgument); more than max_faces
//   triangles (kLimitExceeded; for GLB and glTF counted from the document before anything is
//   built, with every scene node that places a mesh, and more than 3 vertices per allowed
//   triangle); unparsable, truncated or header-inconsistent data, GLB and glTF data out of its
//   bounds, bad base64, dangling references or malformed accessors (kParseError); unknown
//   formats, GLB and glTF files that refer to external files, use sparse accessors,
//   non-triangle primitives, integer positions or require an extension other than
//   KHR_draco_mesh_compression and appearance ones, integer-typed Draco positions, binary, 4D
//   and n-dimensional OFF (kUnsupported);
// - repaired: polygons fan-triangulated; faces with a repeated corner or zero area removed;
//   duplicate faces (same three vertices in any order) removed; non-manifold edges (more than
//   two faces) cut open and non-manifold vertices (several fans of faces) split, one copy per
//   extra fan appended after the input vertices (nonmanifold_vertices_split counts the copies);
//   a mesh still non-manifold after that is refused (kInvalidArgument);
// - kept: unreferenced vertices (counted); components and boundary edges are counted after
//   the repairs.
// Vertex order per format: OBJ, OFF, PLY and DRC keep the file's order exactly, unreferenced
// vertices included. STL has no vertex list: vertices are numbered by first appearance, equal
// positions merged. GLB: vertices are welded by position (after the node transforms, across
// primitives and nodes) and numbered by first appearance in scene, node, primitive and accessor
// order, unreferenced ones kept (io/mesh_io_glb.cpp says why); glTF text the same. So a mesh
// round trips in order through OBJ, OFF, PLY and DRC always, through GLB and glTF when no two
// vertices share a position, through STL when its vertices are distinct, all referenced and
// numbered by first reference.
// Precision: OpenMesh parses coordinates into float32; PLY, STL, DRC (sequential encoding, no
// quantization: lossless float32), GLB and glTF store float32; OBJ and OFF are written with 9
// significant digits, which round trips float32 exactly.
// From memory: OpenMesh formats are read from an in-memory stream, GLB, glTF and DRC from the
// bytes; files are read into memory first.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "tensepose/core/mesh.h"
#include "tensepose/core/status.h"

namespace tp {

enum class MeshFormat { kObj, kOff, kPly, kStl, kDrc, kGlb, kGltf };

// "obj", "off", "ply", "stl", "drc", "glb", "gltf" (case-insensitive).
Result<MeshFormat> mesh_format_from_name(std::string_view name);
// From the file name's extension. The error does not repeat the path: the caller names it.
Result<MeshFormat> mesh_format_from_path(std::string_view path);
const char* mesh_format_name(MeshFormat format);

struct LoadReport {
  std::int64_t input_vertices = 0;
  std::int64_t input_faces = 0;               // after triangulation of polygons
  std::int64_t triangulated_polygons = 0;     // polygons with more than 3 corners split in a fan
  std::int64_t degenerate_faces_removed = 0;  // repeated corner or zero area
  std::int64_t duplicate_faces_removed = 0;
  std::int64_t nonmanifold_vertices_split = 0;  // vertices duplicated to make the mesh manifold
  std::int64_t unreferenced_vertices = 0;       // kept (order!) but ignored by the algorithms
  std::int32_t components = 0;
  std::int64_t boundary_edges = 0;
  std::vector<std::string> notes;  // one human sentence per repair
};

struct LoadedMesh {
  Mesh mesh;
  LoadReport report;
};

struct LoadOptions {
  std::int64_t max_faces = 5'000'000;  // refuse larger inputs (kLimitExceeded)
};

// Every error of the two file functions names the file once, in front: "PATH: what is wrong".
Result<LoadedMesh> load_mesh_file(const std::string& path, const LoadOptions& options = {});
Result<LoadedMesh> load_mesh_bytes(std::span<const std::uint8_t> bytes, MeshFormat format,
                                   const LoadOptions& options = {});

// Writes `mesh` with its positions replaced by `positions` (#V by 3, same order).
Status save_mesh_file(const std::string& path, const Mesh& mesh, const Positions& positions);
Result<std::vector<std::uint8_t>> save_mesh_bytes(const Mesh& mesh, const Positions& positions,
                                                  MeshFormat format);

}  // namespace tp
