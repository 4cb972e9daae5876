// Worker pool for frame jobs.
#include "worker_pool.h"

#include <algorithm>

#include "log.h"
#include "thread_priority.h"

namespace tp::server {

WorkerPool::WorkerPool(int threads, int nice) {
  for (int i = 0; i < std::max(1, threads); ++i) {
    threads_.emplace_back([this, nice] {
      lower_this_thread_priority(nice);
      run();
    });
  }
}

WorkerPool::~WorkerPool() { stop(); }

void WorkerPool::submit(std::function<void()> job) {
  {
    std::lock_guard lock(mutex_);
    if (stopping_) return;
    jobs_.push_back(std::move(job));
  }
  wake_.notify_one();
}

void WorkerPool::stop() {
  std::deque<std::function<void()>> dropped;
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
    dropped.swap(jobs_);
  }
  wake_.notify_all();
  for (auto& t : threads_) {
    if (t.joinable()) t.join();
  }
}

void WorkerPool::run() {
  for (;;) {
    std::function<void()> job;
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [this] { return stopping_ || !jobs_.empty(); });
      if (stopping_) return;
      job = std::move(jobs_.front());
      jobs_.pop_front();
    }
    // A job that throws (bad_alloc on a huge mesh...) fails alone: the worker goes on.
    try {
      job();
    } catch (const std::exception& e) {
      log_event("error", "worker_exception", {{"what", e.what()}});
      std::lock_guard lock(mutex_);
      ++failed_;
    } catch (...) {
      log_event("error", "worker_exception", {{"what", "unknown"}});
      std::lock_guard lock(mutex_);
      ++failed_;
    }
  }
}

}  // namespace tp::server
