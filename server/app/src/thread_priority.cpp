// Per-thread nice values (see thread_priority.h): Linux keeps the nice value per thread, so
// setpriority(PRIO_PROCESS, gettid()) changes only the calling thread.
#include "thread_priority.h"

#include <sys/resource.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "log.h"

namespace tp::server {

int this_thread_nice() {
  errno = 0;
  return getpriority(PRIO_PROCESS, static_cast<id_t>(gettid()));
}

bool lower_this_thread_priority(int nice) {
  if (nice <= 0 || this_thread_nice() >= nice) return true;
  if (setpriority(PRIO_PROCESS, static_cast<id_t>(gettid()), nice) == 0) return true;
  log_event("warn", "thread_priority", {{"nice", nice}, {"error", std::strerror(errno)}});
  return false;
}

}  // namespace tp::server
