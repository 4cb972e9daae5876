// The HTTP connection cap and its overflow threads (see connection_cap.h).
#include "connection_cap.h"

#include <thread>

namespace tp::server {
namespace {

thread_local bool t_shedding = false;

}  // namespace

ConnectionCap::ConnectionCap(std::size_t threads, std::size_t max_connections,
                             std::atomic<std::size_t>& open, std::atomic<std::size_t>& shed,
                             std::atomic<std::size_t>& overflow)
    : threads_(threads),
      pool_(threads),
      shedder_(1),
      max_(max_connections),
      open_(open),
      shed_(shed),
      overflow_(overflow) {}

void ConnectionCap::enqueue(std::function<void()> fn) {
  if (open_.fetch_add(1) >= max_) {
    open_.fetch_sub(1);
    shed_.fetch_add(1);
    shedder_.enqueue([fn = std::move(fn)] {
      t_shedding = true;
      fn();
      t_shedding = false;
    });
    return;
  }
  // enqueue runs on cpp-httplib's one accept thread: pooled_ only grows here.
  if (pooled_.load() < threads_) {
    pooled_.fetch_add(1);
    pool_.enqueue([this, fn = std::move(fn)] {
      fn();
      pooled_.fetch_sub(1);
      open_.fetch_sub(1);
    });
    return;
  }
  overflow_.fetch_add(1);
  std::thread([this, fn = std::move(fn)] {
    fn();
    open_.fetch_sub(1);
    std::lock_guard lock(overflow_mutex_);
    overflow_.fetch_sub(1);
    overflow_done_.notify_all();
  }).detach();
}

void ConnectionCap::shutdown() {
  pool_.shutdown();
  shedder_.shutdown();
  std::unique_lock lock(overflow_mutex_);
  overflow_done_.wait(lock, [this] { return overflow_.load() == 0; });
}

bool ConnectionCap::shedding() { return t_shedding; }

}  // namespace tp::server
