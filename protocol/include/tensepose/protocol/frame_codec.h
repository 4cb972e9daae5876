// Binary frames (README section 6): a 24-byte little-endian header followed by a Draco point
// cloud of the deformed positions in the session's vertex order.
//
// Header: "TPFR" | u16 version | u16 codec | u32 frame | u32 edit seq | u32 vertices | u32 payload.
// The payload uses POINT_CLOUD_SEQUENTIAL_ENCODING (the kd-tree encoder reorders points) and the
// session's fixed QuantizationGrid, so point i is vertex i and nothing shimmers between frames.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "tensepose/protocol/error.h"
#include "tensepose/protocol/quantization.h"
#include "tensepose/protocol/version.h"

namespace tp::protocol {

inline constexpr std::size_t kFrameHeaderBytes = 24;
inline constexpr std::array<std::uint8_t, 4> kFrameMagic = {'T', 'P', 'F', 'R'};
inline constexpr std::uint16_t kCodecDracoPointCloud = 1;

struct FrameHeader {
  std::uint16_t version = kProtocolVersion;
  std::uint16_t codec = kCodecDracoPointCloud;
  std::uint32_t frame = 0;
  std::uint32_t edit_seq = 0;
  std::uint32_t vertex_count = 0;
  std::uint32_t payload_bytes = 0;
};

void write_frame_header(const FrameHeader& header, std::span<std::uint8_t, kFrameHeaderBytes> out);
// Checks the magic, version, codec and that `frame` is exactly header + payload long.
Parsed<FrameHeader> read_frame_header(std::span<const std::uint8_t> frame);

// Encodes frames of one session: fixed vertex count and grid, buffers reused between frames.
// Not thread-safe; one per worker or per session.
class FrameEncoder {
 public:
  // speed: Draco encoding speed 0 (smallest) .. 10 (fastest).
  FrameEncoder(const QuantizationGrid& grid, std::uint32_t vertex_count, int speed = 5);
  ~FrameEncoder();
  FrameEncoder(FrameEncoder&&) noexcept;
  FrameEncoder& operator=(FrameEncoder&&) noexcept;

  // xyz: 3 * vertex_count coordinates (x0 y0 z0 x1 ...). Coordinates outside the grid are clamped.
  std::vector<std::uint8_t> encode(std::uint32_t frame, std::uint32_t edit_seq,
                                   std::span<const double> xyz);

  const QuantizationGrid& grid() const;
  std::uint32_t vertex_count() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct DecodedFrame {
  FrameHeader header;
  std::vector<float> positions;  // 3 * vertex_count, in vertex order
};

// Full check: header, Draco point cloud with one 3-component position attribute and exactly
// vertex_count points.
Parsed<DecodedFrame> decode_frame(std::span<const std::uint8_t> frame);

}  // namespace tp::protocol
