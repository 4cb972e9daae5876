// Draco meshes in vertex order (sequential connectivity).
#include "tensepose/protocol/mesh_codec.h"

#include <draco/compression/decode.h>
#include <draco/compression/encode.h>
#include <draco/core/decoder_buffer.h>
#include <draco/core/encoder_buffer.h>
#include <draco/mesh/mesh.h>
#include <draco/metadata/geometry_metadata.h>

#include <array>
#include <stdexcept>
#include <string>

#include "draco_geometry.h"
#include "tensepose/protocol/frame_order.h"

namespace tp::protocol {

std::vector<std::uint8_t> encode_draco_mesh(std::span<const double> xyz,
                                            std::span<const std::int32_t> faces,
                                            const QuantizationGrid* grid,
                                            std::span<const std::uint32_t> frame_order) {
  draco::Mesh mesh;
  const auto count = static_cast<std::uint32_t>(xyz.size() / 3);
  int id = detail::add_positions(mesh, count);
  detail::set_positions(*mesh.attribute(id), xyz, grid);
  if (!frame_order.empty()) {
    const int order_id = detail::add_ints(mesh, count, 1);
    detail::set_ints(*mesh.attribute(order_id), frame_order);
    auto metadata = std::make_unique<draco::AttributeMetadata>();
    metadata->AddEntryString("name", kFrameOrderAttributeName);
    mesh.AddAttributeMetadata(order_id, std::move(metadata));
  }
  const std::size_t num_faces = faces.size() / 3;
  mesh.SetNumFaces(num_faces);
  for (std::size_t f = 0; f < num_faces; ++f) {
    draco::Mesh::Face face;
    for (std::size_t c = 0; c < 3; ++c) {
      face[c] = draco::PointIndex(static_cast<std::uint32_t>(faces[3 * f + c]));
    }
    mesh.SetFace(draco::FaceIndex(static_cast<std::uint32_t>(f)), face);
  }
  draco::Encoder encoder;
  encoder.SetEncodingMethod(draco::MESH_SEQUENTIAL_ENCODING);
  if (grid != nullptr) {
    const std::array<float, 3> origin = {static_cast<float>(grid->origin[0]),
                                         static_cast<float>(grid->origin[1]),
                                         static_cast<float>(grid->origin[2])};
    encoder.SetAttributeExplicitQuantization(draco::GeometryAttribute::POSITION, grid->bits, 3,
                                             origin.data(), static_cast<float>(grid->range));
  }
  draco::EncoderBuffer buffer;
  draco::Status status = encoder.EncodeMeshToBuffer(mesh, &buffer);
  if (!status.ok()) {
    throw std::logic_error("Draco mesh encoding failed: " + status.error_msg_string());
  }
  return {reinterpret_cast<const std::uint8_t*>(buffer.data()),
          reinterpret_cast<const std::uint8_t*>(buffer.data()) + buffer.size()};
}

Parsed<DecodedMesh> decode_draco_mesh(std::span<const std::uint8_t> bytes) {
  draco::DecoderBuffer buffer;
  buffer.Init(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  draco::Decoder decoder;
  auto mesh = decoder.DecodeMeshFromBuffer(&buffer);
  if (!mesh.ok()) {
    return Error{ErrorCode::kParseError, "bad Draco mesh: " + mesh.status().error_msg_string(), ""};
  }
  auto positions = detail::read_positions(*mesh.value());
  if (!positions) return Error{ErrorCode::kParseError, "Draco mesh has no 3D positions", ""};
  DecodedMesh out;
  out.positions = std::move(*positions);
  const int order_id =
      mesh.value()->GetAttributeIdByMetadataEntry("name", kFrameOrderAttributeName);
  if (order_id >= 0) {
    auto order = detail::read_ints(*mesh.value(), *mesh.value()->attribute(order_id), 1);
    const auto vertices = static_cast<std::uint32_t>(out.positions.size() / 3);
    if (!order ||
        !is_vertex_permutation(
            {reinterpret_cast<const std::uint32_t*>(order->data()), order->size()}, vertices)) {
      return Error{ErrorCode::kParseError, "Draco mesh frame order is not a vertex permutation",
                   ""};
    }
    out.frame_order.assign(order->begin(), order->end());
  }
  out.faces.reserve(mesh.value()->num_faces() * 3);
  for (draco::FaceIndex f(0); f < mesh.value()->num_faces(); ++f) {
    for (int c = 0; c < 3; ++c) {
      out.faces.push_back(static_cast<std::int32_t>(mesh.value()->face(f)[c].value()));
    }
  }
  return out;
}

}  // namespace tp::protocol
