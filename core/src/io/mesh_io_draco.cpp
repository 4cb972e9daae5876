// DRC and glTF/GLB through Draco 1.5.5.
//
// DRC is written with MESH_SEQUENTIAL_ENCODING (edgebreaker would reorder the vertices with no
// mapping back) and without quantization, so positions are stored losslessly as float32 and
// vertex i of the file is vertex i of the mesh, unreferenced vertices included.
// glTF is read with draco::ReadMeshFromFile, which runs GltfDecoder::DecodeFromFile into one
// draco::Mesh: every triangle primitive of every mesh node merged, node transforms applied.
// (gltf_decoder.h itself cannot be included: Debian's libdraco-dev ships it without the
// tiny_gltf.h it needs, so GLB bytes go through a private temporary file, after
// check_glb_container has refused external references and any out-of-bounds data.) Draco 1.5.5
// builds that mesh as a triangle soup and then merges corners with identical attribute values, so a
// glTF file's vertex order is the order of first reference by the index buffers, with unreferenced
// vertices dropped and identical vertices merged; files this module writes are read back in
// their own order when every vertex is referenced and distinct (see mesh_io.h). GLB is written
// with GltfEncoder as plain (uncompressed) float32 accessors.
#include <draco/compression/decode.h>
#include <draco/compression/encode.h>
#include <draco/io/gltf_encoder.h>
#include <draco/io/mesh_io.h>
#include <draco/mesh/mesh.h>
#include <stdlib.h>
#include <unistd.h>

#include <array>
#include <cstring>
#include <filesystem>
#include <memory>

#include "io/glb_container.h"
#include "io/glb_vertex_order.h"
#include "io/mesh_io_formats.h"

