// Mesh file entry points: format names, dispatch to the per-format readers and writers
// (mesh_io_openmesh.cpp, mesh_io_draco.cpp, mesh_io_glb.cpp, gltf_writer.cpp) and the shared
// validation (mesh_repair.cpp). Files are read into memory and read as bytes, every format alike.
#include "tensepose/core/mesh_io.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <fstream>
#include <iterator>
#include <utility>

#include "io/mesh_io_formats.h"

namespace tp {
namespace {

constexpr std::array<std::pair<MeshFormat, const char*>, 7> kFormats = {{
    {MeshFormat::kObj, "obj"},
    {MeshFormat::kOff, "off"},
    {MeshFormat::kPly, "ply"},
    {MeshFormat::kStl, "stl"},
    {MeshFormat::kDrc, "drc"},
    {MeshFormat::kGlb, "glb"},
    {MeshFormat::kGltf, "gltf"},
}};

bool is_openmesh_format(MeshFormat format) {
  return format == MeshFormat::kObj || format == MeshFormat::kOff || format == MeshFormat::kPly ||
         format == MeshFormat::kStl;
}

Status check_writable(const Mesh& mesh, const Positions& positions) {
  if (positions.rows() != mesh.num_vertices()) {
    return invalid_argument("positions have " + std::to_string(positions.rows()) +
                            " rows but the mesh has " + std::to_string(mesh.num_vertices()) +
                            " vertices");
  }
  if (!positions.allFinite()) return invalid_argument("positions contain a non-finite value");
  if (mesh.num_faces() > 0 &&
      (mesh.faces.minCoeff() < 0 || mesh.faces.maxCoeff() >= mesh.num_vertices())) {
    return invalid_argument("a face index is out of range");
  }
  return Status::ok();
}

// `error` about the file at `path`, named in front ("PATH: what is wrong").
Status in_file(const std::string& path, const Status& error) {
  return Status(error.code(), path + ": " + error.message());
}

}  // namespace

Result<MeshFormat> mesh_format_from_name(std::string_view name) {
  std::string lower(name);
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  for (const auto& [format, format_name] : kFormats) {
    if (lower == format_name) return format;
  }
  return unsupported("unknown mesh format '" + std::string(name) +
                     "' (supported: obj, off, ply, stl, drc, glb, gltf)");
}

Result<MeshFormat> mesh_format_from_path(std::string_view path) {
  const std::size_t dot = path.find_last_of('.');
  const std::size_t slash = path.find_last_of("/\\");
  if (dot == std::string_view::npos || (slash != std::string_view::npos && dot < slash)) {
    return unsupported("the file name has no extension to tell its mesh format");
  }
  return mesh_format_from_name(path.substr(dot + 1));
}

const char* mesh_format_name(MeshFormat format) {
  for (const auto& [f, name] : kFormats) {
    if (f == format) return name;
  }
  return "unknown";
}

Result<LoadedMesh> load_mesh_bytes(std::span<const std::uint8_t> bytes, MeshFormat format,
                                   const LoadOptions& options) {
  if (bytes.empty()) {
    return parse_error(std::string("the ") + mesh_format_name(format) + " data is empty");
  }
  Result<detail::PolygonSoup> soup = [&]() -> Result<detail::PolygonSoup> {
    if (is_openmesh_format(format)) return detail::read_openmesh(bytes, format, options);
    if (format == MeshFormat::kDrc) return detail::read_drc(bytes);
    if (format == MeshFormat::kGlb) return detail::read_glb(bytes, options.max_faces);
    return detail::read_gltf(bytes, options.max_faces);
  }();
  if (!soup) return soup.error();
  return detail::repair_polygon_soup(*soup, options);
}

Result<LoadedMesh> load_mesh_file(const std::string& path, const LoadOptions& options) {
  const Result<MeshFormat> format = mesh_format_from_path(path);
  if (!format) return in_file(path, format.error());
  std::ifstream in(path, std::ios::binary);
  if (!in) return not_found(path + ": cannot open the mesh file");
  const detail::Bytes bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  Result<LoadedMesh> loaded = load_mesh_bytes(bytes, *format, options);
  if (!loaded) return in_file(path, loaded.error());
  return loaded;
}

Result<std::vector<std::uint8_t>> save_mesh_bytes(const Mesh& mesh, const Positions& positions,
                                                  MeshFormat format) {
  if (Status ok = check_writable(mesh, positions); !ok) return ok;
  if (is_openmesh_format(format)) return detail::write_openmesh(mesh, positions, format);
  if (format == MeshFormat::kDrc) return detail::write_drc(mesh, positions);
  if (format == MeshFormat::kGlb) return detail::write_glb(mesh, positions);
  return detail::write_gltf(mesh, positions);
}

Status save_mesh_file(const std::string& path, const Mesh& mesh, const Positions& positions) {
  const Result<MeshFormat> format = mesh_format_from_path(path);
  if (!format) return in_file(path, format.error());
  const Result<std::vector<std::uint8_t>> bytes = save_mesh_bytes(mesh, positions, *format);
  if (!bytes) return in_file(path, bytes.error());
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes->data()),
            static_cast<std::streamsize>(bytes->size()));
  if (!out) return not_found(path + ": cannot write the mesh file");
  return Status::ok();
}

}  // namespace tp
