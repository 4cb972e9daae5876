// The entropy coding of a frame's payload: draco::EncodeSymbols against the frame encoder's own
// coder (protocol/src/draco_symbols.h), which writes the same bytes.
//
// The symbols have the statistics of codec 4 frames of a bar being dragged (README "Performance":
// 0.39 bytes per vertex): 3 per point, 85% zeros, the rest small residuals of +-1 to +-3 as
// Draco's unsigned symbols. Each iteration codes one frame's symbols into a reused buffer;
// `bytes_per_point` shows both write the same size (the byte-for-byte check is
// tests/protocol/draco_symbols_test.cpp).
//
//   build/ci/bin/frame_symbols_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only
#include <benchmark/benchmark.h>
#include <draco/compression/entropy/symbol_encoding.h>

#include <cstdint>
#include <random>
#include <vector>

#include "draco_symbols.h"

namespace tp::protocol::detail {
namespace {

constexpr int kLevel = 5;  // the sequential encoder's level at the server's default speed 5

std::vector<std::uint32_t> frame_symbols(std::size_t points) {
  std::mt19937 rng(1);
  std::discrete_distribution<std::uint32_t> symbol({85, 6, 6, 1, 1, 0.5, 0.5});
  std::vector<std::uint32_t> out(3 * points);
  for (auto& s : out) s = symbol(rng);
  return out;
}

void BM_DracoEncodeSymbols(benchmark::State& state) {
  const auto symbols = frame_symbols(static_cast<std::size_t>(state.range(0)));
  draco::Options options;
  draco::SetSymbolEncodingCompressionLevel(&options, kLevel);
  draco::EncoderBuffer out;
  for (auto _ : state) {
    out.Clear();
    draco::EncodeSymbols(symbols.data(), static_cast<int>(symbols.size()), 3, &options, &out);
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["bytes_per_point"] =
      static_cast<double>(out.size()) / static_cast<double>(state.range(0));
}

void BM_FrameSymbolCoder(benchmark::State& state) {
  const auto symbols = frame_symbols(static_cast<std::size_t>(state.range(0)));
  DracoSymbols coder(kLevel);
  draco::EncoderBuffer out;
  for (auto _ : state) {
    out.Clear();
    coder.encode(symbols, out);
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["bytes_per_point"] =
      static_cast<double>(out.size()) / static_cast<double>(state.range(0));
}

BENCHMARK(BM_DracoEncodeSymbols)
    ->Arg(10002)
    ->Arg(50002)
    ->Arg(100002)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FrameSymbolCoder)->Arg(10002)->Arg(50002)->Arg(100002)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace tp::protocol::detail

BENCHMARK_MAIN();
