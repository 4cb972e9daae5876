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

// GLB and glTF text (self-contained: buffers as data: URIs) read by our own walk of the document
// (mesh_io_glb.cpp); a file that would build more than `max_faces` triangles is refused before
// building (kLimitExceeded).
Result<PolygonSoup> read_glb(std::span<const std::uint8_t> bytes, std::int64_t max_faces);
Result<PolygonSoup> read_gltf(std::span<const std::uint8_t> bytes, std::int64_t max_faces);
// GLB through Draco's glTF encoder; glTF text by our own writer (gltf_writer.cpp).
Result<Bytes> write_glb(const Mesh& mesh, const Positions& positions);
Result<Bytes> write_gltf(const Mesh& mesh, const Positions& positions);

}  // namespace tp::detail
