// The frame's symbol coder (protocol/src/draco_symbols.h) against draco::EncodeSymbols itself:
// byte for byte on every compression level, on the statistics frames have (mostly 0 and +-1),
// on wide alphabets up to the raw scheme's 2^18, on symbols beyond it and on statistics for
// which Draco picks the tagged scheme. Symbols of 25-31 bits, for which Draco's encoder counts
// into a table of up to 2^31 entries, decode with Draco's decoder; 32 bits are refused. And its
// division by multiplication is exact for every probability and every state it divides.
#include "draco_symbols.h"

#include <draco/compression/config/compression_shared.h>
#include <draco/compression/entropy/symbol_decoding.h>
#include <draco/compression/entropy/symbol_encoding.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>

namespace tp::protocol::detail {
namespace {

std::string bytes(const draco::EncoderBuffer& buffer) { return {buffer.data(), buffer.size()}; }

// draco::EncodeSymbols' bytes for 3-component symbols at `level`, or "" where it fails.
std::string draco_bytes(const std::vector<std::uint32_t>& symbols, int level) {
  draco::Options options;
  draco::SetSymbolEncodingCompressionLevel(&options, level);
  draco::EncoderBuffer out;
  if (!draco::EncodeSymbols(symbols.data(), static_cast<int>(symbols.size()), 3, &options, &out)) {
    return "";
  }
  return bytes(out);
}

std::string our_bytes(const std::vector<std::uint32_t>& symbols, int level) {
  DracoSymbols coder(level);
  draco::EncoderBuffer out;
  coder.encode(symbols, out);
  return bytes(out);
}

// Draco's symbol of a signed residual (ConvertSignedIntToSymbol).
std::uint32_t symbol(std::int64_t r) {
  return r >= 0 ? static_cast<std::uint32_t>(2 * r) : static_cast<std::uint32_t>(-2 * r - 1);
}

// Residuals as frames have them: 0 with probability `zero`, else a two-sided geometric value
// of mean `spread`.
std::vector<std::uint32_t> frame_like(std::size_t points, double zero, double spread,
                                      std::mt19937& rng) {
  std::bernoulli_distribution is_zero(zero), negative(0.5);
  std::geometric_distribution<int> size(1.0 / (1.0 + spread));
  std::vector<std::uint32_t> out(3 * points);
  for (auto& s : out) {
    const std::int64_t r = is_zero(rng) ? 0 : 1 + size(rng);
    s = symbol(negative(rng) ? -r : r);
  }
  return out;
}

// Points the tagged scheme wins: a few points with a wide value, the rest 0 (so the bit
// lengths say little while the raw scheme pays for a wide alphabet).
std::vector<std::uint32_t> sparse_wide(std::size_t points, std::uint32_t width, std::mt19937& rng) {
  std::vector<std::uint32_t> out(3 * points, 0);
  std::uniform_int_distribution<std::uint32_t> value(0, (1u << width) - 1);
  std::uniform_int_distribution<std::size_t> where(0, out.size() - 1);
  for (std::size_t i = 0; i < points / 20 + 1; ++i) out[where(rng)] = value(rng);
  return out;
}

// Which scheme the bytes name (EncodeSymbols' first byte).
int scheme(const std::string& coded) { return static_cast<unsigned char>(coded.at(0)); }

TEST(DracoSymbols, FrameStatisticsAreDracosBytesOnEveryLevel) {
  std::mt19937 rng(5);
  for (const std::size_t points : {1u, 2u, 17u, 1000u, 10002u, 100000u}) {
    for (const double zero : {1.0, 0.95, 0.75, 0.3}) {
      for (const double spread : {0.2, 3.0, 40.0}) {
        const auto symbols = frame_like(points, zero, spread, rng);
        for (int level = 0; level <= 10; ++level) {
          const std::string expected = draco_bytes(symbols, level);
          ASSERT_EQ(our_bytes(symbols, level), expected)
              << points << " points, zero " << zero << ", spread " << spread << ", level " << level;
        }
      }
    }
  }
}

TEST(DracoSymbols, WideAlphabetsAndTheTaggedSchemeAreDracosBytes) {
  std::mt19937 rng(11);
  bool saw_raw = false, saw_tagged = false;
  // Up to the raw scheme's widest symbol (2^18 - 1), past the single counting pass (1024), and
  // beyond 2^18 where only the tagged scheme codes; uniform values and sparse ones.
  for (const std::uint32_t width : {4u, 10u, 11u, 14u, 17u, 18u, 19u, 22u}) {
    for (const std::size_t points : {5u, 3000u, 40000u}) {
      std::vector<std::uint32_t> uniform(3 * points);
      std::uniform_int_distribution<std::uint64_t> value(0, (std::uint64_t{1} << width) - 1);
      for (auto& s : uniform) s = static_cast<std::uint32_t>(value(rng));
      for (const auto& symbols : {uniform, sparse_wide(points, width, rng)}) {
        for (const int level : {0, 5, 7, 10}) {
          const std::string expected = draco_bytes(symbols, level);
          ASSERT_FALSE(expected.empty());
          ASSERT_EQ(our_bytes(symbols, level), expected)
              << width << "-bit values, " << points << " points, level " << level;
          (scheme(expected) == draco::SYMBOL_CODING_RAW ? saw_raw : saw_tagged) = true;
        }
      }
    }
  }
  // Both of EncodeSymbols' choices were made and matched.
  EXPECT_TRUE(saw_raw);
  EXPECT_TRUE(saw_tagged);
}

// The rANS coder can write more than 2 bytes a symbol: at precision 2^20 a state is renormalised
// by up to 3 bytes before one step. Symbols of high entropy for which Draco still picks the raw
// scheme (a million points of values uniform in [2^15 + 2^14, 2^17): 16.1 bits each, under the
// tagged scheme's 17) reach that; the coder's byte scratch must hold them (under the address
// sanitizer a scratch of 2 bytes a symbol overflows here; without it, the heap corruption
// aborts the test).
TEST(DracoSymbols, RawStreamsOfMoreThanTwoBytesASymbolAreDracosBytes) {
  std::mt19937 rng(17);
  std::uniform_int_distribution<std::uint32_t> value((1u << 15) + (1u << 14), (1u << 17) - 1);
  std::vector<std::uint32_t> symbols(3'000'000);
  for (auto& s : symbols) s = value(rng);
  const std::string expected = draco_bytes(symbols, 5);
  ASSERT_EQ(scheme(expected), draco::SYMBOL_CODING_RAW);
  // The rANS bytes alone (the whole less its table: 2 bytes at most per distinct symbol, and 8
  // bytes of scheme, width and lengths) exceed 2 per symbol.
  const std::size_t table = 2 * ((1u << 17) - (1u << 15) - (1u << 14)) + 8;
  ASSERT_GT(expected.size() - table, 2 * symbols.size());
  EXPECT_TRUE(our_bytes(symbols, 5) == expected);
}

TEST(DracoSymbols, SymbolsUpTo31BitsDecodeWithDracosDecoderAnd32AreRefused) {
  std::mt19937 rng(13);
  for (const std::uint32_t width : {25u, 31u}) {
    std::vector<std::uint32_t> symbols = frame_like(2000, 0.9, 0.5, rng);
    symbols[17] = (1u << width) - 1;
    symbols[3001] = 1u << (width - 1);
    draco::EncoderBuffer out;
    DracoSymbols(5).encode(symbols, out);
    draco::DecoderBuffer in;
    in.Init(out.data(), out.size(), draco::kDracoPointCloudBitstreamVersion);
    std::vector<std::uint32_t> decoded(symbols.size());
    ASSERT_TRUE(
        draco::DecodeSymbols(static_cast<std::uint32_t>(symbols.size()), 3, &in, decoded.data()));
    EXPECT_EQ(decoded, symbols) << width << " bits";
  }
  std::vector<std::uint32_t> symbols(30, 0);
  symbols[4] = 1u << 31;
  draco::EncoderBuffer out;
  EXPECT_THROW(DracoSymbols(5).encode(symbols, out), std::logic_error);
}

TEST(DracoSymbols, AppendsAfterWhatTheBufferHolds) {
  std::mt19937 rng(3);
  const auto symbols = frame_like(500, 0.8, 1.0, rng);
  DracoSymbols coder(5);
  draco::EncoderBuffer out;
  out.Encode(std::uint8_t{42});
  coder.encode(symbols, out);
  coder.encode(symbols, out);  // the coder's scratch carries nothing from one call to the next
  const std::string once = draco_bytes(symbols, 5);
  EXPECT_EQ(bytes(out), std::string(1, '\x2a') + once + once);
}

TEST(DracoSymbols, NoSymbolsWriteNothingAndAPartialPointIsRefused) {
  DracoSymbols coder(5);
  draco::EncoderBuffer out;
  coder.encode({}, out);
  EXPECT_EQ(out.size(), 0u);
  const std::vector<std::uint32_t> two{1, 2};
  EXPECT_THROW(coder.encode(two, out), std::logic_error);
}

// The coder divides states below 1024 p (ans.h's renormalisation bound). Every probability of
// every precision (up to 2^20), at the states where a wrong reciprocal shows first: each
// multiple of p with its neighbours near the bottom and the top of the range, and random ones.
TEST(DracoSymbols, DivisionByReciprocalIsExactForEveryProbability) {
  std::mt19937 rng(7);
  constexpr int kPrecisionBits = 20;
  for (std::uint32_t p = 1; p <= (1u << kPrecisionBits); ++p) {
    const RansCoding c = rans_coding(p, kPrecisionBits, 0);
    ASSERT_EQ(c.bound, 1024 * p);
    const auto quotient = [&](std::uint32_t state) {
      return static_cast<std::uint32_t>((std::uint64_t{state} * c.reciprocal) >> c.shift);
    };
    const std::uint32_t top = 1024 * p - 1;
    std::uniform_int_distribution<std::uint32_t> any(0, top);
    for (const std::uint32_t state :
         {0u, 1u, p - 1, p, p + 1, top - p, top - p + 1, top - 1, top, any(rng), any(rng)}) {
      ASSERT_EQ(quotient(state), state / p) << "p " << p << ", state " << state;
    }
  }
}

}  // namespace
}  // namespace tp::protocol::detail
