// Mesh files in and out: OBJ, OFF, PLY, STL (through OpenMesh), DRC (Draco) and glTF/GLB
// (Draco's glTF decoder; every triangle primitive of every mesh node merged, node transforms
// applied).
//
// Loading validates and either repairs (with a count in the LoadReport) or refuses with a
// clear Status: empty mesh, non-finite coordinates, out-of-range indices, degenerate faces,
// non-manifold configurations. The input vertex order is kept: vertex i of the result is the
// i-th vertex of the file (repairs that must add vertices append them after the input's).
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
// From the file name's extension.
Result<MeshFormat> mesh_format_from_path(std::string_view path);
const char* mesh_format_name(MeshFormat format);

struct LoadReport {
  std::int64_t input_vertices = 0;
  std::int64_t input_faces = 0;              // after triangulation of polygons
  std::int64_t triangulated_polygons = 0;    // polygons with more than 3 corners split in a fan
  std::int64_t degenerate_faces_removed = 0; // repeated corner or zero area
  std::int64_t duplicate_faces_removed = 0;
  std::int64_t nonmanifold_vertices_split = 0;  // vertices duplicated to make the mesh manifold
  std::int64_t unreferenced_vertices = 0;    // kept (order!) but ignored by the algorithms
  std::int32_t components = 0;
  std::int64_t boundary_edges = 0;
  std::vector<std::string> notes;            // one human sentence per repair
};

struct LoadedMesh {
  Mesh mesh;
  LoadReport report;
};

struct LoadOptions {
  std::int64_t max_faces = 5'000'000;  // refuse larger inputs (kLimitExceeded)
};

Result<LoadedMesh> load_mesh_file(const std::string& path, const LoadOptions& options = {});
Result<LoadedMesh> load_mesh_bytes(std::span<const std::uint8_t> bytes, MeshFormat format,
                                   const LoadOptions& options = {});

// Writes `mesh` with its positions replaced by `positions` (#V by 3, same order).
Status save_mesh_file(const std::string& path, const Mesh& mesh, const Positions& positions);
Result<std::vector<std::uint8_t>> save_mesh_bytes(const Mesh& mesh, const Positions& positions,
                                                  MeshFormat format);

}  // namespace tp
