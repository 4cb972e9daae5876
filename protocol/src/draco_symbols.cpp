// Draco's symbol coding of a frame's symbols, counted once, coded without division
// (draco_symbols.h).
#include "draco_symbols.h"

#include <draco/compression/config/compression_shared.h>
#include <draco/compression/entropy/rans_symbol_encoder.h>
#include <draco/core/varint_encoding.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <stdexcept>

namespace tp::protocol::detail {
namespace {

constexpr std::size_t kComponents = 3;
// symbol_encoding.cc: kMaxRawEncodingBitLength, the widest symbol the raw scheme codes.
constexpr int kMaxRawBits = 18;
// Symbols below this are counted in the pass over the points (residuals are mostly 0 or +-1);
// a frame with a larger one counts again into a table as large as its largest symbol.
constexpr std::uint32_t kCounted = 1024;

// Draco's bit length of a point (symbol_encoding.cc, ComputeBitLengths): of its largest
// component, with 0 and 1 both 1 bit.
std::uint32_t bit_length(std::uint32_t value) {
  return static_cast<std::uint32_t>(std::bit_width(value | 1u));
}

// ComputeShannonEntropy (shannon_entropy.cc) from counts: the same terms summed in the same
// order, so the same integer.
template <typename Count>
std::int64_t shannon_bits(std::span<const Count> counts, std::size_t total, int* unique) {
  double bits = 0;
  const double total_d = static_cast<double>(total);
  *unique = 0;
  for (const Count count : counts) {
    if (count == 0) continue;
    ++*unique;
    const double c = static_cast<double>(count);
    bits += c * std::log2(c / total_d);
  }
  return static_cast<std::int64_t>(-bits);
}

// RAnsSymbolEncoder<kBits>::Create for the run-time kBits (1..18) EncodeRawSymbols picks: writes
// Draco's probability table of `frequencies` to out.
template <int kBits = 1>
bool write_table(int bits, const std::vector<std::uint64_t>& frequencies,
                 draco::EncoderBuffer& out) {
  if constexpr (kBits > kMaxRawBits) {
    return false;
  } else {
    if (bits != kBits) return write_table<kBits + 1>(bits, frequencies, out);
    draco::RAnsSymbolEncoder<kBits> encoder;
    return encoder.Create(frequencies.data(), static_cast<int>(frequencies.size()), &out);
  }
}

// The probabilities of the table write_table wrote at `table` (RAnsSymbolDecoder::Create's
// reading: a varint count, then per symbol a byte whose low two bits give the extra bytes, or 3
// for a run of zeros). False when the table does not add up to 2^precision_bits.
bool read_table(const std::uint8_t* table, const std::uint8_t* end, int precision_bits,
                std::vector<RansCoding>& coding) {
  std::uint32_t count = 0;
  for (int shift = 0;; shift += 7) {
    if (table == end || shift > 28) return false;
    const std::uint8_t byte = *table++;
    count |= static_cast<std::uint32_t>(byte & 0x7f) << shift;
    if ((byte & 0x80) == 0) break;
  }
  coding.assign(count, RansCoding{});
  const std::uint32_t precision = 1u << precision_bits;
  std::uint32_t cumulative = 0;
  for (std::uint32_t i = 0; i < count; ++i) {
    if (table == end) return false;
    const std::uint8_t first = *table++;
    if ((first & 3) == 3) {
      i += first >> 2;  // probabilities 0: never coded
      continue;
    }
    std::uint32_t p = first >> 2;
    for (int b = 0; b < (first & 3); ++b) {
      if (table == end) return false;
      p |= static_cast<std::uint32_t>(*table++) << (8 * (b + 1) - 2);
    }
    if (p == 0) continue;
    coding[i] = rans_coding(p, precision_bits, cumulative);
    cumulative += p;
  }
  return cumulative == precision;
}

// RAnsEncoder::write_end's final state: 1 to 4 bytes, the top two bits of the last one giving
// the count.
std::size_t write_state(std::uint32_t state, std::uint8_t* out) {
  const std::uint32_t tags[4] = {0u, 1u << 14, 2u << 22, 3u << 30};
  std::size_t bytes = state < (1u << 6) ? 1 : state < (1u << 14) ? 2 : state < (1u << 22) ? 3 : 4;
  const std::uint32_t word = tags[bytes - 1] + state;
  for (std::size_t b = 0; b < bytes; ++b) out[b] = static_cast<std::uint8_t>(word >> (8 * b));
  return bytes;
}

}  // namespace

// The state is below 1024 p <= 2^30 where it is divided (ans.h: l_rans_base / precision * IO_BASE
// * p is 4 * 256 * p). With l = ceil(log2 p), r = ceil(2^(30 + l) / p) = (2^(30 + l) + e) / p for
// some 0 <= e < p <= 2^l, so (state * r) >> (30 + l) = floor(state / p + state e / (p 2^(30 + l))),
// and state e < 2^(30 + l): the second term is below 1 / p, too little to carry state / p past the
// next integer, so the floor is state / p's. state * r < 2^30 (2^31 + 1) fits 64 bits.
RansCoding rans_coding(std::uint32_t p, int precision_bits, std::uint32_t cumulative) {
  RansCoding c;
  c.bound = 1024 * p;
  c.complement = (1u << precision_bits) - p;
  c.cumulative = cumulative;
  c.shift = 30 + static_cast<std::uint32_t>(std::bit_width(p - 1));
  c.reciprocal = ((std::uint64_t{1} << c.shift) + p - 1) / p;
  return c;
}

DracoSymbols::DracoSymbols(int compression_level) : level_(compression_level) {}

// EncodeSymbols: count, estimate both schemes, write the one Draco picks.
void DracoSymbols::encode(std::span<const std::uint32_t> symbols, draco::EncoderBuffer& out) {
  if (symbols.empty()) return;  // EncodeSymbols writes nothing for no values
  if (symbols.size() % kComponents != 0) {
    throw std::logic_error("frame symbols are not 3 per point");
  }
  // One pass: the points' bit lengths, the largest symbol, the counts of the small symbols (per
  // component, so that consecutive increments rarely wait for each other).
  std::array<std::uint64_t, 33> lengths{};
  std::uint64_t total_length = 0;
  std::uint32_t largest = 0;
  counts_.assign(kComponents * kCounted, 0);
  for (std::size_t i = 0; i < symbols.size(); i += kComponents) {
    const std::uint32_t a = symbols[i], b = symbols[i + 1], c = symbols[i + 2];
    const std::uint32_t m = std::max(a, std::max(b, c));
    const std::uint32_t length = bit_length(m);
    ++lengths[length];
    total_length += length;
    largest = std::max(largest, m);
    if (m < kCounted) {
      ++counts_[a];
      ++counts_[kCounted + b];
      ++counts_[2 * kCounted + c];
    }
  }
  if (lengths[32] != 0) {
    // Draco's tags stop at 31 bits (a residual of 2^30 steps or more, README section 6.1).
    throw std::logic_error("a frame symbol needs 32 bits, more than Draco's integer coding holds");
  }
  // ApproximateTaggedSchemeBits; ApproximateRawSchemeBits only where the raw scheme can code the
  // largest symbol (else Draco picks the tagged one without comparing).
  const std::size_t points = symbols.size() / kComponents;
  int tagged_unique = 0;
  const std::int64_t tagged_bits =
      shannon_bits<std::uint64_t>(lengths, points, &tagged_unique) +
      draco::ApproximateRAnsFrequencyTableBits(tagged_unique, tagged_unique) +
      static_cast<std::int64_t>(total_length * kComponents);
  if (bit_length(largest) <= kMaxRawBits) {
    frequencies_.assign(std::size_t{largest} + 1, 0);
    if (largest < kCounted) {
      for (std::uint32_t s = 0; s <= largest; ++s) {
        frequencies_[s] =
            std::uint64_t{counts_[s]} + counts_[kCounted + s] + counts_[2 * kCounted + s];
      }
    } else {
      for (const std::uint32_t s : symbols) ++frequencies_[s];
    }
    int unique = 0;
    const std::int64_t raw_data_bits =
        shannon_bits<std::uint64_t>(frequencies_, symbols.size(), &unique);
    const std::int64_t raw_bits = raw_data_bits + draco::ApproximateRAnsFrequencyTableBits(
                                                      static_cast<std::int32_t>(largest), unique);
    if (raw_bits <= tagged_bits) {
      encode_raw(symbols, unique, out);
      return;
    }
  }
  encode_tagged(symbols, lengths, out);
}

// EncodeTaggedSymbols: the points' bit lengths as rANS symbols (Draco's coder: one per point,
// its division matters little), then every point's components in that many bits.
void DracoSymbols::encode_tagged(std::span<const std::uint32_t> symbols,
                                 const std::array<std::uint64_t, 33>& lengths,
                                 draco::EncoderBuffer& out) {
  out.Encode(static_cast<std::uint8_t>(draco::SYMBOL_CODING_TAGGED));
  draco::RAnsSymbolEncoder<5> tags;
  if (!tags.Create(lengths.data(), 32, &out)) {
    throw std::logic_error("Draco's rANS table of bit lengths failed");
  }
  tags.StartEncoding(&out);
  draco::EncoderBuffer values;
  values.StartBitEncoding(static_cast<std::int64_t>(32 * symbols.size()), false);
  const auto point_length = [&](std::size_t first) {
    return static_cast<int>(
        bit_length(std::max(symbols[first], std::max(symbols[first + 1], symbols[first + 2]))));
  };
  // The tags in reverse (rANS), the values in order.
  for (std::size_t k = symbols.size() / kComponents; k-- > 0;) {
    tags.EncodeSymbol(static_cast<std::uint32_t>(point_length(kComponents * k)));
    const std::size_t first = symbols.size() - kComponents * (k + 1);
    const int length = point_length(first);
    for (std::size_t c = 0; c < kComponents; ++c) {
      values.EncodeLeastSignificantBits32(length, symbols[first + c]);
    }
  }
  tags.EndEncoding(&out);
  values.EndBitEncoding();
  out.Encode(values.data(), values.size());
}

// EncodeRawSymbols with the frequencies counted by encode.
void DracoSymbols::encode_raw(std::span<const std::uint32_t> symbols, int unique,
                              draco::EncoderBuffer& out) {
  // EncodeRawSymbols: the width of the alphabet's rANS precision, moved by the level.
  int bits = std::bit_width(static_cast<unsigned>(unique));
  if (bits > kMaxRawBits) {
    // 2^18 distinct symbols: EncodeRawSymbols refuses them, and EncodeSymbols fails.
    throw std::logic_error("2^18 distinct frame symbols, more than Draco's raw coding holds");
  }
  if (level_ < 4) {
    bits -= 2;
  } else if (level_ < 6) {
    bits -= 1;
  } else if (level_ > 9) {
    bits += 2;
  } else if (level_ > 7) {
    bits += 1;
  }
  bits = std::clamp(bits, 1, kMaxRawBits);
  out.Encode(static_cast<std::uint8_t>(draco::SYMBOL_CODING_RAW));
  out.Encode(static_cast<std::uint8_t>(bits));
  const std::size_t table_at = out.size();
  const int precision_bits = draco::ComputeRAnsPrecisionFromUniqueSymbolsBitLength(bits);
  if (!write_table(bits, frequencies_, out)) {
    throw std::logic_error("Draco's rANS table of frame symbols failed");
  }
  const auto* data = reinterpret_cast<const std::uint8_t*>(out.data());
  if (!read_table(data + table_at, data + out.size(), precision_bits, coding_)) {
    throw std::logic_error("Draco's rANS table of frame symbols does not read back");
  }

  // RAnsEncoder: the symbols in reverse, each renormalising the state (a byte out while it is
  // at or above the symbol's bound) before the step
  //   state = (state / p) * 2^precision_bits + state % p + cumulative
  //         = state + (state / p) (2^precision_bits - p) + cumulative.
  // The state stays below 1024 * 2^precision_bits and a bound is at least 1024, so one symbol
  // puts out at most ceil(precision_bits / 8) bytes; the final state takes up to 4.
  bytes_.resize(static_cast<std::size_t>((precision_bits + 7) / 8) * symbols.size() + 4);
  std::uint8_t* bytes = bytes_.data();
  std::size_t written = 0;
  std::uint32_t state = 4u << precision_bits;  // l_rans_base
  const RansCoding* coding = coding_.data();
  for (std::size_t i = symbols.size(); i-- > 0;) {
    const RansCoding& c = coding[symbols[i]];
    while (state >= c.bound) {
      bytes[written++] = static_cast<std::uint8_t>(state);
      state >>= 8;
    }
    const auto q = static_cast<std::uint32_t>((std::uint64_t{state} * c.reciprocal) >> c.shift);
    state += q * c.complement + c.cumulative;
  }
  written += write_state(state - (4u << precision_bits), bytes + written);
  draco::EncodeVarint(std::uint64_t{written}, &out);
  out.Encode(bytes, written);
}

}  // namespace tp::protocol::detail
