// Fixed pool of worker threads for frame jobs (solve + blend + encode): the I/O threads only
// enqueue. Jobs run in submission order (FIFO); a session keeps at most one job queued or
// running and a job computes one frame before requeueing at the back, so sessions with work take
// turns (round robin) and none holds more than one worker. Jobs queued when the pool stops are
// dropped (they hold their session alive only until then). The threads run at nice `nice`
// (thread_priority.h): request threads win the cores from them.
#pragma once

#include <condition_variable>
#include <deque>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace tp::server {

class WorkerPool {
 public:
  explicit WorkerPool(int threads, int nice = 0);
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  void submit(std::function<void()> job);
  std::size_t queued() {
    std::lock_guard lock(mutex_);
    return jobs_.size();
  }
  // Jobs that ended with an exception (logged; the worker went on).
  std::size_t failed_jobs() {
    std::lock_guard lock(mutex_);
    return failed_;
  }
  // Finishes running jobs, drops queued ones, joins the threads. Idempotent.
  void stop();

 private:
  void run();

  std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<std::function<void()>> jobs_;
  bool stopping_ = false;
  std::size_t failed_ = 0;  // mutex_
  std::vector<std::thread> threads_;
};

}  // namespace tp::server
