// ConnectionCap: cpp-httplib's task queue for HTTP connections, with a cap on open ones
// (--max-http-connections). cpp-httplib 0.11 gives each accepted connection to its task queue,
// whose stock ThreadPool queues without bound; this one counts the connections open, and hands
// a connection past the cap to one shedding thread instead, on which every request is answered
// 503 server_busy with Connection: close (the pre-routing handler asks shedding(),
// body_limits.cpp) without reading its body.
//
// Slow clients: cpp-httplib reads a connection on the thread that serves it, and its read
// timeout restarts with every byte, so a client that sends its header a byte at a time holds
// that thread as long as it likes; a fixed pool of --http-threads would then make /health and
// every other client wait. Its interface gives no hold of the socket to cut such a connection
// short, so the pool does not run out instead: a connection that arrives while all
// --http-threads are taken gets an overflow thread of its own, which ends with it. What a slow
// client then holds is a connection place (bounded by the cap) and a thread asleep in poll(),
// not a worker anyone waits for; CPU work stays bounded by the heavy-work gate (work_gate.h),
// which does not depend on the number of HTTP threads. Behind nginx (docker/) slow clients are
// cut at the edge before they reach the server (docker/nginx-limits-server.conf).
#pragma once

#include <httplib.h>

#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <functional>
#include <mutex>

namespace tp::server {

class ConnectionCap : public httplib::TaskQueue {
 public:
  // `open`, `shed` and `overflow` are counters the owner reads (gauges): open connections, shed
  // ones since start, connections on overflow threads now.
  ConnectionCap(std::size_t threads, std::size_t max_connections, std::atomic<std::size_t>& open,
                std::atomic<std::size_t>& shed, std::atomic<std::size_t>& overflow);

  void enqueue(std::function<void()> fn) override;
  // Waits for the pool's and the overflow threads' connections to end.
  void shutdown() override;

  // Whether the calling thread serves a connection past the cap.
  static bool shedding();

 private:
  const std::size_t threads_;
  httplib::ThreadPool pool_;
  httplib::ThreadPool shedder_;
  const std::size_t max_;
  std::atomic<std::size_t>& open_;
  std::atomic<std::size_t>& shed_;
  std::atomic<std::size_t>& overflow_;
  std::atomic<std::size_t> pooled_{0};  // connections given to pool_, queued or served
  std::mutex overflow_mutex_;
  std::condition_variable overflow_done_;
};

}  // namespace tp::server
