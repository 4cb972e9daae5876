// The HTTP connection cap (see connection_cap.h).
#include "connection_cap.h"

namespace tp::server {
namespace {

thread_local bool t_shedding = false;

}  // namespace

ConnectionCap::ConnectionCap(std::size_t threads, std::size_t max_connections,
                             std::atomic<std::size_t>& open, std::atomic<std::size_t>& shed)
    : pool_(threads), shedder_(1), max_(max_connections), open_(open), shed_(shed) {}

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
  pool_.enqueue([this, fn = std::move(fn)] {
    fn();
    open_.fetch_sub(1);
  });
}

void ConnectionCap::shutdown() {
  pool_.shutdown();
  shedder_.shutdown();
}

bool ConnectionCap::shedding() { return t_shedding; }

}  // namespace tp::server
