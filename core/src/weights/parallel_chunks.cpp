// Parallel chunks: see parallel_chunks.h.
#include "weights/parallel_chunks.h"

#include <algorithm>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace tp {

void ProgressReporter::report(double fraction) {
  if (!*callback_) return;
  const double f = lo_ + (hi_ - lo_) * std::clamp(fraction, 0.0, 1.0);
  if (f < last_ + 0.01 && !(f >= 1.0 && last_ < 1.0)) return;
  last_ = f;
  (*callback_)(f);
}

int worker_count(int requested) {
  if (requested > 0) return requested;
  return static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

bool parallel_chunks(std::int64_t n, std::int64_t chunk, int threads,
                     const std::function<void(int, std::int64_t, std::int64_t)>& task,
                     ProgressReporter& progress, const std::atomic<bool>* cancel) {
  chunk = std::max<std::int64_t>(chunk, 1);
  const std::int64_t chunks = (n + chunk - 1) / chunk;
  std::atomic<std::int64_t> next{0}, done{0};
  std::atomic<bool> stop{false};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto work = [&](int worker, bool is_caller) {
    while (!stop.load(std::memory_order_relaxed)) {
      if (is_cancelled(cancel)) {
        stop = true;
        break;
      }
      if (is_caller) {
        progress.report(static_cast<double>(done.load()) / static_cast<double>(chunks));
      }
      const std::int64_t c = next.fetch_add(1);
      if (c >= chunks) break;
      try {
        task(worker, c * chunk, std::min(n, (c + 1) * chunk));
      } catch (...) {
        std::lock_guard lock(error_mutex);
        if (!error) error = std::current_exception();
        stop = true;
      }
      done.fetch_add(1);
    }
  };
  const int count =
      static_cast<int>(std::clamp<std::int64_t>(threads, 1, std::max<std::int64_t>(chunks, 1)));
  std::vector<std::thread> pool;
  for (int w = 1; w < count; ++w) pool.emplace_back(work, w, false);
  work(0, true);
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
  if (is_cancelled(cancel)) return false;
  progress.report(1.0);
  return true;
}

}  // namespace tp
