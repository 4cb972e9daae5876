// Prometheus metrics of the server (protocol/README.md, GET /metrics): counters, gauges read at
// render time, and fixed-bucket histograms of seconds. Thread-safe; cheap enough per frame.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "tensepose/protocol/error.h"

namespace tp::server {

class Metrics {
 public:
  enum class Counter {
    kEdits,
    kEditsCoalesced,
    kFrames,
    kFramesDropped,
    kFrameBytes,
    kStoreErrors,
    kRestoreFailures,
    kFencedWrites,
    kLeasesLost,
    kSessionsExpired,
    kCount
  };
  enum class Histogram { kEditToFrame, kSolve, kBlend, kEncode, kWeights, kCount };

  void add(Counter counter, std::uint64_t value = 1);
  void observe(Histogram histogram, double seconds);
  void count_http(int status);
  void count_error(protocol::ErrorCode code);
  // Gauges are read when rendering.
  void set_gauges(std::function<double()> sessions, std::function<double()> ws_connections);
  // One more gauge, `name` with its HELP text, read when rendering.
  void add_gauge(std::string name, std::string help, std::function<double()> read);

  std::string render() const;

 private:
  static constexpr std::array<double, 14> kBuckets = {
      0.0005, 0.001, 0.002, 0.004, 0.008, 0.016, 0.032, 0.064, 0.128, 0.256, 0.512, 1.0, 4.0, 16.0};
  struct Buckets {
    std::array<std::uint64_t, kBuckets.size()> counts{};
    std::uint64_t count = 0;
    double sum = 0.0;
  };

  std::array<std::atomic<std::uint64_t>, static_cast<std::size_t>(Counter::kCount)> counters_{};
  mutable std::mutex mutex_;
  std::array<Buckets, static_cast<std::size_t>(Histogram::kCount)> histograms_{};
  std::map<int, std::uint64_t> http_;
  std::map<std::string, std::uint64_t> errors_;
  std::function<double()> sessions_, ws_connections_;
  struct Gauge {
    std::string name, help;
    std::function<double()> read;
  };
  std::vector<Gauge> gauges_;
};

}  // namespace tp::server
