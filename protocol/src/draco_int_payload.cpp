// Frame payloads from symbols, with Draco's own header (draco_int_payload.h).
#include "draco_int_payload.h"

#include <draco/compression/encode.h>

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
    // The sequential integer attribute encoder gives EncodeSymbols the level 10 - speed.
    : points_(points), prefix_(draco_zeros(points, speed)), symbols_(10 - speed) {
  if (points == 0) return;  // Draco writes no values (nor their coding) for an empty attribute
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
  symbols_.encode(symbols, body_);
}

std::span<const std::uint8_t> DracoIntPayload::body() const {
  return {reinterpret_cast<const std::uint8_t*>(body_.data()), body_.size()};
}

}  // namespace tp::protocol::detail
