// The Draco payload of a codec 4 frame (frame_codec.h) written from its symbols, byte for byte
// what draco::Encoder::EncodePointCloudToBuffer writes for a sequential point cloud of one
// 3 x int32 GENERIC attribute without a prediction scheme.
//
// Why: per frame that encoder builds an encoder object, parses its options, copies the attribute
// into a portable one, converts it to symbols and writes a header that depends only on the point
// count. Of all that only the entropy coding of the symbols (draco::EncodeSymbols, with the
// compression level 10 - speed the sequential integer encoder gives it; draco_symbols.h writes
// its bytes) depends on the frame:
// the bytes before it are taken once, at construction, from Draco's own encoding of a frame of
// zeros, so the header is Draco's and not a copy of its format.
#pragma once

#include <draco/core/encoder_buffer.h>

#include <cstdint>
#include <span>
#include <vector>

#include "draco_symbols.h"

namespace tp::protocol::detail {

class DracoIntPayload {
 public:
  // points: the cloud's point count; speed: Draco encoding speed 0..10.
  DracoIntPayload(std::uint32_t points, int speed);

  // symbols: 3 * points values (draco::ConvertSignedIntToSymbol of the int32 values, point by
  // point). The payload is prefix() followed by body() until the next encode.
  void encode(std::span<const std::uint32_t> symbols);
  std::span<const std::uint8_t> prefix() const { return prefix_; }
  std::span<const std::uint8_t> body() const;

 private:
  std::uint32_t points_;
  std::vector<std::uint8_t> prefix_;
  DracoSymbols symbols_;
  draco::EncoderBuffer body_;
};

}  // namespace tp::protocol::detail
