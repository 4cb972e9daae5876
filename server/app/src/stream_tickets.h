// StreamTickets: short-lived single-use tickets for opening a session's WebSocket stream
// (POST /sessions/{id}/stream-ticket, protocol/README.md). A stream URL with ?token= carries
// the session's bearer token, which proxies and browsers log with the URL; a ticket in its
// place opens one stream of that one session within `lifetime` and is worthless after (used
// or expired). Kept in memory as their hash (token_hash.h), at most kMaxTickets at once (the
// oldest go first): a restart invalidates them, and the client asks for another.
#pragma once

#include <chrono>
#include <deque>
#include <map>
#include <mutex>
#include <string>

namespace tp::server {

class StreamTickets {
 public:
  using Clock = std::chrono::steady_clock;
  static constexpr std::size_t kMaxTickets = 10'000;

  explicit StreamTickets(std::chrono::seconds lifetime) : lifetime_(lifetime) {}

  // A new ticket for the session, in clear (the only time it is known so).
  std::string issue(const std::string& session_id, Clock::time_point now);
  // Whether `ticket` is a live ticket of this session; it is used up either way.
  bool redeem(const std::string& session_id, const std::string& ticket, Clock::time_point now);

  std::chrono::seconds lifetime() const { return lifetime_; }

 private:
  struct Ticket {
    std::string session_id;
    Clock::time_point expires;
  };
  void prune(Clock::time_point now);  // mutex_ held

  const std::chrono::seconds lifetime_;
  std::mutex mutex_;
  std::map<std::string, Ticket> tickets_;  // by hash
  std::deque<std::string> order_;          // hashes, oldest first (= soonest to expire)
};

}  // namespace tp::server
