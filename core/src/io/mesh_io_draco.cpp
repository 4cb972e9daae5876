// DRC through Draco 1.5.5, and GLB written through its glTF encoder (GLB and glTF text are read
// by mesh_io_glb.cpp, glTF text written by gltf_writer.cpp).
//
// DRC is written by core/common's one DRC encoder (drc_mesh.h: sequential connectivity, no
// quantization), so positions are stored losslessly as float32 and vertex i of the file is
// vertex i of the mesh, unreferenced vertices included.
// GLB is written with GltfEncoder as plain (uncompressed) float32 accessors.
#include <draco/io/gltf_encoder.h>
#include <draco/mesh/mesh.h>
#include <memory>
#include <string>
#include <vector>

#include "io/mesh_io_formats.h"
#include "tensepose/common/draco_values.h"
#include "tensepose/common/drc_mesh.h"

namespace tp::detail {

// Positions are read by common::read_positions (every index and byte range checked, never
// through the `normalized` flag Draco copies from the data unchecked; draco_values.h): float32
// and float64 positions are read, integer ones refused as unsupported.
Result<PolygonSoup> soup_from_draco(const draco::Mesh& mesh, const std::string& what) {
  std::vector<double> xyz;
  switch (common::read_positions(mesh, xyz)) {
    case common::PositionsRead::kOk:
      break;
    case common::PositionsRead::kMissing:
      return parse_error("the " + what + " data has no 3D vertex positions");
    case common::PositionsRead::kNotFloat:
      return unsupported("the " + what +
                         " vertex positions are integers; only float32 and float64 positions "
                         "are supported");
    case common::PositionsRead::kOutOfRange:
      return parse_error("the " + what + " vertex positions could not be read");
  }
  PolygonSoup soup;
  soup.positions.resize(mesh.num_points());
  for (std::size_t p = 0; p < soup.positions.size(); ++p) {
    soup.positions[p] = {xyz[3 * p], xyz[3 * p + 1], xyz[3 * p + 2]};
  }
  soup.corners.reserve(3 * static_cast<std::size_t>(mesh.num_faces()));
  soup.polygon_offsets.reserve(mesh.num_faces() + 1);
  for (draco::FaceIndex f(0); f < mesh.num_faces(); ++f) {
    const draco::Mesh::Face& face = mesh.face(f);
    soup.add_polygon({face[0].value(), face[1].value(), face[2].value()});
  }
  return soup;
}

namespace {

std::unique_ptr<draco::Mesh> draco_mesh(const Mesh& mesh, const Positions& positions) {
  return common::make_drc_mesh({positions.data(), static_cast<std::size_t>(positions.size())},
                               {mesh.faces.data(), static_cast<std::size_t>(mesh.faces.size())});
}

}  // namespace

Result<PolygonSoup> read_drc(std::span<const std::uint8_t> bytes) {
  const common::DrcDecoded decoded = common::decode_drc(bytes);
  if (!decoded.mesh) return parse_error("could not decode the Draco data: " + decoded.error);
  return soup_from_draco(*decoded.mesh, "Draco");
}

Result<Bytes> write_drc(const Mesh& mesh, const Positions& positions) {
  common::DrcEncoded encoded = common::encode_drc(*draco_mesh(mesh, positions), nullptr);
  if (encoded.error) {
    return Status(StatusCode::kInternal, "Draco could not encode the mesh: " + *encoded.error);
  }
  return std::move(encoded.bytes);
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
  const auto* data = reinterpret_cast<const std::uint8_t*>(buffer.data());
  return Bytes(data, data + buffer.size());
}

}  // namespace tp::detail
