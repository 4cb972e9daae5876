// The per-format readers and writers behind mesh_io.h. Readers only collect vertices and
// polygons in file order (validation and repair are mesh_repair's job); writers take the mesh's
// faces with the given positions and never reorder vertices.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "io/mesh_repair.h"
#include "tensepose/core/mesh_io.h"

namespace draco {
class Mesh;
}

namespace tp::detail {

using Bytes = std::vector<std::uint8_t>;

// OBJ, OFF, PLY, STL through OpenMesh's stream readers and writers.
Result<PolygonSoup> read_openmesh(std::span<const std::uint8_t> bytes, MeshFormat format,
                                  const LoadOptions& options);
Result<Bytes> write_openmesh(const Mesh& mesh, const Positions& positions, MeshFormat format);

// Draco's own .drc format.
Result<PolygonSoup> read_drc(std::span<const std::uint8_t> bytes);
// The positions and triangles of a decoded Draco mesh, point i as vertex i (positions read by
// common::read_positions; `what` names the data in messages). Also for GLB's Draco primitives.
Result<PolygonSoup> soup_from_draco(const draco::Mesh& mesh, const std::string& what);
Result<Bytes> write_drc(const Mesh& mesh, const Positions& positions);

// GLB read by our own walk of its document (mesh_io_glb.cpp); a GLB that would build more than
// `max_faces` triangles is refused before building (kLimitExceeded).
Result<PolygonSoup> read_glb(std::span<const std::uint8_t> bytes, std::int64_t max_faces);
// glTF text (a file whose buffers may be other files) through Draco's glTF decoder; glTF written
// through Draco's glTF encoder.
Result<PolygonSoup> read_gltf_file(const std::string& path);
Result<Bytes> write_glb(const Mesh& mesh, const Positions& positions);
Status write_gltf_file(const std::string& path, const Mesh& mesh, const Positions& positions);

}  // namespace tp::detail
