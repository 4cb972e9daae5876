// CreationRate: the per-client limit on session creation (--session-rate per minute), a token
// bucket per client address: `per_minute` creations at once, then one every 60/per_minute
// seconds. Creation needs no token, so without it one client could take every slot of
// --max-sessions and the memory budget. The client is the TCP peer: behind a reverse proxy
// every client is the proxy, which then needs its own limit (nginx limit_req, not set in
// docker/).
#pragma once

#include <chrono>
#include <map>
#include <mutex>
#include <string>

namespace tp::server {

class CreationRate {
 public:
  using Clock = std::chrono::steady_clock;

  explicit CreationRate(int per_minute) : per_minute_(per_minute) {}

  // Takes one creation for `client` at `now`; false (nothing taken) when its bucket is empty.
  // `retry_after` then receives the seconds until one is free again.
  bool take(const std::string& client, Clock::time_point now, int& retry_after);

 private:
  struct Bucket {
    double tokens;
    Clock::time_point at;
  };

  const int per_minute_;  // 0: no limit
  std::mutex mutex_;
  std::map<std::string, Bucket> buckets_;
};

}  // namespace tp::server
