// Background threads yield the cores to request threads: the frame workers (worker_pool.h) and
// the heavy-work threads (work_gate.h) run at a higher nice value than the HTTP and WebSocket
// I/O threads, so under CPU contention a /health or /ready probe, a light call or a WebSocket
// read is scheduled before a solve, a weights computation or a mesh decode (Linux CFS weighs a
// thread at nice +10 about 1/10 of one at nice 0). Raising one's own nice value needs no
// privilege; lowering it again would, so only threads that stay background are reniced. Threads
// a reniced thread starts (the weights' chunk threads) inherit its nice value.
#pragma once

namespace tp::server {

// Sets the calling thread's nice value to `nice` when that is higher than its current one
// (0 or less: leaves it). False, with a warning logged, when the kernel refuses.
bool lower_this_thread_priority(int nice);

// The calling thread's nice value.
int this_thread_nice();

}  // namespace tp::server
