// Last activity is measured on the steady clock in memory (immune to clock changes) and kept as
// Unix seconds on disk (meaningful after a restart); these convert between the two.
#pragma once

#include <chrono>
#include <cstdint>

namespace tp::server {

inline std::int64_t wall_seconds(std::chrono::steady_clock::time_point at) {
  using namespace std::chrono;
  const auto wall = system_clock::now() - (steady_clock::now() - at);
  return duration_cast<seconds>(wall.time_since_epoch()).count();
}

inline std::chrono::steady_clock::time_point steady_of(std::int64_t unix_seconds) {
  using namespace std::chrono;
  const auto wall = system_clock::time_point(seconds(unix_seconds));
  return steady_clock::now() - duration_cast<steady_clock::duration>(system_clock::now() - wall);
}

}  // namespace tp::server
