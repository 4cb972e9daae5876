// WorkGate: the bound on heavy HTTP work (mesh decoding, skeleton builds, weights, document
// loads, exports, waiting for a pose's frame). At most `slots` requests do heavy work at once
// and at most `queue` wait for a slot; a request beyond that is refused at once, before any of
// its work starts (503 server_busy with Retry-After, http_context.h). The work runs on the
// request's own HTTP thread, so the slots and the queue hold at most slots + queue HTTP
// threads: server_options.cpp keeps that below --http-threads, which leaves a thread free of
// heavy work for /health, /ready, /metrics and the light calls.
#pragma once

#include <condition_variable>
#include <cstddef>
#include <mutex>

namespace tp::server {

class WorkGate {
 public:
  WorkGate(int slots, int queue);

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
};

}  // namespace tp::server
