// The process's own resident memory and open file descriptors, read from /proc/self (Linux),
// for the /metrics gauges tensepose_resident_memory_bytes and tensepose_open_fds.
#pragma once

#include <cstddef>

namespace tp::server {

std::size_t resident_memory_bytes();
std::size_t open_file_descriptors();

}  // namespace tp::server