namespace tp::detail {
namespace {

// Point p's coordinates, read straight from the attribute's buffer as three T values, after
// checking the point-to-value mapping, the value index and the byte range.
template <typename T>
bool read_position(const draco::PointAttribute& position, draco::PointIndex p,
                   std::array<double, 3>& out) {
  if (!position.is_mapping_identity() && p.value() >= position.indices_map_size()) return false;
  const draco::AttributeValueIndex value = position.mapped_index(p);
  const draco::DataBuffer* buffer = position.buffer();
  if (buffer == nullptr || value.value() >= position.size() || position.byte_offset() < 0 ||
      position.byte_stride() < static_cast<std::int64_t>(3 * sizeof(T))) {
    return false;
  }
  const auto at = static_cast<std::uint64_t>(position.byte_offset()) +
                  static_cast<std::uint64_t>(position.byte_stride()) * value.value();
  if (at + 3 * sizeof(T) > buffer->data_size()) return false;
  T xyz[3];
  std::memcpy(xyz, buffer->data() + at, sizeof(xyz));
  out = {static_cast<double>(xyz[0]), static_cast<double>(xyz[1]), static_cast<double>(xyz[2])};
  return true;
}

// Positions are read by read_position, not GeometryAttribute::ConvertValue: that loads the
// attribute's `normalized` bool, which Draco's DRC decoder copies from a file byte unchecked
// (UBSan: "load of value 252, which is not a valid value for type 'const bool'",
// tests/fuzz/regressions/mesh_drc). Float positions do not depend on that flag. Integer ones
// would (normalized or not changes their value) and the flag cannot be read without that load,
// so they are refused as unsupported. Draco's quantized positions are not integer positions: its
// decoder dequantizes them to float32.
Result<PolygonSoup> soup_from_draco(const draco::Mesh& mesh, const char* what) {
  const draco::PointAttribute* position =
      mesh.GetNamedAttribute(draco::GeometryAttribute::POSITION);
  if (position == nullptr || position->num_components() != 3) {
    return parse_error(std::string("the ") + what + " data has no 3D vertex positions");
  }
  const draco::DataType type = position->data_type();
  if (type != draco::DT_FLOAT32 && type != draco::DT_FLOAT64) {
    return unsupported(std::string("the ") + what +
                       " vertex positions are integers; only float32 and float64 positions are "
                       "supported");
  }
  PolygonSoup soup;
  soup.positions.resize(mesh.num_points());
  for (draco::PointIndex p(0); p < mesh.num_points(); ++p) {
    std::array<double, 3>& out = soup.positions[p.value()];
    if (type == draco::DT_FLOAT32 ? !read_position<float>(*position, p, out)
                                  : !read_position<double>(*position, p, out)) {
      return parse_error(std::string("the ") + what + " vertex positions could not be read");
    }
  }
  soup.corners.reserve(3 * static_cast<std::size_t>(mesh.num_faces()));
  soup.polygon_offsets.reserve(mesh.num_faces() + 1);
  for (draco::FaceIndex f(0); f < mesh.num_faces(); ++f) {
    const draco::Mesh::Face& face = mesh.face(f);
    soup.add_polygon({face[0].value(), face[1].value(), face[2].value()});
  }
  return soup;
}

std::unique_ptr<draco::Mesh> draco_mesh(const Mesh& mesh, const Positions& positions) {
  auto out = std::make_unique<draco::Mesh>();
  const auto num_vertices = static_cast<std::uint32_t>(positions.rows());
  out->set_num_points(num_vertices);
  draco::GeometryAttribute geometry;
  geometry.Init(draco::GeometryAttribute::POSITION, nullptr, 3, draco::DT_FLOAT32, false,
                sizeof(float) * 3, 0);
  draco::PointAttribute* position =
      out->attribute(out->AddAttribute(geometry, /*identity_mapping=*/true, num_vertices));
  for (std::uint32_t v = 0; v < num_vertices; ++v) {
    const float p[3] = {static_cast<float>(positions(v, 0)), static_cast<float>(positions(v, 1)),
                        static_cast<float>(positions(v, 2))};
    position->SetAttributeValue(draco::AttributeValueIndex(v), p);
  }
  out->SetNumFaces(static_cast<std::size_t>(mesh.num_faces()));
  for (Eigen::Index f = 0; f < mesh.num_faces(); ++f) {
    out->SetFace(draco::FaceIndex(static_cast<std::uint32_t>(f)),
                 {draco::PointIndex(static_cast<std::uint32_t>(mesh.faces(f, 0))),
                  draco::PointIndex(static_cast<std::uint32_t>(mesh.faces(f, 1))),
                  draco::PointIndex(static_cast<std::uint32_t>(mesh.faces(f, 2)))});
  }
  return out;
}

Bytes to_bytes(const draco::EncoderBuffer& buffer) {
  const auto* data = reinterpret_cast<const std::uint8_t*>(buffer.data());
  return Bytes(data, data + buffer.size());
}

}  // namespace

Result<PolygonSoup> read_drc(std::span<const std::uint8_t> bytes) {
  draco::DecoderBuffer buffer;
  buffer.Init(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  draco::Decoder decoder;
  auto decoded = decoder.DecodeMeshFromBuffer(&buffer);
  if (!decoded.ok()) {
    return parse_error("could not decode the Draco data: " + decoded.status().error_msg_string());
  }
  return soup_from_draco(*decoded.value(), "Draco");
}

Result<Bytes> write_drc(const Mesh& mesh, const Positions& positions) {
  const std::unique_ptr<draco::Mesh> out = draco_mesh(mesh, positions);
  draco::Encoder encoder;
  encoder.SetEncodingMethod(draco::MESH_SEQUENTIAL_ENCODING);
  draco::EncoderBuffer buffer;
  const draco::Status status = encoder.EncodeMeshToBuffer(*out, &buffer);
  if (!status.ok()) {
    return Status(StatusCode::kInternal,
                  "Draco could not encode the mesh: " + status.error_msg_string());
  }
  return to_bytes(buffer);
}

Result<PolygonSoup> read_gltf_file(const std::string& path) {
  auto decoded = draco::ReadMeshFromFile(path);
  if (!decoded.ok()) {
    return parse_error("could not decode the glTF data: " + decoded.status().error_msg_string());
  }
  return soup_from_draco(*decoded.value(), "glTF");
}

Result<PolygonSoup> read_glb(std::span<const std::uint8_t> bytes, std::int64_t max_faces) {
  if (Status checked = check_glb_container(bytes, max_faces); !checked) return checked;
  std::string path = (std::filesystem::temp_directory_path() / "tensepose-upload-XXXXXX.glb");
  const int fd = mkstemps(path.data(), 4);
  if (fd < 0) return Status(StatusCode::kInternal, "cannot create a temporary file for the GLB");
  std::size_t written = 0;
  while (written < bytes.size()) {
    const ssize_t n = write(fd, bytes.data() + written, bytes.size() - written);
    if (n <= 0) break;
    written += static_cast<std::size_t>(n);
  }
  close(fd);
  Result<PolygonSoup> soup = written == bytes.size()
                                 ? read_gltf_file(path)
                                 : Status(StatusCode::kInternal, "cannot write the temporary GLB");
  std::filesystem::remove(path);
  if (soup) restore_glb_vertex_order(bytes, *soup);
  return soup;
}

Result<Bytes> write_glb(const Mesh& mesh, const Positions& positions) {
  const std::unique_ptr<draco::Mesh> out = draco_mesh(mesh, positions);
  draco::GltfEncoder encoder;
  draco::EncoderBuffer buffer;
  const draco::Status status = encoder.EncodeToBuffer(*out, &buffer);
  if (!status.ok()) {
    return Status(StatusCode::kInternal,
                  "Draco could not encode the GLB: " + status.error_msg_string());
  }
  return to_bytes(buffer);
}

Status write_gltf_file(const std::string& path, const Mesh& mesh, const Positions& positions) {
  const std::unique_ptr<draco::Mesh> out = draco_mesh(mesh, positions);
  draco::GltfEncoder encoder;
  const draco::Status status = encoder.EncodeFile(*out, path);
  if (!status.ok()) {
    return not_found("could not write the glTF file '" + path + "': " + status.error_msg_string());
  }
  return Status::ok();
}

}  // namespace tp::detail
