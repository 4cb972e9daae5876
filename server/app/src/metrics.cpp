// Prometheus text exposition (format 0.0.4).
#include "metrics.h"

#include <sstream>

namespace tp::server {

void Metrics::add(Counter counter, std::uint64_t value) {
  counters_[static_cast<std::size_t>(counter)].fetch_add(value, std::memory_order_relaxed);
}

void Metrics::observe(Histogram histogram, double seconds) {
  std::lock_guard lock(mutex_);
  Buckets& b = histograms_[static_cast<std::size_t>(histogram)];
  for (std::size_t i = 0; i < kBuckets.size(); ++i) {
    if (seconds <= kBuckets[i]) ++b.counts[i];
  }
  ++b.count;
  b.sum += seconds;
}

void Metrics::count_http(int status) {
  std::lock_guard lock(mutex_);
  ++http_[status];
}

void Metrics::count_error(protocol::ErrorCode code) {
  std::lock_guard lock(mutex_);
  ++errors_[protocol::to_string(code)];
}

void Metrics::set_gauges(std::function<double()> sessions, std::function<double()> ws_connections) {
  std::lock_guard lock(mutex_);
  sessions_ = std::move(sessions);
  ws_connections_ = std::move(ws_connections);
}

std::string Metrics::render() const {
  static constexpr const char* kCounterNames[] = {
      "tensepose_edits_total",           "tensepose_edits_coalesced_total",
      "tensepose_frames_total",          "tensepose_frames_dropped_total",
      "tensepose_frame_bytes_total",     "tensepose_store_errors_total",
      "tensepose_restore_failures_total"};
  static constexpr const char* kHistogramNames[] = {
      "tensepose_edit_to_frame_seconds", "tensepose_solve_seconds", "tensepose_blend_seconds",
      "tensepose_encode_seconds", "tensepose_weights_seconds"};
  std::ostringstream out;
  std::lock_guard lock(mutex_);
  out << "# TYPE tensepose_sessions gauge\ntensepose_sessions " << (sessions_ ? sessions_() : 0.0)
      << "\n# TYPE tensepose_ws_connections gauge\ntensepose_ws_connections "
      << (ws_connections_ ? ws_connections_() : 0.0) << "\n";
  for (std::size_t i = 0; i < counters_.size(); ++i) {
    out << "# TYPE " << kCounterNames[i] << " counter\n"
        << kCounterNames[i] << " " << counters_[i].load(std::memory_order_relaxed) << "\n";
  }
  out << "# TYPE tensepose_http_requests_total counter\n";
  for (const auto& [status, count] : http_) {
    out << "tensepose_http_requests_total{code=\"" << status << "\"} " << count << "\n";
  }
  out << "# TYPE tensepose_errors_total counter\n";
  for (const auto& [code, count] : errors_) {
    out << "tensepose_errors_total{code=\"" << code << "\"} " << count << "\n";
  }
  for (std::size_t h = 0; h < histograms_.size(); ++h) {
    const Buckets& b = histograms_[h];
    out << "# TYPE " << kHistogramNames[h] << " histogram\n";
    for (std::size_t i = 0; i < kBuckets.size(); ++i) {
      out << kHistogramNames[h] << "_bucket{le=\"" << kBuckets[i] << "\"} " << b.counts[i] << "\n";
    }
    out << kHistogramNames[h] << "_bucket{le=\"+Inf\"} " << b.count << "\n"
        << kHistogramNames[h] << "_sum " << b.sum << "\n"
        << kHistogramNames[h] << "_count " << b.count << "\n";
  }
  return out.str();
}

}  // namespace tp::server
