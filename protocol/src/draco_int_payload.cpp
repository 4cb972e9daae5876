// Frame payloads from symbols, with Draco's own header (draco_int_payload.h).
#include "draco_int_payload.h"

#include <draco/compression/encode.h>
#include <draco/compression/entropy/symbol_encoding.h>

#include <algorithm>
#include <stdexcept>
#include <string>

#include "draco_geometry.h"

namespace tp::protocol::detail {
namespace {

constexpr int kComponents = 3;

// What EncodePointCloudToBuffer writes for `points` points of zeros.
std::vector<std::uint8_t> draco_zeros(std::uint32_t points, int speed) {
  draco::PointCloud cloud;
  const int id = add_ints(cloud, points, kComponents);
  set_ints(*cloud.attribute(id), std::vector<std::int32_t>(kComponents * std::size_t{points}, 0));
  draco::Encoder encoder;
  encoder.SetEncodingMethod(draco::POINT_CLOUD_SEQUENTIAL_ENCODING);
  // The values are already residuals of the skin prediction (frame_residuals.h): no Draco
  // predictor.
  encoder.SetAttributePredictionScheme(draco::GeometryAttribute::GENERIC, draco::PREDICTION_NONE);
  encoder.SetSpeedOptions(speed, speed);
  draco::EncoderBuffer buffer;
  const draco::Status status = encoder.EncodePointCloudToBuffer(cloud, &buffer);
  if (!status.ok()) {
    // Only a misconfiguration can fail here (valid geometry, fixed options): a bug.
    throw std::logic_error("Draco frame encoding failed: " + status.error_msg_string());
  }
  const auto* bytes = reinterpret_cast<const std::uint8_t*>(buffer.data());
  return {bytes, bytes + buffer.size()};
}

}  // namespace

DracoIntPayload::DracoIntPayload(std::uint32_t points, int speed)
    : points_(points), prefix_(draco_zeros(points, speed)) {
  if (points == 0) return;  // Draco writes no values (nor their coding) for an empty attribute
  // The sequential integer attribute encoder's options for EncodeSymbols.
  draco::SetSymbolEncodingCompressionLevel(&symbol_options_, 10 - speed);
  encode(std::vector<std::uint32_t>(kComponents * std::size_t{points}, 0));
  const std::span<const std::uint8_t> zeros = body();
  if (zeros.size() > prefix_.size() ||
      !std::equal(zeros.begin(), zeros.end(), prefix_.end() - std::ptrdiff_t(zeros.size()))) {
    throw std::logic_error("Draco's frame of zeros does not end with its symbols' coding");
  }
  prefix_.resize(prefix_.size() - zeros.size());
}

void DracoIntPayload::encode(std::span<const std::uint32_t> symbols) {
  body_.Clear();
  if (points_ == 0) return;
  if (!draco::EncodeSymbols(symbols.data(), static_cast<int>(symbols.size()), kComponents,
                            &symbol_options_, &body_)) {
    throw std::logic_error("Draco symbol encoding failed");  // fixed options: a bug
  }
}

std::span<const std::uint8_t> DracoIntPayload::body() const {
  return {reinterpret_cast<const std::uint8_t*>(body_.data()), body_.size()};
}

}  // namespace tp::protocol::detail
