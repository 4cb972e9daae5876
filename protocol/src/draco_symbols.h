// draco::EncodeSymbols for a frame's symbols (3 per point): the same bytes, in less time.
//
// Why: at 10k vertices Draco's EncodeSymbols took about half of a frame's encoding. It counts
// the symbols three times (the tagged scheme's estimate, the raw scheme's estimate, the rANS
// table), and its rANS coder (draco/compression/entropy/ans.h, rans_write) divides the state by
// the symbol's probability once per symbol, a division on the coder's serial chain.
//
// Here one pass over the points counts both the symbols and the points' bit lengths. Both size
// estimates are computed from those counts with Draco's operations in Draco's order, so the
// scheme Draco would choose is chosen, and written with Draco's parts (its rANS tables, its
// coder for the tagged scheme's bit lengths, its bit writer). In the raw scheme, the one frames
// use, the coder's state update divides by multiplying with the symbol's reciprocal, exact for
// every state the coder reaches (rans_coding), instead of Draco's division.
//
// Where Draco's EncodeSymbols cannot code the symbols this throws std::logic_error, as the
// frame encoder did when EncodeSymbols failed: 2^18 distinct symbols, or a symbol of 32 bits (a
// residual of 2^30 grid steps or more, which Draco's tags cannot say; EncodeSymbols indexes past
// its table there). Draco also counts symbols into a table as long as the largest symbol; this
// coder does not, so a frame with a huge residual costs no gigabyte table.
#pragma once

#include <draco/core/encoder_buffer.h>

#include <array>
#include <cstdint>
#include <span>
#include <vector>

namespace tp::protocol::detail {

// The rANS coder's constants for a symbol of probability p (1 <= p <= 2^precision_bits <= 2^20)
// whose lower symbols' probabilities sum to `cumulative`.
struct RansCoding {
  std::uint32_t bound = 0;       // the state is renormalised (a byte out) while >= bound
  std::uint32_t complement = 0;  // 2^precision_bits - p
  std::uint32_t cumulative = 0;
  std::uint32_t shift = 0;
  std::uint64_t reciprocal = 0;  // state / p == (state * reciprocal) >> shift for state < 2^30
};
RansCoding rans_coding(std::uint32_t p, int precision_bits, std::uint32_t cumulative);

class DracoSymbols {
 public:
  // compression_level: Draco's symbol_encoding_compression_level, 0..10.
  explicit DracoSymbols(int compression_level);

  // Appends to out what draco::EncodeSymbols(symbols, size, 3, {compression_level}, out)
  // appends. symbols.size() is a multiple of 3.
  void encode(std::span<const std::uint32_t> symbols, draco::EncoderBuffer& out);

 private:
  void encode_tagged(std::span<const std::uint32_t> symbols,
                     const std::array<std::uint64_t, 33>& lengths, draco::EncoderBuffer& out);
  void encode_raw(std::span<const std::uint32_t> symbols, int unique, draco::EncoderBuffer& out);

  int level_;
  std::vector<std::uint32_t> counts_;  // per component, symbols below kCounted
  std::vector<std::uint64_t> frequencies_;
  std::vector<RansCoding> coding_;
  std::vector<std::uint8_t> bytes_;
};

}  // namespace tp::protocol::detail
