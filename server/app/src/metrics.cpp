// Prometheus text exposition (format 0.0.4).
#include "metrics.h"

#include <iterator>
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

void Metrics::add_gauge(std::string name, std::string help, std::function<double()> read) {
  std::lock_guard lock(mutex_);
  gauges_.push_back({std::move(name), std::move(help), std::move(read)});
}

std::string Metrics::render() const {
  struct Named {
    const char* name;
    const char* help;
  };
  static constexpr Named kCounters[] = {
      {"tensepose_edits_total", "pose edits received (HTTP + WebSocket)"},
      {"tensepose_edits_coalesced_total", "edits superseded before they got a frame of their own"},
      {"tensepose_frames_total", "frames computed"},
      {"tensepose_frames_dropped_total",
       "frames replaced in a connection's slot before being sent (slow reader)"},
      {"tensepose_frame_bytes_total", "bytes of frames computed (header + payload)"},
      {"tensepose_store_errors_total", "session store writes that failed"},
      {"tensepose_restore_failures_total", "stored sessions that could not be restored"},
      {"tensepose_store_fenced_writes_total",
       "store writes refused because another replica took the session's lease over (fencing)"},
      {"tensepose_leases_lost_total",
       "sessions dropped because their lease was found taken over at renewal"},
      {"tensepose_sessions_expired_total",
       "sessions deleted after --idle-timeout without activity (in memory, pending, or in a shared "
       "store held by no replica)"}};
  static constexpr Named kHistograms[] = {
      {"tensepose_edit_to_frame_seconds", "from receiving an edit to its frame being ready"},
      {"tensepose_solve_seconds", "joint solve per frame"},
      {"tensepose_blend_seconds", "skinning per frame"},
      {"tensepose_encode_seconds", "frame encoding per frame"},
      {"tensepose_weights_seconds", "per weights computation"}};
  static_assert(std::size(kCounters) == static_cast<std::size_t>(Counter::kCount));
  static_assert(std::size(kHistograms) == static_cast<std::size_t>(Histogram::kCount));
  auto head = [](std::ostringstream& out, const std::string& name, const char* help,
                 const char* type) {
    out << "# HELP " << name << " " << help << "\n# TYPE " << name << " " << type << "\n";
  };
  std::ostringstream out;
  std::lock_guard lock(mutex_);
  head(out, "tensepose_sessions", "sessions in memory", "gauge");
  out << "tensepose_sessions " << (sessions_ ? sessions_() : 0.0) << "\n";
  head(out, "tensepose_ws_connections", "open WebSocket connections", "gauge");
  out << "tensepose_ws_connections " << (ws_connections_ ? ws_connections_() : 0.0) << "\n";
  for (const Gauge& g : gauges_) {
    head(out, g.name, g.help.c_str(), "gauge");
    out << g.name << " " << g.read() << "\n";
  }
  for (std::size_t i = 0; i < counters_.size(); ++i) {
    head(out, kCounters[i].name, kCounters[i].help, "counter");
    out << kCounters[i].name << " " << counters_[i].load(std::memory_order_relaxed) << "\n";
  }
  head(out, "tensepose_http_requests_total", "HTTP requests by status code", "counter");
  for (const auto& [status, count] : http_) {
    out << "tensepose_http_requests_total{code=\"" << status << "\"} " << count << "\n";
  }
  head(out, "tensepose_errors_total", "error responses and messages by error code", "counter");
  for (const auto& [code, count] : errors_) {
    out << "tensepose_errors_total{code=\"" << code << "\"} " << count << "\n";
  }
  for (std::size_t h = 0; h < histograms_.size(); ++h) {
    const Buckets& b = histograms_[h];
    const std::string name = kHistograms[h].name;
    head(out, name, kHistograms[h].help, "histogram");
    for (std::size_t i = 0; i < kBuckets.size(); ++i) {
      out << name << "_bucket{le=\"" << kBuckets[i] << "\"} " << b.counts[i] << "\n";
    }
    out << name << "_bucket{le=\"+Inf\"} " << b.count << "\n"
        << name << "_sum " << b.sum << "\n"
        << name << "_count " << b.count << "\n";
  }
  return out.str();
}

}  // namespace tp::server
