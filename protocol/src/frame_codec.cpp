// Frame header and Draco point-cloud frames (README section 6).
#include "tensepose/protocol/frame_codec.h"

#include <draco/compression/decode.h>
#include <draco/compression/encode.h>
#include <draco/core/decoder_buffer.h>
#include <draco/core/encoder_buffer.h>

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <string>

#include "draco_geometry.h"

namespace tp::protocol {
namespace {

void put16(std::uint8_t* p, std::uint16_t v) {
  p[0] = static_cast<std::uint8_t>(v);
  p[1] = static_cast<std::uint8_t>(v >> 8);
}
void put32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
std::uint16_t get16(const std::uint8_t* p) {
  return static_cast<std::uint16_t>(p[0] | (p[1] << 8));
}
std::uint32_t get32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}

Error frame_error(std::string message) {
  return Error{ErrorCode::kParseError, std::move(message), ""};
}

}  // namespace

void write_frame_header(const FrameHeader& h, std::span<std::uint8_t, kFrameHeaderBytes> out) {
  std::copy(kFrameMagic.begin(), kFrameMagic.end(), out.begin());
  put16(&out[4], h.version);
  put16(&out[6], h.codec);
  put32(&out[8], h.frame);
  put32(&out[12], h.edit_seq);
  put32(&out[16], h.vertex_count);
  put32(&out[20], h.payload_bytes);
}

Parsed<FrameHeader> read_frame_header(std::span<const std::uint8_t> frame) {
  if (frame.size() < kFrameHeaderBytes) return frame_error("frame shorter than its header");
  if (!std::equal(kFrameMagic.begin(), kFrameMagic.end(), frame.begin())) {
    return frame_error("bad frame magic");
  }
  FrameHeader h;
  h.version = get16(&frame[4]);
  h.codec = get16(&frame[6]);
  h.frame = get32(&frame[8]);
  h.edit_seq = get32(&frame[12]);
  h.vertex_count = get32(&frame[16]);
  h.payload_bytes = get32(&frame[20]);
  if (h.version != kProtocolVersion) {
    return frame_error("frame protocol version " + std::to_string(h.version));
  }
  if (h.codec != kCodecDracoPointCloud) return frame_error("unknown frame codec");
  if (frame.size() != kFrameHeaderBytes + h.payload_bytes) {
    return frame_error("frame length does not match its payload length");
  }
  return h;
}

struct FrameEncoder::Impl {
  QuantizationGrid grid;
  std::uint32_t vertex_count = 0;
  draco::PointCloud cloud;
  draco::PointAttribute* positions = nullptr;
  draco::Encoder encoder;
  draco::EncoderBuffer buffer;
};

FrameEncoder::FrameEncoder(const QuantizationGrid& grid, std::uint32_t vertex_count, int speed)
    : impl_(std::make_unique<Impl>()) {
  impl_->grid = grid;
  impl_->vertex_count = vertex_count;
  int id = detail::add_positions(impl_->cloud, vertex_count);
  impl_->positions = impl_->cloud.attribute(id);
  const std::array<float, 3> origin = {static_cast<float>(grid.origin[0]),
                                       static_cast<float>(grid.origin[1]),
                                       static_cast<float>(grid.origin[2])};
  impl_->encoder.SetAttributeExplicitQuantization(draco::GeometryAttribute::POSITION, grid.bits, 3,
                                                  origin.data(), static_cast<float>(grid.range));
  impl_->encoder.SetEncodingMethod(draco::POINT_CLOUD_SEQUENTIAL_ENCODING);
  impl_->encoder.SetSpeedOptions(speed, speed);
}

FrameEncoder::~FrameEncoder() = default;
FrameEncoder::FrameEncoder(FrameEncoder&&) noexcept = default;
FrameEncoder& FrameEncoder::operator=(FrameEncoder&&) noexcept = default;

const QuantizationGrid& FrameEncoder::grid() const { return impl_->grid; }
std::uint32_t FrameEncoder::vertex_count() const { return impl_->vertex_count; }

std::vector<std::uint8_t> FrameEncoder::encode(std::uint32_t frame, std::uint32_t edit_seq,
                                               std::span<const double> xyz) {
  detail::set_positions(*impl_->positions, xyz.first(3 * std::size_t{impl_->vertex_count}),
                        &impl_->grid);
  impl_->buffer.Clear();
  draco::Status status = impl_->encoder.EncodePointCloudToBuffer(impl_->cloud, &impl_->buffer);
  if (!status.ok()) {
    // Only a misconfiguration can fail here (valid geometry, fixed options): a bug.
    throw std::logic_error("Draco frame encoding failed: " + status.error_msg_string());
  }
  FrameHeader header;
  header.frame = frame;
  header.edit_seq = edit_seq;
  header.vertex_count = impl_->vertex_count;
  header.payload_bytes = static_cast<std::uint32_t>(impl_->buffer.size());
  std::vector<std::uint8_t> out(kFrameHeaderBytes + impl_->buffer.size());
  write_frame_header(header,
                     std::span<std::uint8_t, kFrameHeaderBytes>(out.data(), kFrameHeaderBytes));
  std::memcpy(out.data() + kFrameHeaderBytes, impl_->buffer.data(), impl_->buffer.size());
  return out;
}

Parsed<DecodedFrame> decode_frame(std::span<const std::uint8_t> frame) {
  auto header = read_frame_header(frame);
  if (!header) return header.error();
  draco::DecoderBuffer buffer;
  buffer.Init(reinterpret_cast<const char*>(frame.data() + kFrameHeaderBytes),
              header->payload_bytes);
  draco::Decoder decoder;
  auto cloud = decoder.DecodePointCloudFromBuffer(&buffer);
  if (!cloud.ok()) return frame_error("bad Draco payload: " + cloud.status().error_msg_string());
  if (cloud.value()->num_points() != header->vertex_count) {
    return frame_error("Draco point count differs from the header's vertex count");
  }
  auto positions = detail::read_positions(*cloud.value());
  if (!positions) return frame_error("Draco payload has no 3D positions");
  return DecodedFrame{header.value(), std::move(*positions)};
}

}  // namespace tp::protocol
