// Draco meshes in vertex order (sequential connectivity).
#include "tensepose/protocol/mesh_codec.h"

#include <draco/mesh/mesh.h>
#include <draco/metadata/geometry_metadata.h>

#include <memory>
#include <stdexcept>
#include <string>

#include "draco_geometry.h"
#include "tensepose/common/draco_values.h"
#include "tensepose/common/drc_mesh.h"
#include "tensepose/protocol/frame_order.h"

namespace tp::protocol {

std::vector<std::uint8_t> encode_draco_mesh(std::span<const double> xyz,
                                            std::span<const std::int32_t> faces,
                                            const QuantizationGrid* grid,
                                            std::span<const std::uint32_t> frame_order) {
  std::vector<double> clamped;
  if (grid != nullptr) {
    clamped.assign(xyz.begin(), xyz.end());
    for (std::size_t i = 0; i < clamped.size(); ++i) {
      clamped[i] = grid->clamp(static_cast<int>(i % 3), clamped[i]);
    }
    xyz = clamped;
  }
  const std::unique_ptr<draco::Mesh> mesh = common::make_drc_mesh(xyz, faces);
  if (!frame_order.empty()) {
    const int order_id = detail::add_ints(*mesh, mesh->num_points(), 1);
    detail::set_ints(*mesh->attribute(order_id), frame_order);
    auto metadata = std::make_unique<draco::AttributeMetadata>();
    metadata->AddEntryString("name", kFrameOrderAttributeName);
    mesh->AddAttributeMetadata(order_id, std::move(metadata));
  }
  common::DrcQuantization quantization;
  if (grid != nullptr) {
    quantization.bits = grid->bits;
    quantization.origin = {static_cast<float>(grid->origin[0]), static_cast<float>(grid->origin[1]),
                           static_cast<float>(grid->origin[2])};
    quantization.range = static_cast<float>(grid->range);
  }
  common::DrcEncoded encoded = common::encode_drc(*mesh, grid != nullptr ? &quantization : nullptr);
  if (encoded.error) throw std::logic_error("Draco mesh encoding failed: " + *encoded.error);
  return std::move(encoded.bytes);
}

Result<DecodedMesh> decode_draco_mesh(std::span<const std::uint8_t> bytes) {
  const common::DrcDecoded decoded = common::decode_drc(bytes);
  if (!decoded.mesh) return Error{ErrorCode::kParseError, "bad Draco mesh: " + decoded.error, ""};
  const draco::Mesh& mesh = *decoded.mesh;
  std::vector<double> xyz;
  if (common::read_positions(mesh, xyz) != common::PositionsRead::kOk) {
    return Error{ErrorCode::kParseError, "Draco mesh has no 3D positions", ""};
  }
  DecodedMesh out;
  out.positions.assign(xyz.begin(), xyz.end());
  const int order_id = mesh.GetAttributeIdByMetadataEntry("name", kFrameOrderAttributeName);
  if (order_id >= 0) {
    auto order = common::read_int32_values(mesh, *mesh.attribute(order_id), 1);
    const auto vertices = static_cast<std::uint32_t>(out.positions.size() / 3);
    if (!order ||
        !is_vertex_permutation(
            {reinterpret_cast<const std::uint32_t*>(order->data()), order->size()}, vertices)) {
      return Error{ErrorCode::kParseError, "Draco mesh frame order is not a vertex permutation",
                   ""};
    }
    out.frame_order.assign(order->begin(), order->end());
  }
  out.faces.reserve(mesh.num_faces() * 3);
  for (draco::FaceIndex f(0); f < mesh.num_faces(); ++f) {
    for (int c = 0; c < 3; ++c) {
      out.faces.push_back(static_cast<std::int32_t>(mesh.face(f)[c].value()));
    }
  }
  return out;
}

}  // namespace tp::protocol
