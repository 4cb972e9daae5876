// WorkGate: the bound on heavy HTTP work (mesh decoding, skeleton builds, weights, document
// loads, exports, waiting for a pose's frame). At most `slots` requests do heavy work at once
// and at most `queue` wait for a slot; a request beyond that is refused at once, before any of
// its work starts (503 server_busy with Retry-After, http_context.h). The request's HTTP thread
// waits while the work runs on one of the gate's `slots` threads, at nice `nice`
// (thread_priority.h), so a /health probe on another HTTP thread wins the cores from it. The
// slots and the queue hold at most slots + queue HTTP threads: server_options.cpp keeps that
// below --http-threads, which leaves a pool thread free of heavy work for /health, /ready,
// /metrics and the light calls (connections past the pool get threads of their own,
// connection_cap.h).
#pragma once

#include <condition_variable>
#include <cstddef>
#include <exception>
#include <future>
#include <memory>
#include <mutex>

#include "worker_pool.h"

namespace tp::server {

class WorkGate {
 public:
  WorkGate(int slots, int queue, int nice);

  // A taken slot, released when destroyed; empty (false) when the queue was full.
  class Slot {
   public:
    explicit Slot(WorkGate* gate) : gate_(gate) {}
    Slot(Slot&& other) noexcept : gate_(other.gate_) { other.gate_ = nullptr; }
    Slot(const Slot&) = delete;
    Slot& operator=(const Slot&) = delete;
    Slot& operator=(Slot&&) = delete;
    ~Slot() {
      if (gate_) gate_->release();
    }
    explicit operator bool() const { return gate_ != nullptr; }

   private:
    WorkGate* gate_;
  };

  // Waits for a slot, or returns an empty one at once when `queue` requests wait already.
  Slot enter();

  // Runs `work` in a slot on one of the gate's threads and waits for it (its exception is
  // rethrown here); false, without running it, when the queue was full.
  template <typename F>
  bool run(F&& work) {
    auto slot = enter();
    if (!slot) return false;
    auto done = std::make_shared<std::promise<void>>();
    auto finished = done->get_future();
    threads_.submit([done, &work] {
      try {
        work();
        done->set_value();
      } catch (...) {
        done->set_exception(std::current_exception());
      }
    });
    finished.get();  // a job dropped by a stopping pool is std::future_error (broken promise)
    return true;
  }

  std::size_t running() const;
  std::size_t waiting() const;
  std::size_t refused() const;  // since start

 private:
  void release();

  const std::size_t slots_;
  const std::size_t queue_;
  mutable std::mutex mutex_;
  std::condition_variable free_;
  std::size_t running_ = 0;
  std::size_t waiting_ = 0;
  std::size_t refused_ = 0;
  WorkerPool threads_;  // one per slot: a job never waits in its queue
};

}  // namespace tp::server
