// The bound on heavy HTTP work (see work_gate.h).
#include "work_gate.h"

#include <algorithm>

namespace tp::server {

WorkGate::WorkGate(int slots, int queue, int nice)
    : slots_(static_cast<std::size_t>(std::max(1, slots))),
      queue_(static_cast<std::size_t>(std::max(0, queue))),
      threads_(static_cast<int>(slots_), nice) {}

WorkGate::Slot WorkGate::enter() {
  std::unique_lock lock(mutex_);
  if (running_ >= slots_) {
    if (waiting_ >= queue_) {
      ++refused_;
      return Slot(nullptr);
    }
    ++waiting_;
    free_.wait(lock, [this] { return running_ < slots_; });
    --waiting_;
  }
  ++running_;
  return Slot(this);
}

void WorkGate::release() {
  {
    std::lock_guard lock(mutex_);
    --running_;
  }
  free_.notify_one();
}

std::size_t WorkGate::running() const {
  std::lock_guard lock(mutex_);
  return running_;
}

std::size_t WorkGate::waiting() const {
  std::lock_guard lock(mutex_);
  return waiting_;
}

std::size_t WorkGate::refused() const {
  std::lock_guard lock(mutex_);
  return refused_;
}

}  // namespace tp::server
