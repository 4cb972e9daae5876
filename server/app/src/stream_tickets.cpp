// Single-use stream tickets (see stream_tickets.h).
#include "stream_tickets.h"

#include "ids.h"
#include "token_hash.h"

namespace tp::server {

void StreamTickets::prune(Clock::time_point now) {
  while (!order_.empty()) {
    auto it = tickets_.find(order_.front());
    if (it != tickets_.end() && it->second.expires > now && tickets_.size() < kMaxTickets) break;
    if (it != tickets_.end()) tickets_.erase(it);
    order_.pop_front();
  }
}

std::string StreamTickets::issue(const std::string& session_id, Clock::time_point now) {
  const std::string clear = new_token();
  const std::string hash = token_hash(clear);
  std::lock_guard lock(mutex_);
  prune(now);
  tickets_[hash] = {session_id, now + lifetime_};
  order_.push_back(hash);
  return clear;
}

bool StreamTickets::redeem(const std::string& session_id, const std::string& ticket,
                           Clock::time_point now) {
  const std::string hash = token_hash(ticket);
  std::lock_guard lock(mutex_);
  auto it = tickets_.find(hash);
  if (it == tickets_.end()) return false;
  const bool valid = it->second.session_id == session_id && it->second.expires > now;
  tickets_.erase(it);  // its hash stays in order_ until pruned
  return valid;
}

}  // namespace tp::server
