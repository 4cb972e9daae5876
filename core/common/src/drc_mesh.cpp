// The DRC mesh codec; see drc_mesh.h.
#include "tensepose/common/drc_mesh.h"

#include <draco/compression/decode.h>
#include <draco/compression/encode.h>

namespace tp::common {

std::unique_ptr<draco::Mesh> make_drc_mesh(std::span<const double> xyz,
                                           std::span<const std::int32_t> faces) {
  auto mesh = std::make_unique<draco::Mesh>();
  const auto num_vertices = static_cast<std::uint32_t>(xyz.size() / 3);
  mesh->set_num_points(num_vertices);
  draco::GeometryAttribute geometry;
  geometry.Init(draco::GeometryAttribute::POSITION, nullptr, 3, draco::DT_FLOAT32, false,
                sizeof(float) * 3, 0);
  draco::PointAttribute* position =
      mesh->attribute(mesh->AddAttribute(geometry, /*identity_mapping=*/true, num_vertices));
  for (std::uint32_t v = 0; v < num_vertices; ++v) {
    const float p[3] = {static_cast<float>(xyz[3 * v]), static_cast<float>(xyz[3 * v + 1]),
                        static_cast<float>(xyz[3 * v + 2])};
    position->SetAttributeValue(draco::AttributeValueIndex(v), p);
  }
  const std::size_t num_faces = faces.size() / 3;
  mesh->SetNumFaces(num_faces);
  for (std::size_t f = 0; f < num_faces; ++f) {
    mesh->SetFace(draco::FaceIndex(static_cast<std::uint32_t>(f)),
                  {draco::PointIndex(static_cast<std::uint32_t>(faces[3 * f])),
                   draco::PointIndex(static_cast<std::uint32_t>(faces[3 * f + 1])),
                   draco::PointIndex(static_cast<std::uint32_t>(faces[3 * f + 2]))});
  }
  return mesh;
}

DrcEncoded encode_drc(const draco::Mesh& mesh, const DrcQuantization* quantization) {
  draco::Encoder encoder;
  encoder.SetEncodingMethod(draco::MESH_SEQUENTIAL_ENCODING);
  if (quantization != nullptr) {
    encoder.SetAttributeExplicitQuantization(draco::GeometryAttribute::POSITION, quantization->bits,
                                             3, quantization->origin.data(), quantization->range);
  }
  draco::EncoderBuffer buffer;
  const draco::Status status = encoder.EncodeMeshToBuffer(mesh, &buffer);
  if (!status.ok()) return {{}, status.error_msg_string()};
  const auto* data = reinterpret_cast<const std::uint8_t*>(buffer.data());
  return {std::vector<std::uint8_t>(data, data + buffer.size()), std::nullopt};
}

DrcDecoded decode_drc(std::span<const std::uint8_t> bytes) {
  draco::DecoderBuffer buffer;
  buffer.Init(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  draco::Decoder decoder;
  auto decoded = decoder.DecodeMeshFromBuffer(&buffer);
  if (!decoded.ok()) return {nullptr, decoded.status().error_msg_string()};
  return {std::move(decoded).value(), {}};
}

}  // namespace tp::common
