// Parallel chunks: run an index range on worker threads, report progress and honour
// cancellation from the calling thread (WeightOptions::progress / ::cancel contract).
//
// Work is split into fixed-size chunks handed out through an atomic counter, so threads that
// meet cheap chunks take more of them. The calling thread is worker 0; between its chunks it
// polls `cancel` and reports the completed fraction, so progress callbacks never run on a
// worker thread. An exception thrown by a task is rethrown on the calling thread.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>

namespace tp {

// Forwards monotone fractions in [lo, hi] of an outer progress callback, at most one call per
// 1% of the outer range (so a whole computation makes ~100 calls).
class ProgressReporter {
 public:
  explicit ProgressReporter(const std::function<void(double)>& callback) : callback_(&callback) {}
  // Maps the sub-task's [0, 1] to [lo, hi] of the outer range.
  void set_phase(double lo, double hi) {
    lo_ = lo;
    hi_ = hi;
  }
  void report(double fraction);

 private:
  const std::function<void(double)>* callback_;
  double lo_ = 0.0, hi_ = 1.0, last_ = -1.0;
};

inline bool is_cancelled(const std::atomic<bool>* cancel) {
  return cancel != nullptr && cancel->load(std::memory_order_relaxed);
}

// Number of worker threads for a WeightOptions::threads value (0 = hardware concurrency).
int worker_count(int requested);

// Calls task(worker, begin, end) for consecutive chunks of [0, n) of at most `chunk` items on
// `threads` threads (worker in [0, threads)). Returns false if cancelled (remaining chunks are
// skipped; chunks already running finish).
bool parallel_chunks(std::int64_t n, std::int64_t chunk, int threads,
                     const std::function<void(int, std::int64_t, std::int64_t)>& task,
                     ProgressReporter& progress, const std::atomic<bool>* cancel);

}  // namespace tp
