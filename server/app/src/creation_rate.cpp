// Per-client session creation limit (see creation_rate.h).
#include "creation_rate.h"

#include <algorithm>
#include <cmath>

namespace tp::server {

bool CreationRate::take(const std::string& client, Clock::time_point now, int& retry_after) {
  if (per_minute_ <= 0) return true;
  const double capacity = per_minute_;
  const double per_second = per_minute_ / 60.0;
  std::lock_guard lock(mutex_);
  // Full buckets carry no state: dropped when the map grows, so it holds only recent clients.
  if (buckets_.size() > 10'000) {
    std::erase_if(buckets_, [&](const auto& entry) {
      const double age = std::chrono::duration<double>(now - entry.second.at).count();
      return entry.second.tokens + age * per_second >= capacity;
    });
  }
  auto [it, fresh] = buckets_.try_emplace(client, Bucket{capacity, now});
  Bucket& bucket = it->second;
  const double age = std::chrono::duration<double>(now - bucket.at).count();
  bucket.tokens = std::min(capacity, bucket.tokens + std::max(0.0, age) * per_second);
  bucket.at = now;
  if (bucket.tokens < 1.0) {
    retry_after = static_cast<int>(std::ceil((1.0 - bucket.tokens) / per_second));
    return false;
  }
  bucket.tokens -= 1.0;
  return true;
}

}  // namespace tp::server
